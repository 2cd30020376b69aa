"""Rigid body + wheel dynamics (seed 002 eqs 1-5): invariants, torque paths, nutation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.frames import rotate_gei_to_body
from sampex_att_ros.core.errors import ScenarioError, SimError
from sampex_att_ros.core.kit.quat import Quat, Vec3, rot_gei_to_body
from sampex_att_ros.sim.analytic_env import analytic_environment
from sampex_att_ros.sim.control import ControlParams
from sampex_att_ros.sim.dynamics import (
    angular_momentum_gei,
    propagate,
    steady_spin_omega,
)
from sampex_att_ros.sim.spacecraft import DEFAULT_SPACECRAFT, SpacecraftParams
from sampex_att_ros.sim.torques import ExternalTorque, gravity_gradient_torque, magnetic_torque
from sampex_att_ros.sim.true_motion import (
    Environment,
    ModeSegment,
    PointingMode,
    simulate_truth,
)

ORBIT_S = 5800.0
INERTIA = DEFAULT_SPACECRAFT.inertia()
H_NOM = DEFAULT_SPACECRAFT.wheel_momentum_nominal_Nms
Q0 = Rotation.from_euler("xyz", [20.0, -35.0, 50.0], degrees=True).as_quat()
W0 = np.radians([0.6, 0.3, -0.4])  # PB705-like rates, rad/s


def _rel(l_gei: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(l_gei - l_gei[0], axis=1)) / np.linalg.norm(l_gei[0]))


def test_momentum_conserved_torque_free_constant_wheel() -> None:
    q, w, h = propagate(Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=int(ORBIT_S))
    assert _rel(angular_momentum_gei(q, w, h, INERTIA)) < 1e-9
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) < 1e-12
    assert np.all(h == H_NOM)
    # the motion is not trivial: the body rates change a lot (nutation)
    assert np.ptp(w[:, 0]) > math.radians(0.5)


def test_momentum_conserved_with_internal_wheel_torque() -> None:
    tau = 1e-4  # N m on the wheel; reaction on the body
    q, w, h = propagate(
        Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=int(ORBIT_S), wheel_torque_Nm=tau
    )
    np.testing.assert_allclose(h[-1] - h[0], tau * ORBIT_S, rtol=1e-12)
    assert _rel(angular_momentum_gei(q, w, h, INERTIA)) < 1e-9
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) < 1e-12
    # the wheel torque really acts on the body: the body momentum I w changes by -tau t
    lb_body = angular_momentum_gei(q, w, 0.0, INERTIA)
    l_total = angular_momentum_gei(q, w, h, INERTIA)
    assert np.linalg.norm(lb_body[-1] - lb_body[0]) > 0.5 * tau * ORBIT_S
    assert np.linalg.norm(l_total[-1] - l_total[0]) < 1e-9 * np.linalg.norm(l_total[0])


def test_kinetic_energy_conserved_torque_free() -> None:
    _, w, _ = propagate(Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=0.25, n_steps=int(ORBIT_S / 0.25))
    e = 0.5 * np.einsum("ni,ij,nj->n", w, INERTIA, w)  # 1/2 w^T I w of the rigid part (w . (w x L) = 0)
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-8


def test_rk4_fourth_order_convergence() -> None:
    def final(dt: float) -> Rotation:
        q, _, _ = propagate(Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=dt, n_steps=round(600 / dt))
        return Rotation.from_quat(q[-1])

    ref = final(0.125)
    e1 = (final(2.0).inv() * ref).magnitude()
    e2 = (final(1.0).inv() * ref).magnitude()
    assert 10.0 < e1 / e2 < 25.0  # ~16 for a fourth-order method


def test_nutation_period_matches_analytic() -> None:
    params = dataclasses.replace(
        DEFAULT_SPACECRAFT, inertia_kgm2=((16.5, 0.0, 0.0), (0.0, 19.0, 0.0), (0.0, 0.0, 17.5))
    )
    wy = math.radians(0.06)
    _, w, _ = propagate(
        [0, 0, 0, 1],
        [math.radians(0.2), wy, 0.0],
        H_NOM,
        inertia_kgm2=params.inertia(),
        dt_s=0.5,
        n_steps=2400,
    )
    x = w[:, 0]
    i = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    crossings = (i - x[i] / (x[i + 1] - x[i])) * 0.5
    period = float(np.mean(np.diff(crossings)))
    analytic = 2.0 * math.pi / params.nutation_rate_rps(wy)
    assert abs(period / analytic - 1.0) < 0.02
    # and the assumed parameters give the ~120 s of seed 002 section 7
    assert 110.0 < analytic < 130.0
    assert abs(analytic / (2.0 * math.pi * math.sqrt(16.5 * 17.5) / H_NOM) - 1.0) < 0.02


def test_external_torque_path_sign() -> None:
    """A constant inertial torque N_gei gives L_gei(t) = L0 + N_gei t (eq 4)."""
    n_gei = np.array([2e-4, -1e-4, 3e-4])

    def torque(q: Quat, frac: float) -> Vec3:
        v = rot_gei_to_body(q, (float(n_gei[0]), float(n_gei[1]), float(n_gei[2])))
        return v

    q, w, h = propagate(Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=1000, torque_fn=torque)
    l_gei = angular_momentum_gei(q, w, h, INERTIA)
    np.testing.assert_allclose(l_gei[-1] - l_gei[0], n_gei * 1000.0, atol=1e-12)


def test_external_torque_model_matches_vectorised_forms() -> None:
    rng = np.random.default_rng(7)
    params = dataclasses.replace(DEFAULT_SPACECRAFT, residual_dipole_Am2=(0.0, 0.0, 0.0))
    model = ExternalTorque(params)
    q = Rotation.random(random_state=rng).as_quat()
    r = (7.0e6, -1.0e6, 2.0e6)
    b = (1e-5, -2e-5, 3e-5)
    mu = (5.0, -3.0, 10.0)
    model.set_step(r, r, b, b, mu, (0.0, 0.0, 0.0))
    qt: Quat = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
    got = np.array(model(qt, 0.3))
    r_b = rotate_gei_to_body(q, r)
    b_b = rotate_gei_to_body(q, b)
    expected = magnetic_torque(mu, b_b)[0] + gravity_gradient_torque(r_b, params.inertia())[0]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-18)
    # gravity gradient of the order 3 n^2 dI (~1e-5 N m here)
    assert 1e-7 < np.linalg.norm(gravity_gradient_torque(r_b, params.inertia())) < 1e-4


def test_truth_loop_conserves_momentum_without_torques_or_control() -> None:
    env = analytic_environment(duration_s=ORBIT_S, dt_s=1.0)
    params = dataclasses.replace(
        DEFAULT_SPACECRAFT, gravity_gradient=False, magnetic_torque=False, env_noise_torque_Nm=0.0
    )
    tr = simulate_truth(
        env,
        params=params,
        modes=[ModeSegment(env.t_s[0], PointingMode.ORR)],
        rng=np.random.default_rng(0),
        q0_gei_body=Q0,
        omega0_body_rps=W0,
        control=ControlParams(rods_enabled=False, wheel_enabled=False),
    )
    h = tr.wheel_speed_rps * params.wheel_inertia_kgm2
    assert _rel(angular_momentum_gei(tr.q_gei_body, tr.omega_body_rps, h, params.inertia())) < 1e-9
    assert np.max(np.abs(np.linalg.norm(tr.q_gei_body, axis=1) - 1.0)) < 1e-12
    assert np.all(tr.wheel_torque_Nm == 0.0) and np.all(tr.dipole_body_Am2 == 0.0)


def test_truth_loop_with_wheel_control_conserves_momentum() -> None:
    """The pitch loop moves momentum between wheel and body only (internal torque)."""
    env = analytic_environment(duration_s=ORBIT_S, dt_s=1.0)
    params = dataclasses.replace(
        DEFAULT_SPACECRAFT, gravity_gradient=False, magnetic_torque=False, env_noise_torque_Nm=0.0
    )
    tr = simulate_truth(
        env,
        params=params,
        modes=[ModeSegment(env.t_s[0], PointingMode.ORR)],
        rng=np.random.default_rng(0),
        control=ControlParams(rods_enabled=False),
        omega0_body_rps=[0.0, math.radians(0.3), 0.0],
    )
    h = tr.wheel_speed_rps * params.wheel_inertia_kgm2
    assert np.max(np.abs(tr.wheel_torque_Nm)) > 1e-4  # the wheel worked
    assert _rel(angular_momentum_gei(tr.q_gei_body, tr.omega_body_rps, h, params.inertia())) < 1e-9


# ---------------------------------------------------------------- independent oracle
# scipy's DOP853 on the body-frame equations: eq 1 (dq/dt = 1/2 q (x) (w, 0)), eq 4
# (dL_b/dt = N_b - w x L_b), eq 5 (L_b = I w + h y, dh/dt = tau_w), not the inertial
# L_gei form that dynamics.propagate integrates.


def _oracle(n_body: np.ndarray, tau_w: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    i_inv = np.linalg.inv(INERTIA)

    def rhs(_: float, y: np.ndarray) -> np.ndarray:
        q, l_b, h = y[:4], y[4:7], y[7]
        w = i_inv @ (l_b - np.array([0.0, h, 0.0]))
        x, yq, z, s = q
        dq = 0.5 * np.array(
            [s * w[0] + yq * w[2] - z * w[1], s * w[1] + z * w[0] - x * w[2],
             s * w[2] + x * w[1] - yq * w[0], -(x * w[0] + yq * w[1] + z * w[2])]
        )  # fmt: skip
        return np.concatenate([dq, n_body - np.cross(w, l_b), [tau_w]])

    y0 = np.concatenate([Q0, INERTIA @ W0 + np.array([0.0, H_NOM, 0.0]), [H_NOM]])
    sol = solve_ivp(rhs, (0.0, float(t[-1])), y0, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t)
    assert sol.success
    y = sol.y.T
    q = y[:, :4] / np.linalg.norm(y[:, :4], axis=1, keepdims=True)
    w = (i_inv @ (y[:, 4:7] - np.outer(y[:, 7], [0.0, 1.0, 0.0])).T).T
    return q, w


@pytest.mark.parametrize(
    ("n_body", "tau_w"),
    [((0.0, 0.0, 0.0), 0.0), ((2e-4, -1e-4, 3e-4), 0.0), ((0.0, 0.0, 0.0), 1e-4)],
    ids=["torque_free", "constant_body_torque", "wheel_motor_torque"],
)
def test_propagate_matches_body_frame_oracle_over_an_orbit(
    n_body: tuple[float, float, float], tau_w: float
) -> None:
    n = np.array(n_body)
    t = np.arange(int(ORBIT_S) + 1, dtype=np.float64)

    def torque(q: Quat, frac: float) -> Vec3:
        return n_body

    q, w, h = propagate(
        Q0, W0, H_NOM, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=int(ORBIT_S),
        wheel_torque_Nm=tau_w, torque_fn=torque if np.any(n) else None,
    )  # fmt: skip
    q_ref, w_ref = _oracle(n, tau_w, t)
    att = (Rotation.from_quat(q).inv() * Rotation.from_quat(q_ref)).magnitude()
    assert np.max(att) < 5e-5  # rad; measured 6e-6 .. 1.2e-5 (RK4 at 1 s)
    assert np.max(np.abs(w - w_ref)) < 2e-6  # rad/s; measured <= 7e-7
    np.testing.assert_allclose(h, H_NOM + tau_w * t, rtol=0.0, atol=1e-12)
    # the motion is far from trivial: the attitude moves by radians, the rates by 1 deg/s
    assert np.max((Rotation.from_quat(q_ref[0]).inv() * Rotation.from_quat(q_ref)).magnitude()) > 1.0
    assert np.max(np.ptp(w_ref, axis=0)) > math.radians(1.0)


def test_pure_spin_about_y_is_the_exact_rotation() -> None:
    """Principal axes, w = (0, w_y, 0): q(t) = q0 (x) rot_y(w_y t) exactly."""
    inertia = np.diag([16.5, 19.0, 17.5])
    wy = 0.1053
    q, w, _ = propagate(Q0, [0.0, wy, 0.0], H_NOM, inertia_kgm2=inertia, dt_s=0.5, n_steps=int(2 * ORBIT_S))
    t = 0.5 * np.arange(q.shape[0])
    exact = Rotation.from_quat(Q0) * Rotation.from_rotvec(np.outer(wy * t, [0.0, 1.0, 0.0]))
    err = (Rotation.from_quat(q).inv() * exact).magnitude()
    # RK4 phase error ~ (w dt)^5 / 120 per step: measured 2.2e-5 rad after 9.7 turns
    assert np.max(err) < 5e-5
    np.testing.assert_allclose(w, np.tile([0.0, wy, 0.0], (t.size, 1)), rtol=0.0, atol=1e-5)
    # the sense: a positive rotation about +Y takes +Z toward +X (z cos a + x sin a)
    z_gei = Rotation.from_quat(q[1]).apply([0.0, 0.0, 1.0])
    x0, z0 = Rotation.from_quat(Q0).apply([1.0, 0.0, 0.0]), Rotation.from_quat(Q0).apply([0.0, 0.0, 1.0])
    assert np.dot(z_gei - z0, x0) > 0.0


def test_steady_spin_omega_is_a_relative_equilibrium() -> None:
    for h in (H_NOM, -1.1):
        w = steady_spin_omega(INERTIA, h, 0.1053)
        assert w[1] == 0.1053
        l_b = INERTIA @ w + np.array([0.0, h, 0.0])
        assert np.linalg.norm(np.cross(w, l_b)) < 1e-15
        _, ws, _ = propagate(Q0, w, h, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=600)
        assert np.max(np.abs(ws - w)) < 1e-5  # RK4 drift; measured 1e-6 rad/s
        # while a start with w exactly along +Y is not steady (products of inertia)
        _, wp, _ = propagate(Q0, [0.0, 0.1053, 0.0], h, inertia_kgm2=INERTIA, dt_s=1.0, n_steps=600)
        assert np.max(np.abs(wp[:, [0, 2]])) > 5e-4


def _env_kwargs(n: int) -> dict[str, np.ndarray]:
    t = np.arange(n, dtype=np.float64)
    return {
        "t_s": t,
        "r_gei_m": np.tile([7e6, 0.0, 0.0], (n, 1)),
        "v_gei_mps": np.tile([0.0, 7.5e3, 0.0], (n, 1)),
        "sun_gei": np.tile([0.0, 1.0, 0.0], (n, 1)),
        "b_gei_T": np.tile([0.0, 0.0, 3e-5], (n, 1)),
        "illumination": np.ones(n),
    }


def test_environment_validation_names_field() -> None:
    kw = _env_kwargs(10)
    assert Environment(**kw).dt_s == 1.0
    bad = dict(kw, b_gei_T=np.zeros((9, 3)))
    with pytest.raises(SimError, match=r"b_gei_T.*\(10, 3\).*\(9, 3\)"):
        Environment(**bad)
    t = kw["t_s"].copy()
    t[5] += 0.5
    with pytest.raises(SimError, match="t_s"):
        Environment(**dict(kw, t_s=t))
    with pytest.raises(SimError, match="sun_gei"):
        Environment(**dict(kw, sun_gei=2.0 * kw["sun_gei"]))
    with pytest.raises(SimError, match="illumination"):
        Environment(**dict(kw, illumination=np.full(10, 1.5)))


def test_mode_schedule_validation() -> None:
    env = Environment(**_env_kwargs(10))
    rng = np.random.default_rng(0)
    with pytest.raises(ScenarioError, match="strictly increasing"):
        simulate_truth(
            env,
            params=DEFAULT_SPACECRAFT,
            rng=rng,
            modes=[ModeSegment(0.0, PointingMode.ORR), ModeSegment(0.0, PointingMode.SPIN)],
        )
    with pytest.raises(ScenarioError, match="after the grid start"):
        simulate_truth(env, params=DEFAULT_SPACECRAFT, rng=rng, modes=[ModeSegment(3.0, PointingMode.ORR)])
    with pytest.raises(ScenarioError, match="unknown pointing mode"):
        ModeSegment(0.0, 42)  # type: ignore[arg-type]


def test_spacecraft_params_validation() -> None:
    with pytest.raises(SimError, match="inertia_kgm2"):
        SpacecraftParams(inertia_kgm2=((1.0, 2.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    with pytest.raises(SimError, match="wheel_speed_nominal_rps"):
        SpacecraftParams(wheel_speed_nominal_rps=1e4)
