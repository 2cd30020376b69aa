"""The TAM-only deterministic algorithm (seed 002 section 7, eqs 23-26) on synthetic data.

Truth: a torque-free momentum-bias rigid body (inertia with products, wheel momentum
along +Y) integrated tightly by scipy, seen through a smoothly turning reference
field; the magnetometer reads B_body = A(t) B_ref(t) every 5 s (the playback
period), batches of 100 s as in section 7.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.rtsf.da import DaSolution, chain_solutions, da_solutions, fit_derivatives

INERTIA = np.array([[16.5, 0.15, 0.0], [0.15, 19.0, 0.1], [0.0, 0.1, 17.5]])
H_BODY = np.array([0.0, 0.89, 0.0])
N_ORBIT = 1.08e-3  # rad/s


def _ref_field(t: np.ndarray) -> np.ndarray:
    """A reference field turning at twice the orbit rate (a dipole seen from orbit), T, GEI."""
    return 3e-5 * np.stack([np.cos(2 * N_ORBIT * t), 0.8 * np.sin(2 * N_ORBIT * t),
                            0.4 + 0.3 * np.sin(N_ORBIT * t)], axis=-1)


def _truth(w0_dps: tuple[float, float, float], t_end: float) -> tuple[np.ndarray, ...]:
    inv = np.linalg.inv(INERTIA)

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, lb = y[:4] / np.linalg.norm(y[:4]), y[4:]
        w = inv @ (lb - H_BODY)
        x, yy, z, s = q
        dq = 0.5 * np.array([s * w[0] + yy * w[2] - z * w[1], s * w[1] + z * w[0] - x * w[2],
                             s * w[2] + x * w[1] - yy * w[0], -(x * w[0] + yy * w[1] + z * w[2])])
        return np.concatenate([dq, -np.cross(w, lb)])

    t = np.arange(0.0, t_end + 1e-9, 5.0)
    q0 = Rotation.from_euler("xyz", [20.0, -40.0, 70.0], degrees=True).as_quat()
    w0 = np.radians(np.asarray(w0_dps))
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, INERTIA @ w0 + H_BODY]), t_eval=t,
                    rtol=1e-11, atol=1e-13)
    q = sol.y[:4].T / np.linalg.norm(sol.y[:4].T, axis=1, keepdims=True)
    lb = sol.y[4:].T
    w = (inv @ (lb - H_BODY).T).T
    b_ref = _ref_field(t)
    b_body = Rotation.from_quat(q).apply(b_ref, inverse=True)
    return t, q, w, b_ref, b_body


def _errors(sol: DaSolution, q_true: np.ndarray, w_true: np.ndarray) -> tuple[float, float]:
    att = np.degrees((Rotation.from_quat(sol.q_gei_body).inv() * Rotation.from_quat(q_true)).magnitude())
    rate = np.degrees(np.linalg.norm(sol.omega_body_rps - w_true))
    return float(att), float(rate)


def test_fit_derivatives_of_a_polynomial_are_exact() -> None:
    t = np.arange(0.0, 101.0, 5.0) + 1e9
    tc = 1e9 + 50.0
    v = np.stack([(t - tc) ** 2 * 3.0 + 2.0 * (t - tc) + 1.0, (t - tc) ** 3, np.ones_like(t)], axis=1)
    d = fit_derivatives(t, v, tc, 3)
    assert np.allclose(d[0], [1.0, 0.0, 1.0], atol=1e-9)
    assert np.allclose(d[1], [2.0, 0.0, 0.0], atol=1e-9)
    assert np.allclose(d[2], [6.0, 0.0, 0.0], atol=1e-9)


def test_da_recovers_attitude_and_rate_and_the_chain_rejects_the_spurious_solution() -> None:
    """1-RPO-like rates with nutation: a solution within the section 7 accuracy (1.5 deg,
    0.01 deg/s) is found in every batch; a second, spurious one exists; chaining the
    batches by the constancy of L in the reference frame picks the true one."""
    t, q, w, b_ref, b_body = _truth((0.02, 0.06, -0.02), 400.0)
    batches, true_idx = [], []
    for k0 in range(0, 40, 5):  # batches every 25 s
        sl = slice(k0, k0 + 21)  # 100 s
        sols = da_solutions(t[sl], b_body[sl], b_ref[sl], np.tile(H_BODY, (21, 1)), np.zeros(3), INERTIA,
                            degree=4)
        c = k0 + 10
        assert sols and sols[0].t_s == t[c]
        errs = [_errors(s, q[c], w[c]) for s in sols]
        good = [i for i, (ea, er) in enumerate(errs) if ea < 1.5 and er < 0.01]
        assert len(good) == 1, errs
        assert len(sols) >= 2, "the case must hold a spurious solution to reject"
        assert all(errs[i][0] > 10.0 for i in range(len(sols)) if i not in good)
        batches.append(sols)
        true_idx.append(good[0])
    idx, worst = chain_solutions(batches[:4], tolerance=0.1)
    assert idx == true_idx[:4]
    assert worst < 0.1
    idx, _ = chain_solutions(batches[4:], tolerance=0.1)
    assert idx == true_idx[4:]


def test_chain_refuses_inconsistent_batches() -> None:
    t, _, _, b_ref, b_body = _truth((0.02, 0.06, -0.02), 200.0)
    s1 = da_solutions(t[:21], b_body[:21], b_ref[:21], np.tile(H_BODY, (21, 1)), np.zeros(3), INERTIA,
                      degree=4)
    # a batch of another spacecraft state (L differs): no chain within 10 %
    t2, _, _, b_ref2, b_body2 = _truth((0.3, -0.2, 0.25), 200.0)
    s2 = da_solutions(t2[:21] + 25.0, b_body2[:21], b_ref2[:21], np.tile(H_BODY, (21, 1)), np.zeros(3),
                      INERTIA, degree=4)
    assert s1 and s2
    idx, worst = chain_solutions([s1, s2], tolerance=0.01)
    assert idx is None and worst > 0.01
    assert chain_solutions([s1, []], tolerance=0.1)[0] is None


def test_degenerate_batches_give_no_solution_and_never_raise() -> None:
    t = np.arange(0.0, 101.0, 5.0)
    h = np.tile(H_BODY, (t.shape[0], 1))
    const = np.tile([2e-5, 1e-5, -3e-5], (t.shape[0], 1))
    assert da_solutions(t, const, const, h, np.zeros(3), INERTIA) == []
    rng = np.random.default_rng(3)
    noise = rng.normal(size=(t.shape[0], 3)) * 3e-5
    for sol in da_solutions(t, noise, const + noise[::-1] * 0.1, h, np.zeros(3), INERTIA):
        assert np.all(np.isfinite(sol.q_gei_body)) and np.linalg.norm(sol.omega_body_rps) <= 0.05
