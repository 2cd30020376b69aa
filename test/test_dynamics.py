"""Rigid body + wheel dynamics (seed 002 eqs 1-5): invariants, torque paths, nutation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.frames import rotate_gei_to_body
from sampex_att_ros.sim.control import ControlParams
from sampex_att_ros.sim.dynamics import (
    Quat,
    Vec3,
    angular_momentum_gei,
    propagate,
    quat_rotate,
    quat_rotate_inverse,
    rotational_kinetic_energy,
)
from sampex_att_ros.sim.errors import ScenarioError, SimError
from sampex_att_ros.sim.spacecraft import DEFAULT_SPACECRAFT, SpacecraftParams
from sampex_att_ros.sim.torques import ExternalTorque, gravity_gradient_torque, magnetic_torque
from sampex_att_ros.sim.truth import (
    Environment,
    ModeSegment,
    PointingMode,
    analytic_environment,
    simulate_truth,
)

ORBIT_S = 5800.0
INERTIA = DEFAULT_SPACECRAFT.inertia()
H_NOM = DEFAULT_SPACECRAFT.wheel_momentum_nominal_Nms
Q0 = Rotation.from_euler("xyz", [20.0, -35.0, 50.0], degrees=True).as_quat()
W0 = np.radians([0.6, 0.3, -0.4])  # PB705-like rates, rad/s


def _rel(l_gei: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(l_gei - l_gei[0], axis=1)) / np.linalg.norm(l_gei[0]))


def test_quat_rotate_matches_scipy() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = Rotation.random(random_state=rng).as_quat()
        v = rng.normal(size=3)
        qt: Quat = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
        vt: Vec3 = (float(v[0]), float(v[1]), float(v[2]))
        np.testing.assert_allclose(quat_rotate(qt, vt), Rotation.from_quat(q).apply(v), atol=1e-14)
        np.testing.assert_allclose(quat_rotate_inverse(qt, vt), rotate_gei_to_body(q, v)[0], atol=1e-14)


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
    e = rotational_kinetic_energy(w, INERTIA)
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
        v = quat_rotate_inverse(q, (float(n_gei[0]), float(n_gei[1]), float(n_gei[2])))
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
