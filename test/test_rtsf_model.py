"""RTSF step functions (seed 002 section 3): Jacobians against finite differences, closed
forms against scipy, the Kalman update and the Markov covariance limit of eq 11."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.frames import fss_angles
from sampex_att_ros.core.kit.ekf import (
    TAM_CAL_BORESIGHT,
    TAM_CAL_STATES,
    apply_correction,
    discrete_process_noise,
    fss_angles_model,
    fss_tangent_model,
    joseph_update,
    propagate_augmented_covariance,
    propagate_dynamic,
    propagate_kinematic,
    tam_calibrated_model,
    tam_model,
    transition_matrix,
)
from sampex_att_ros.core.kit.quat import q_exp, q_mul
from sampex_att_ros.core.rtsf.model import (
    error_dynamics_matrix,
    kinematics_rhs,
    omega_matrix,
    tam_calibration_matrix,
)
from sampex_att_ros.core.scoring import axis_errors_rad

RNG = np.random.default_rng(20260)


def _rand_q() -> np.ndarray:
    return np.asarray(Rotation.random(random_state=RNG).as_quat())


def _rotated(q: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """``q * exp(rotvec)`` (Hamilton) as an array."""
    x, y, z, w = q.tolist()
    v0, v1, v2 = rotvec.tolist()
    return np.array(q_mul((x, y, z, w), q_exp((v0, v1, v2))))


def test_kinematics_is_eq_1_and_2() -> None:
    """dq/dt = 1/2 Omega(w) q with Omega of eq 2 equals the hand-written form."""
    for _ in range(10):
        q, w = _rand_q(), RNG.normal(size=3) * 0.01
        assert np.allclose(kinematics_rhs(q, w), 0.5 * omega_matrix(w) @ q, atol=1e-16)
        # and integrates to R(q(t)) = R(q0) exp([w x] t) for a constant body rate
        q1 = propagate_kinematic(q, w, 7.0)
        ref = (Rotation.from_quat(q) * Rotation.from_rotvec(w * 7.0)).as_quat()
        assert np.allclose(q1, ref) or np.allclose(q1, -ref)


@pytest.mark.parametrize("omega", [np.zeros(3), np.array([1e-6, -2e-6, 3e-7]),
                                   np.array([0.001, 0.0105, -0.002]), np.array([0.02, -0.01, 0.015])])
@pytest.mark.parametrize(("dt", "tau"), [(5.0, 5.0), (5.0, 1.0), (5.0, 25.0), (0.5, 0.5), (60.0, 5.0)])
def test_transition_matrix_is_expm_of_eq_18(omega: np.ndarray, dt: float, tau: float) -> None:
    phi = transition_matrix(omega, dt, tau)
    ref = expm(error_dynamics_matrix(omega, tau) * dt)
    assert np.max(np.abs(phi - ref)) < 1e-9 * max(1.0, float(np.max(np.abs(ref))))


def test_propagation_jacobian_against_finite_differences() -> None:
    """x(t) = Phi x(0) for the error state of eqs 13 and 18 (kinematics, constant rate).

    Truth turns at w; the estimate starts at R(q_true) exp([alpha0 x]) and turns at
    w + Delta b(t), Delta b(t) = Delta b0 exp(-t/tau) (eq 15).  The attitude error
    alpha(t) is the rotation vector of R(q_true)^-1 R(q_hat).
    """
    w = np.array([0.004, 0.0105, -0.003])
    tau, dt = 5.0, 5.0
    phi = transition_matrix(w, dt, tau)
    q_true0 = _rand_q()
    for k in range(6):
        eps = 1e-6
        x0 = np.zeros(6)
        x0[k] = eps
        q_hat = _rotated(q_true0, x0[:3])
        q_true = q_true0.copy()
        n = 2000
        h = dt / n
        for i in range(n):  # fine Euler-midpoint steps of both attitudes
            db = x0[3:] * np.exp(-(i + 0.5) * h / tau)
            q_hat = propagate_kinematic(q_hat, w + db, h)
            q_true = propagate_kinematic(q_true, w, h)
        alpha = Rotation.from_quat(q_true).inv() * Rotation.from_quat(q_hat)
        col = alpha.as_rotvec() / eps
        # second-order terms are O(eps): the column must agree to ~1e-5 relative
        assert np.allclose(col, phi[:3, k], atol=1e-5 * max(1.0, dt)), k


def _fd_measurement(fun: Callable[[np.ndarray], np.ndarray], q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """d y / d alpha by central differences: y = V_B - h(q_hat), q_hat = q exp([alpha x])."""
    cols = []
    for k in range(3):
        d = np.zeros(3)
        d[k] = eps
        plus = fun(_rotated(q, d))
        minus = fun(_rotated(q, -d))
        cols.append(-(plus - minus) / (2 * eps))
    return np.stack(cols, axis=1)


def _tam_pred(q: np.ndarray, *, b_gei: np.ndarray) -> np.ndarray:
    return tam_model(q, b_gei)[0]


def _fss_pred(q: np.ndarray, *, sun_gei: np.ndarray) -> np.ndarray:
    return fss_angles_model(q, sun_gei)[0]


def _tangent_pred(q: np.ndarray, *, sun_gei: np.ndarray, meas: np.ndarray) -> np.ndarray:
    """Minus the residual (a prediction up to a constant) of the tangent-plane form."""
    return -fss_tangent_model(q, sun_gei, meas)[0]


def test_tam_jacobian_against_finite_differences() -> None:
    for _ in range(10):
        q = _rand_q()
        b_gei = RNG.normal(size=3) * 3e-5
        _, h = tam_model(q, b_gei)
        fd = _fd_measurement(partial(_tam_pred, b_gei=b_gei), q)
        assert np.allclose(h[:, :3], fd, atol=1e-12, rtol=1e-6)
        assert np.all(h[:, 3:] == 0.0)


def _rand_cal() -> np.ndarray:
    """Calibration states of a few mG and a few percent (model.TAM_CAL_STATES)."""
    return np.concatenate([RNG.normal(size=3) * 3e-7, RNG.normal(size=9) * 0.01])


def test_tam_calibration_matrix_is_scale_nonorthogonality_and_misalignment() -> None:
    """D = S + [m x]: its symmetric part is S, its antisymmetric part the small rotation of
    the misalignment m (to first order the rotation matrix of m minus I)."""
    cal = _rand_cal()
    d = tam_calibration_matrix(cal)
    sxx, syy, szz, sxy, sxz, syz = cal[3:9]
    assert np.allclose(0.5 * (d + d.T), [[sxx, sxy, sxz], [sxy, syy, syz], [sxz, syz, szz]])
    only_m = np.zeros(TAM_CAL_STATES)
    only_m[9:] = cal[9:]
    rot = Rotation.from_rotvec(cal[9:]).as_matrix() - np.eye(3)
    assert np.allclose(tam_calibration_matrix(only_m), rot, atol=float(cal[9:] @ cal[9:]))
    assert TAM_CAL_BORESIGHT == 10  # m_y, the rotation about +Y (the FSS boresight)
    assert np.allclose(tam_calibration_matrix(np.eye(TAM_CAL_STATES)[TAM_CAL_BORESIGHT]),
                       [[0, 0, 1], [0, 0, 0], [-1, 0, 0]])


def test_tam_calibrated_jacobian_against_finite_differences() -> None:
    """H of z = (I + D) A(q) V_I + bias on (alpha, Delta b, Delta cal), the error convention
    of eqs 12-14 (truth minus estimate for the calibration, as for b)."""
    for _ in range(10):
        q = _rand_q()
        b_gei = RNG.normal(size=3) * 3e-5
        cal = _rand_cal()
        z, h = tam_calibrated_model(q, b_gei, cal)
        assert h.shape == (3, 6 + TAM_CAL_STATES)
        assert np.allclose(z, (np.eye(3) + tam_calibration_matrix(cal)) @ tam_model(q, b_gei)[0] + cal[:3])
        fd = _fd_measurement(lambda qq, c=cal, b=b_gei: tam_calibrated_model(qq, b, c)[0], q)
        assert np.allclose(h[:, :3], fd, atol=1e-12, rtol=1e-6)
        assert np.all(h[:, 3:6] == 0.0)
        for k in range(TAM_CAL_STATES):
            eps = 1e-9 if k < 3 else 1e-6
            d = np.zeros(TAM_CAL_STATES)
            d[k] = eps
            plus = tam_calibrated_model(q, b_gei, cal + d)[0]
            col = (plus - tam_calibrated_model(q, b_gei, cal - d)[0]) / (2 * eps)
            assert np.allclose(h[:, 6 + k], col, atol=1e-15, rtol=1e-7), k


def test_augmented_covariance_is_the_block_form() -> None:
    """propagate_augmented_covariance = Phi_aug P Phi_aug^T + Q_aug with Phi_aug = diag(Phi, I)."""
    n = 6 + TAM_CAL_STATES
    a = RNG.normal(size=(n, n))
    p = a @ a.T * 1e-6
    phi = transition_matrix(np.array([0.001, 0.002, -0.001]), 5.0, 5.0)
    q_d = discrete_process_noise(np.array([0.001, 0.002, -0.001]), 5.0, 5.0, np.full(6, 1e-8))
    q_c = RNG.uniform(size=TAM_CAL_STATES) * 1e-9
    phi_aug = np.eye(n)
    phi_aug[:6, :6] = phi
    q_aug = np.zeros((n, n))
    q_aug[:6, :6] = q_d
    q_aug[6:, 6:] = np.diag(q_c)
    want = phi_aug @ p @ phi_aug.T + q_aug
    got = propagate_augmented_covariance(p, phi, q_d, q_c)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-20) and np.array_equal(got, got.T)
    six = propagate_augmented_covariance(p[:6, :6], phi, q_d, np.zeros(0))
    assert np.allclose(six, phi @ p[:6, :6] @ phi.T + q_d, rtol=1e-12, atol=1e-20)


def test_fss_jacobians_against_finite_differences() -> None:
    for _ in range(10):
        q = _rand_q()
        # a sun within 40 deg of +Y body
        s_body = Rotation.from_rotvec(RNG.normal(size=3) * 0.3).apply([0.0, 1.0, 0.0])
        sun_gei = Rotation.from_quat(q).apply(s_body)
        z, s_pred, h = fss_angles_model(q, sun_gei)
        assert np.allclose(z, np.concatenate(fss_angles(s_pred)))
        fd = _fd_measurement(partial(_fss_pred, sun_gei=sun_gei), q)
        assert np.allclose(h[:, :3], fd, atol=1e-8)
        meas = Rotation.from_rotvec(RNG.normal(size=3) * 0.01).apply(s_body)
        _, ht = fss_tangent_model(q, sun_gei, meas)
        # the residual is y = E^T (V_B - V_B_hat): H = dy/dalpha
        fdt = _fd_measurement(partial(_tangent_pred, sun_gei=sun_gei, meas=meas), q)
        assert np.allclose(ht[:, :3], fdt, atol=1e-8)


def test_correction_undoes_the_error_of_eqs_12_and_17() -> None:
    """With x* = (alpha, Delta b) exactly the error, eq 17 returns the truth.

    alpha is the axis error of core.scoring."""
    q_true = _rand_q()
    alpha = np.radians([1.0, -2.0, 0.5])
    q_hat = _rotated(q_true, alpha)
    assert np.allclose(axis_errors_rad(q_hat, q_true)[0], alpha, atol=1e-12)
    b_true = np.array([1e-4, 2e-4, -3e-4])
    db = np.array([1e-5, -1e-5, 2e-5])
    q_new, b_new = apply_correction(q_hat, b_true - db, np.concatenate([alpha, db]))
    assert (Rotation.from_quat(q_new).inv() * Rotation.from_quat(q_true)).magnitude() < 1e-10
    assert np.allclose(b_new, b_true)


def test_joseph_update_is_the_kalman_update_and_keeps_p_spd() -> None:
    a = RNG.normal(size=(6, 6))
    p = a @ a.T * 1e-4 + np.eye(6) * 1e-6
    h = np.zeros((3, 6))
    h[:, :3] = RNG.normal(size=(3, 3))
    r = np.eye(3) * 1e-3
    y = RNG.normal(size=3) * 0.01
    dx, p_new, nis = joseph_update(p, y, h, r, True, 0, 0)
    s = h @ p @ h.T + r
    k = p @ h.T @ np.linalg.inv(s)
    assert np.allclose(dx, k @ y)
    assert np.allclose(p_new, (np.eye(6) - k @ h) @ p, atol=1e-15)  # eq 21 with the optimal gain
    assert nis == pytest.approx(float(y @ np.linalg.solve(s, y)))
    dx2, p2, _ = joseph_update(p, y, h, r, False, 0, 0)
    assert np.all(dx2[3:] == 0.0) and np.allclose(dx2[:3], dx[:3])
    for m in (p_new, p2):
        assert np.allclose(m, m.T) and np.linalg.eigvalsh(m)[0] > 0.0
    # the consider update never reduces the b variance below what it was
    assert np.all(np.diag(p2)[3:] <= np.diag(p)[3:] + 1e-18)
    # consider states by index: their correction is zero, the others' gain is still optimal
    # for the states it updates (eq 21 with the consider rows of K zeroed), P(+) stays SPD
    dx3, p3, _ = joseph_update(p, y, h, r, True, 4, 5)
    assert dx3[4] == 0.0 and np.allclose(dx3[[0, 1, 2, 3, 5]], dx[[0, 1, 2, 3, 5]])
    assert np.allclose(p3, p3.T) and np.linalg.eigvalsh(p3)[0] > 0.0 and p3[4, 4] <= p[4, 4] + 1e-18


def test_b_covariance_converges_to_p_inf_of_eq_11() -> None:
    """Without measurements the b variances of eq 19 tend to p_inf = Q tau / 2 (eq 11, Figure 1)."""
    for tau in (1.0, 5.0, 25.0):
        dt, p_inf = 5.0, 3e-8
        qc = np.array([1.5e-7] * 3 + [2 * p_inf / tau] * 3)
        p = np.diag([1e-4] * 3 + [1e-4] * 3)
        w = np.array([0.0, 0.00105, 0.0])
        for _ in range(400):
            phi = transition_matrix(w, dt, tau)
            p = phi @ p @ phi.T + discrete_process_noise(w, dt, tau, qc)
        assert np.allclose(np.diag(p)[3:], p_inf, rtol=1e-3)


def test_discrete_process_noise_matches_van_loan() -> None:
    """Q_d against the exact Van Loan construction expm([[-F, Q], [0, F^T]] dt), for the
    closed-form integrand (Q = diag(q_a I, q_b I)) and the general quadrature (any diagonal Q)."""
    cases = [(np.array([0.001, 0.0105, -0.002]), 5.0, 5.0), (np.array([0.02, -0.01, 0.015]), 5.0, 1.0),
             (np.zeros(3), 0.5, 0.5)]
    for (w, dt, tau), qc in [(c, q) for c in cases
                             for q in (np.array([1.5e-7] * 3 + [1.2e-8] * 3),  # closed form
                                       np.array([2e-9, 1.5e-7, 3e-9, 1e-10, 1.2e-8, 2e-10]))]:
        f = error_dynamics_matrix(w, tau)
        m = np.zeros((12, 12))
        m[:6, :6] = -f
        m[:6, 6:] = np.diag(qc)
        m[6:, 6:] = f.T
        e = expm(m * dt)
        qd_ref = e[6:, 6:].T @ e[:6, 6:]
        qd = discrete_process_noise(w, dt, tau, qc)
        assert np.allclose(qd, qd_ref, rtol=1e-4, atol=1e-6 * float(np.max(np.abs(qd_ref))))


def test_torque_free_propagation_conserves_momentum_and_matches_a_reference() -> None:
    """Eqs 1, 4, 5 by RK4 against a tight scipy integration over 600 s at PB705-like rates.

    600 s of propagation alone (no sun, e.g. co-alignment) must cost well under the
    2 deg knowledge requirement: below 1/20 of it with the default 5 s step; halving
    the step must shrink the error by more than 8 (fourth order: 16).
    """
    inertia = np.array([[16.5, 0.15, 0.0], [0.15, 19.0, 0.1], [0.0, 0.1, 17.5]])
    inv = np.linalg.inv(inertia)
    hw = np.array([0.0, 0.89, 0.0])
    q0 = _rand_q()
    w0 = np.radians([0.3, 0.25, -0.4])

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, lb = y[:4] / np.linalg.norm(y[:4]), y[4:]
        w = inv @ (lb - hw)
        return np.concatenate([kinematics_rhs(q, w), -np.cross(w, lb)])

    ref = solve_ivp(rhs, (0.0, 600.0), np.concatenate([q0, inertia @ w0 + hw]), rtol=1e-12, atol=1e-14)
    q_ref = ref.y[:4, -1] / np.linalg.norm(ref.y[:4, -1])
    errs = []
    for step in (5.0, 2.5):
        q, lb = q0, inertia @ w0 + hw
        for _ in range(120):
            q, lb, w = propagate_dynamic(q, lb, 5.0, inertia, inv, hw, hw, np.zeros(3), *[np.zeros(3)] * 4,
                                         False, False, step)
        errs.append(np.degrees((Rotation.from_quat(q).inv() * Rotation.from_quat(q_ref)).magnitude()))
    assert errs[0] < 0.1
    assert errs[1] < errs[0] / 8.0
    l_gei0 = Rotation.from_quat(q0).apply(inertia @ w0 + hw)
    assert np.allclose(Rotation.from_quat(q).apply(lb), l_gei0, rtol=1e-6, atol=1e-8)
    assert np.allclose(w, inv @ (lb - hw))


def test_propagation_with_magnetic_and_gravity_gradient_torques() -> None:
    """Eq 4 with N = mu x A(q) B + 3 mu_E / r^3 r_hat x I r_hat and a changing wheel momentum,
    against scipy with the torques written independently here (30 s, 1 s steps)."""
    inertia = np.array([[17.0, 0.2, 0.0], [0.2, 18.5, 0.1], [0.0, 0.1, 17.0]])
    inv = np.linalg.inv(inertia)
    mu = np.array([20.0, -10.0, 5.0])  # A m^2, a strong torque to make it visible
    b0, b1 = np.array([2e-5, -1e-5, 3e-5]), np.array([2.2e-5, -0.8e-5, 2.9e-5])
    r0, r1 = np.array([6.9e6, 1e6, 0.5e6]), np.array([6.85e6, 1.2e6, 0.6e6])
    h0, h1 = np.array([0.0, 0.89, 0.0]), np.array([0.0, 0.80, 0.0])
    dt = 30.0

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        f = t / dt
        q, lb = y[:4] / np.linalg.norm(y[:4]), y[4:]
        hw = h0 + f * (h1 - h0)
        w = inv @ (lb - hw)
        a = Rotation.from_quat(q).as_matrix().T
        rb = a @ (r0 + f * (r1 - r0))
        u = rb / np.linalg.norm(rb)
        n = np.cross(mu, a @ (b0 + f * (b1 - b0))) + 3 * 3.986004418e14 / np.linalg.norm(rb) ** 3 * np.cross(
            u, inertia @ u)
        return np.concatenate([0.5 * omega_matrix(w) @ q, n - np.cross(w, lb)])

    q0 = _rand_q()
    l0 = inertia @ np.radians([0.1, 0.3, -0.2]) + h0
    ref = solve_ivp(rhs, (0.0, dt), np.concatenate([q0, l0]), rtol=1e-12, atol=1e-15)
    q, lb, _ = propagate_dynamic(q0, l0, dt, inertia, inv, h0, h1, mu, b0, b1, r0, r1, True, True, 1.0)
    # far below the rate noise of section 4 (1.7e-4 rad/s, i.e. ~3e-3 N m s of momentum)
    assert np.allclose(lb, ref.y[4:, -1], rtol=0.0, atol=1e-6)
    q_ref = ref.y[:4, -1] / np.linalg.norm(ref.y[:4, -1])
    assert (Rotation.from_quat(q).inv() * Rotation.from_quat(q_ref)).magnitude() < 1e-6
    # and the torque made a difference
    _, l_free, _ = propagate_dynamic(q0, l0, dt, inertia, inv, h0, h1, mu, b0, b1, r0, r1, False, False, 1.0)
    assert np.linalg.norm(l_free - lb) > 1e-4
