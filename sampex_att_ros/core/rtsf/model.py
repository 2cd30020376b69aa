"""Pure step functions of the RTSF (seed 002 section 3): propagation, Jacobians, updates.

Conventions (DESIGN section 3, :mod:`sampex_att_ros.core.astro.frames`): ``q`` is
``q_gei_body`` (x, y, z, w), ``v_gei = R(q) v_body`` and the seed's attitude
matrix is ``A(q) = R(q)^T`` (v_body = A v_gei).  Numerically ``q`` is the seed's
(Shuster's) quaternion, so eqs 1-2 apply to it unchanged: ``dq/dt = 1/2 Omega(w) q``
with ``Omega(w) = [[-[w x], w], [-w^T, 0]]`` (eq 3 defines ``[w x]``), which is
the Hamilton product ``1/2 q * (w, 0)``.

Error state (eqs 12-16): ``x = (alpha, Delta b)`` with ``A(q_hat) = A(dq) A(q_true)``,
``dq ~ (alpha/2, 1)``, i.e. ``R(q_hat) = R(q_true) exp([alpha x])``: ``alpha`` is the
rotation vector of ``R(q_true)^-1 R(q_hat)`` (the body-axis errors of
:func:`sampex_att_ros.core.scoring.axis_errors_rad`).  ``b_hat = b_true - Delta b``
(eq 14), so ``omega_hat = omega_true + Delta b + eta_w`` (eq 15).

Quaternion products are the plain-float ones of :mod:`sampex_att_ros.core.kit.quat` (a
measured hot loop: the filter calls these ~20,000 times a day; scipy's Rotation costs
~10 us per call).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.kit.quat import propagate_body_rate, q_dot, q_exp, q_mul, q_norm, rot_gei_to_body

__all__ = [
    "MU_EARTH_M3PS2",
    "TAM_CAL_BORESIGHT",
    "TAM_CAL_STATES",
    "apply_correction",
    "cross3",
    "discrete_process_noise",
    "error_dynamics_matrix",
    "fss_angles_model",
    "fss_tangent_model",
    "gravity_gradient_torque",
    "joseph_update",
    "kinematics_rhs",
    "omega_matrix",
    "propagate_augmented_covariance",
    "propagate_dynamic",
    "propagate_kinematic",
    "skew",
    "tam_calibrated_model",
    "tam_calibration_matrix",
    "tam_model",
    "transition_matrix",
]

#: Earth's gravitational parameter (WGS-84), m^3/s^2 (gravity gradient, eq 4).
MU_EARTH_M3PS2 = 3.986004418e14


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of two 3-vectors (numpy.cross costs ~20 us on (3,) arrays)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def skew(v: FloatArray) -> FloatArray:
    """``[v x]`` of eq 3, (3, 3)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def omega_matrix(w: FloatArray) -> FloatArray:
    """``Omega(w)`` of eq 2, (4, 4), acting on (x, y, z, w) quaternions."""
    m = np.zeros((4, 4))
    m[:3, :3] = -skew(w)
    m[:3, 3] = w
    m[3, :3] = -w
    return m


def _body_of(q: FloatArray, v_gei: FloatArray) -> tuple[float, float, float]:
    """``A(q) v`` (v_body of eq 20, ``A = R(q)^T``) as three floats (hot loop: no 3x3 array)."""
    x, y, z, w = q.tolist()
    v0, v1, v2 = v_gei.tolist()
    return rot_gei_to_body((x, y, z, w), (v0, v1, v2))


def kinematics_rhs(q: FloatArray, omega_body_rps: FloatArray) -> FloatArray:
    """``dq/dt = 1/2 Omega(omega) q`` (eqs 1-2), (4,)."""
    x, y, z, w = q.tolist()
    wx, wy, wz = omega_body_rps.tolist()
    return np.array(q_dot((x, y, z, w), (wx, wy, wz)))


def gravity_gradient_torque(r_body_m: FloatArray, inertia_kgm2: FloatArray) -> FloatArray:
    """Gravity-gradient torque ``3 mu / |r|^3  r_hat x (I r_hat)`` (body, N m), ``r`` in body."""
    rn = math.sqrt(float(r_body_m @ r_body_m))
    if not rn > 0.0:
        return np.zeros(3)
    u = r_body_m / rn
    return 3.0 * MU_EARTH_M3PS2 / rn**3 * cross3(u, inertia_kgm2 @ u)


def propagate_dynamic(
    q: FloatArray,
    l_body_Nms: FloatArray,
    dt_s: float,
    *,
    inertia_kgm2: FloatArray,
    inertia_inv: FloatArray,
    h0_body_Nms: FloatArray,
    h1_body_Nms: FloatArray,
    dipole_body_Am2: FloatArray,
    b0_gei_T: FloatArray | None,
    b1_gei_T: FloatArray | None,
    r0_gei_m: FloatArray | None,
    r1_gei_m: FloatArray | None,
    max_step_s: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Integrate eqs 1 and 4 over ``dt_s`` by classical Runge-Kutta (steps <= ``max_step_s``).

    ``omega = I^-1 (L - h)`` (eq 5) with the wheel momentum ``h`` linear between
    ``h0`` (start) and ``h1`` (end) (the wheel torque is implicit through h,
    section 3); torques: ``N_mag = mu x B`` with ``B = A(q) B_gei`` (B_gei linear
    between ``b0`` and ``b1``; None: no magnetic torque) and the gravity gradient
    (``r`` linear; None: none).  Returns ``(q, L, omega)`` at the end, q normalised,
    omega = ``I^-1 (L - h1)`` (section 3: "the uncorrected rates at t_k+1").
    """
    n = max(1, math.ceil(dt_s / max_step_s - 1e-9))
    step = dt_s / n
    # Plain floats: this is the filter's hot loop (~4x faster than numpy on 3-vectors);
    # tested against a tight scipy integration (test_rtsf_model).
    (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = inertia_inv.tolist()
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = inertia_kgm2.tolist()
    h00, h01, h02 = _floats3(h0_body_Nms)
    h10, h11, h12 = _floats3(h1_body_Nms)
    dh0, dh1, dh2 = h10 - h00, h11 - h01, h12 - h02
    mu0, mu1, mu2 = _floats3(dipole_body_Am2)
    mag = b0_gei_T is not None and b1_gei_T is not None
    gg = r0_gei_m is not None and r1_gei_m is not None
    bx0, by0, bz0 = _floats3(b0_gei_T) if b0_gei_T is not None else (0.0, 0.0, 0.0)
    bx1, by1, bz1 = _floats3(b1_gei_T) if b1_gei_T is not None else (0.0, 0.0, 0.0)
    dbx, dby, dbz = bx1 - bx0, by1 - by0, bz1 - bz0
    rx0, ry0, rz0 = _floats3(r0_gei_m) if r0_gei_m is not None else (0.0, 0.0, 0.0)
    rx1, ry1, rz1 = _floats3(r1_gei_m) if r1_gei_m is not None else (0.0, 0.0, 0.0)
    drx, dry, drz = rx1 - rx0, ry1 - ry0, rz1 - rz0
    k_gg = 3.0 * MU_EARTH_M3PS2

    def rhs(tf: float, y: list[float]) -> list[float]:
        qx, qy, qz, qw, l0, l1, l2 = y
        v0, v1, v2 = l0 - h00 - tf * dh0, l1 - h01 - tf * dh1, l2 - h02 - tf * dh2
        w0 = i00 * v0 + i01 * v1 + i02 * v2
        w1 = i10 * v0 + i11 * v1 + i12 * v2
        w2 = i20 * v0 + i21 * v1 + i22 * v2
        t0 = t1 = t2 = 0.0
        if mag or gg:
            # A(q) = R(q)^T rows
            a00 = 1 - 2 * (qy * qy + qz * qz)
            a01 = 2 * (qx * qy + qw * qz)
            a02 = 2 * (qx * qz - qw * qy)
            a10 = 2 * (qx * qy - qw * qz)
            a11 = 1 - 2 * (qx * qx + qz * qz)
            a12 = 2 * (qy * qz + qw * qx)
            a20 = 2 * (qx * qz + qw * qy)
            a21 = 2 * (qy * qz - qw * qx)
            a22 = 1 - 2 * (qx * qx + qy * qy)
            if mag:
                g0, g1, g2 = bx0 + tf * dbx, by0 + tf * dby, bz0 + tf * dbz
                c0 = a00 * g0 + a01 * g1 + a02 * g2
                c1 = a10 * g0 + a11 * g1 + a12 * g2
                c2 = a20 * g0 + a21 * g1 + a22 * g2
                t0 = mu1 * c2 - mu2 * c1
                t1 = mu2 * c0 - mu0 * c2
                t2 = mu0 * c1 - mu1 * c0
            if gg:
                g0, g1, g2 = rx0 + tf * drx, ry0 + tf * dry, rz0 + tf * drz
                u0 = a00 * g0 + a01 * g1 + a02 * g2
                u1 = a10 * g0 + a11 * g1 + a12 * g2
                u2 = a20 * g0 + a21 * g1 + a22 * g2
                rn = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
                if rn > _MIN_GG_RADIUS_M:  # no gravity-gradient torque for an implausible position
                    u0, u1, u2 = u0 / rn, u1 / rn, u2 / rn
                    j0 = m00 * u0 + m01 * u1 + m02 * u2
                    j1 = m10 * u0 + m11 * u1 + m12 * u2
                    j2 = m20 * u0 + m21 * u1 + m22 * u2
                    k = k_gg / rn**3
                    t0 += k * (u1 * j2 - u2 * j1)
                    t1 += k * (u2 * j0 - u0 * j2)
                    t2 += k * (u0 * j1 - u1 * j0)
        return [
            0.5 * (qw * w0 + qy * w2 - qz * w1),
            0.5 * (qw * w1 + qz * w0 - qx * w2),
            0.5 * (qw * w2 + qx * w1 - qy * w0),
            -0.5 * (qx * w0 + qy * w1 + qz * w2),
            t0 - (w1 * l2 - w2 * l1),
            t1 - (w2 * l0 - w0 * l2),
            t2 - (w0 * l1 - w1 * l0),
        ]

    y = _floats(q) + _floats(l_body_Nms)
    half, sixth = 0.5 * step, step / 6.0
    for i in range(n):
        f0, fm, f1 = i / n, (i + 0.5) / n, (i + 1.0) / n
        k1 = rhs(f0, y)
        k2 = rhs(fm, [a + half * b for a, b in zip(y, k1)])  # noqa: B905 (7 and 7)
        k3 = rhs(fm, [a + half * b for a, b in zip(y, k2)])  # noqa: B905
        k4 = rhs(f1, [a + step * b for a, b in zip(y, k3)])  # noqa: B905
        y = [a + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
             for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]  # noqa: B905
        nq = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
        y[0], y[1], y[2], y[3] = y[0] / nq, y[1] / nq, y[2] / nq, y[3] / nq
    l0, l1, l2 = y[4] - h10, y[5] - h11, y[6] - h12
    w_end = np.array([i00 * l0 + i01 * l1 + i02 * l2, i10 * l0 + i11 * l1 + i12 * l2,
                      i20 * l0 + i21 * l1 + i22 * l2])
    return np.array(y[:4]), np.array(y[4:]), w_end


def _floats(v: FloatArray) -> list[float]:
    """The entries of a 1-d array as Python floats (plain-float arithmetic in the hot loops)."""
    out: list[float] = np.asarray(v, dtype=np.float64).tolist()
    return out


def _floats3(v: FloatArray) -> list[float]:
    """:func:`_floats` of a 3-vector, checked."""
    out = _floats(v)
    if len(out) != 3:
        raise ValueError(f"expected a 3-vector, got {len(out)} entries")
    return out


def propagate_kinematic(q: FloatArray, omega_body_rps: FloatArray, dt_s: float) -> FloatArray:
    """Eq 1 for a constant rate, exactly: ``q(t+dt) = q * exp(omega dt)`` (Hamilton), normalised."""
    x, y, z, w = q.tolist()
    wx, wy, wz = omega_body_rps.tolist()
    out = np.array(propagate_body_rate((x, y, z, w), (wx, wy, wz), float(dt_s)))
    return out / math.sqrt(float(out @ out))


def error_dynamics_matrix(omega_body_rps: FloatArray, tau_s: float) -> FloatArray:
    """``F(omega_hat)`` of eq 18, (6, 6): ``[[-[w x], I], [0, -I/tau]]``."""
    f = np.zeros((6, 6))
    f[:3, :3] = -skew(omega_body_rps)
    f[:3, 3:] = np.eye(3)
    f[3:, 3:] = -np.eye(3) / tau_s
    return f


def transition_matrix(omega_body_rps: FloatArray, dt_s: float, tau_s: float) -> FloatArray:
    """``Phi = expm(F dt)`` of eq 18 for a constant ``omega_hat``, in closed form, (6, 6).

    With ``W = [w x]``, ``|w| = s``, ``a = 1/tau``:
    ``Phi_11 = exp(-W dt) = I - sin(s dt)/s W + (1 - cos(s dt))/s^2 W^2`` (Rodrigues),
    ``Phi_22 = exp(-a dt) I``, ``Phi_21 = 0`` and
    ``Phi_12 = int_0^dt exp(-W u) exp(-a (dt - u)) du = c0 I - c1 W + c2 W^2`` with
    ``c0 = (1 - e^{-a dt})/a``, ``c1 = S/s``, ``c2 = (c0 - C)/s^2``, where
    ``S = [a sin(s dt) - s cos(s dt) + s e^{-a dt}]/(a^2 + s^2)`` and
    ``C = [a cos(s dt) + s sin(s dt) - a e^{-a dt}]/(a^2 + s^2)`` are the integrals
    of ``e^{-a(dt-u)} sin(s u)`` and ``cos(s u)``.  For ``s dt < 1e-3`` the series
    limits are used.  (Tested against scipy.linalg.expm.)
    """
    wv, s = _rate_parts(omega_body_rps)
    sin_s, one_cos, c0, c1, c2, e = _phi_coefficients(s, dt_s, 1.0 / tau_s)
    a11 = _block(1.0, -sin_s, one_cos, wv)
    a12 = _block(c0, -c1, c2, wv)
    return np.array([a11[0] + a12[0], a11[1] + a12[1], a11[2] + a12[2],
                     [0.0, 0.0, 0.0, e, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, e, 0.0],
                     [0.0, 0.0, 0.0, 0.0, 0.0, e]])


_EYE3 = np.eye(3)


def _rate_parts(omega_body_rps: FloatArray) -> tuple[tuple[float, float, float], float]:
    """``(w_x, w_y, w_z)`` as floats and ``s = |w|``."""
    wx, wy, wz = _floats3(omega_body_rps)
    return (wx, wy, wz), math.sqrt(wx * wx + wy * wy + wz * wz)


def _block(x: float, y: float, z: float, wv: tuple[float, float, float]) -> list[list[float]]:
    """The 3x3 ``x I + y W + z W^2`` as nested lists, ``W = [w x]`` (eq 3) and
    ``W^2 = w w^T - |w|^2 I`` (diagonal ``-(w_j^2 + w_k^2)``, as ``W @ W`` sums it).

    Every 3x3 block of Phi and Q_d (eqs 18-19) has this form; building it entry by entry
    costs less than the numpy expression on 3x3 arrays (the filter's hot loop)."""
    wx, wy, wz = wv
    xx, yy, zz = wx * wx, wy * wy, wz * wz
    zxy, zxz, zyz = z * (wx * wy), z * (wx * wz), z * (wy * wz)
    return [[x + z * (-zz - yy), -y * wz + zxy, y * wy + zxz],
            [y * wz + zxy, x + z * (-zz - xx), -y * wx + zyz],
            [-y * wy + zxz, y * wx + zyz, x + z * (-yy - xx)]]


def _phi(w: FloatArray, w2: FloatArray, s: float, dt_s: float, a: float) -> FloatArray:
    """Phi of :func:`transition_matrix` from ``W = [w x]``, ``W^2``, ``|w|``, dt and 1/tau."""
    sin_s, one_cos, c0, c1, c2, e = _phi_coefficients(s, dt_s, a)
    phi = np.zeros((6, 6))
    phi[:3, :3] = _EYE3 - sin_s * w + one_cos * w2
    phi[:3, 3:] = c0 * _EYE3 - c1 * w + c2 * w2
    phi[3, 3] = phi[4, 4] = phi[5, 5] = e
    return phi


def _phi_coefficients(s: float, dt_s: float, a: float) -> tuple[float, float, float, float, float, float]:
    """``(sin(s dt)/s, (1 - cos(s dt))/s^2, c0, c1, c2, e^{-a dt})``: the scalars of
    :func:`transition_matrix`, ``Phi_11 = I - (sin/s) W + ((1-cos)/s^2) W^2``,
    ``Phi_12 = c0 I - c1 W + c2 W^2``, ``Phi_22 = e I``."""
    e = math.exp(-a * dt_s)
    c0 = (1.0 - e) / a
    if s * dt_s < 1e-3:
        # series in s: sin(su)/s ~ u - s^2 u^3/6, (1 - cos(su))/s^2 ~ u^2/2 - s^2 u^4/24
        m1, m2, m3, m4 = _moments_1_to_4(a, dt_s)
        c1 = m1 - s * s * m3 / 6.0
        c2 = m2 / 2.0 - s * s * m4 / 24.0
        sin_s, one_cos = dt_s - (s * dt_s) ** 2 * dt_s / 6.0, dt_s**2 / 2.0 - s * s * dt_s**4 / 24.0
    else:
        sd, cd = math.sin(s * dt_s), math.cos(s * dt_s)
        den = a * a + s * s
        big_s = (a * sd - s * cd + s * e) / den
        big_c = (a * cd + s * sd - a * e) / den
        c1 = big_s / s
        c2 = (c0 - big_c) / (s * s)
        sin_s, one_cos = sd / s, (1.0 - cd) / (s * s)
    return sin_s, one_cos, c0, c1, c2, e


def _moments_1_to_4(a: float, dt: float) -> tuple[float, float, float, float]:
    """:func:`_moment` for k = 1..4 from one pass of its recursion (the same values)."""
    if a * dt < 1e-3:
        m = [dt ** (k + 1) / (k + 1) - a * (dt ** (k + 2) / (k + 1) - dt ** (k + 2) / (k + 2))
             for k in (1, 2, 3, 4)]
        return m[0], m[1], m[2], m[3]
    val = (1.0 - math.exp(-a * dt)) / a
    out = []
    for j in (1, 2, 3, 4):
        val = dt**j / a - (j / a) * val
        out.append(val)
    return out[0], out[1], out[2], out[3]


def _moment(a: float, dt: float, k: int) -> float:
    """``int_0^dt u^k e^{-a (dt - u)} du`` (exact, by recursion on k)."""
    # I_k = dt^k / a - (k / a) I_{k-1}, I_0 = (1 - e^{-a dt}) / a; stable for a dt not tiny
    if a * dt < 1e-3:
        # e^{-a(dt-u)} ~ 1 - a (dt - u)
        return dt ** (k + 1) / (k + 1) - a * (dt ** (k + 2) / (k + 1) - dt ** (k + 2) / (k + 2))
    val = (1.0 - math.exp(-a * dt)) / a
    for j in range(1, k + 1):
        val = dt**j / a - (j / a) * val
    return val


#: 3-point Gauss-Legendre nodes and weights on [0, 1].
#: Positions closer to the Earth's centre than this (m; below the surface) are bad input:
#: the gravity-gradient torque (eq 6) is left out rather than blown up.
_MIN_GG_RADIUS_M = 6.0e6

_GL_X = (0.5 - math.sqrt(0.15), 0.5, 0.5 + math.sqrt(0.15))
_GL_W = (5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0)


def discrete_process_noise(
    omega_body_rps: FloatArray, dt_s: float, tau_s: float, q_density: FloatArray
) -> FloatArray:
    """``Q_d = int_0^dt Phi(s) Q Phi(s)^T ds`` (eq 19 over one step), (6, 6).

    ``q_density`` (6,) is the diagonal spectral density Q of eq 19 (section 4).  The
    integral is taken by composite 3-point Gauss-Legendre quadrature, one panel per
    tau of the step, with the closed-form Phi of :func:`transition_matrix` (exact for
    integrands of degree 5; e^{-2s/tau} over one tau is resolved to ~1e-5 relative),
    so the b variance without measurements tends to p_inf = Q tau / 2 of eq 11
    (Figure 1); a trapezoidal rule would overshoot it by 31 % at dt = tau.

    Closed form of the integrand (the filter's case, Q = diag(q_a I, q_b I) as in
    section 4).  With ``Phi(u) = [[A, B], [0, e I]]`` (:func:`transition_matrix`:
    ``A = exp(-W u)``, ``B = c0 I - c1 W + c2 W^2``, ``e = e^{-u/tau}``, ``W = [w x]``,
    ``W^T = -W``, ``W^3 = -s^2 W``, ``s = |w|``):
    ``Phi Q Phi^T = [[q_a A A^T + q_b B B^T, q_b e B], [q_b e B^T, q_b e^2 I]]`` with
    ``A A^T = I`` (a rotation) and
    ``B B^T = (c0 I - c1 W + c2 W^2)(c0 I + c1 W + c2 W^2)
            = c0^2 I + (2 c0 c2 - c1^2 - s^2 c2^2) W^2``.
    Every block is ``x I + y W + z W^2``, so the quadrature sums five scalars per node
    and builds one 6x6 matrix (the filter's hot loop: ~20,000 calls a day).  A Q
    without that block structure takes the general matrix quadrature.
    """
    panels = max(1, math.ceil(dt_s / tau_s - 1e-9))
    width = dt_s / panels
    wv, s = _rate_parts(omega_body_rps)
    a = 1.0 / tau_s
    qv = np.asarray(q_density, dtype=np.float64).tolist()
    q_a, q_b = qv[0], qv[3]
    if not (qv[1] == qv[2] == q_a and qv[4] == qv[5] == q_b):
        wm = skew(omega_body_rps)
        wm2 = wm @ wm
        qd = np.zeros((6, 6))
        for k in range(panels):
            for x, w in zip(_GL_X, _GL_W, strict=True):
                phi = _phi(wm, wm2, s, (k + x) * width, a)
                qd += w * ((phi * q_density[None, :]) @ phi.T)
        general: FloatArray = width * qd
        return general
    s2 = s * s
    g0 = g2 = h0 = h1 = h2 = e2 = 0.0  # sums of w_node x the scalars of the blocks
    for k in range(panels):
        for x, w in zip(_GL_X, _GL_W, strict=True):
            _, _, c0, c1, c2, e = _phi_coefficients(s, (k + x) * width, a)
            g0 += w * (q_a + q_b * c0 * c0)
            g2 += w * (q_b * (2.0 * c0 * c2 - c1 * c1 - s2 * c2 * c2))
            we = w * q_b * e
            h0 += we * c0
            h1 += we * c1
            h2 += we * c2
            e2 += we * e
    aa = _block(width * g0, 0.0, width * g2, wv)
    ab = _block(width * h0, -width * h1, width * h2, wv)  # Q_d,12; Q_d,21 = its transpose
    bb = width * e2
    return np.array([aa[0] + ab[0], aa[1] + ab[1], aa[2] + ab[2],
                     [ab[0][0], ab[1][0], ab[2][0], bb, 0.0, 0.0],
                     [ab[0][1], ab[1][1], ab[2][1], 0.0, bb, 0.0],
                     [ab[0][2], ab[1][2], ab[2][2], 0.0, 0.0, bb]])


def tam_model(q: FloatArray, b_gei_T: FloatArray) -> tuple[FloatArray, FloatArray]:
    """TAM prediction ``V_B_hat = A(q_hat) V_I`` (3,) and ``H = [-[V_B_hat x], 0]`` (3, 6) (eq 20)."""
    v0, v1, v2 = _body_of(q, b_gei_T)
    h = np.array([[0.0, v2, -v1, 0.0, 0.0, 0.0],
                  [-v2, 0.0, v0, 0.0, 0.0, 0.0],
                  [v1, -v0, 0.0, 0.0, 0.0, 0.0]])
    return np.array([v0, v1, v2]), h


#: Calibration states of the TAM after (alpha, Delta b): the bias (3, T), then the calibration
#: matrix ``D = S + [m x]`` of ``b_tam = (I + D) b_body + bias`` as S_xx, S_yy, S_zz, S_xy,
#: S_xz, S_yz (symmetric: scale factors and non-orthogonality) and m_x, m_y, m_z (misalignment).
TAM_CAL_STATES = 12
#: Index of m_y, the misalignment about the FSS boresight, within the calibration states.
TAM_CAL_BORESIGHT = 10


def tam_calibration_matrix(cal: FloatArray) -> FloatArray:
    """``D = S + [m x]`` (3, 3) from the calibration states ``cal`` (:data:`TAM_CAL_STATES`)."""
    sxx, syy, szz, sxy, sxz, syz, mx, my, mz = cal[3:12].tolist()
    return np.array([[sxx, sxy - mz, sxz + my],
                     [sxy + mz, syy, syz - mx],
                     [sxz - my, syz + mx, szz]])


def tam_calibrated_model(
    q: FloatArray, b_gei_T: FloatArray, cal: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """TAM prediction with the calibration states, ``z_hat = (I + D) A(q_hat) V_I + bias`` (3,),
    and its Jacobian ``H`` (3, 6 + 12) on ``(alpha, Delta b, Delta cal)``.

    ``cal`` (12,): the bias (T) and D's symmetric part and misalignment
    (:data:`TAM_CAL_STATES`, :func:`tam_calibration_matrix`), TAM axes = body axes to first
    order.  The model is the calibration of TWOSTEP (Alonso and Shuster 2002),
    ``b_tam = (I + D) b_body + bias``, taken into the attitude filter as states.  The
    error convention is eq 14's for b (truth minus estimate), so with ``v = A(q_hat) V_I``
    and eq 20's ``H_alpha = -[v x]``: ``H = [(I + D) H_alpha, 0, I, dz/dS, dz/dm]`` with
    ``dz/dS_xx = (v_x, 0, 0)`` (likewise yy, zz), ``dz/dS_xy = (v_y, v_x, 0)``,
    ``dz/dS_xz = (v_z, 0, v_x)``, ``dz/dS_yz = (0, v_z, v_y)`` and ``dz/dm_j = e_j x v``:
    ``(0, -v_z, v_y)``, ``(v_z, 0, -v_x)``, ``(-v_y, v_x, 0)``.
    """
    v0, v1, v2 = _body_of(q, b_gei_T)
    c0, c1, c2, sxx, syy, szz, sxy, sxz, syz, mx, my, mz = cal.tolist()
    # I + D (tam_calibration_matrix) and (I + D) H_alpha, H_alpha = -[v x], in plain floats
    d00, d01, d02 = 1.0 + sxx, sxy - mz, sxz + my
    d10, d11, d12 = sxy + mz, 1.0 + syy, syz - mx
    d20, d21, d22 = sxz - my, syz + mx, 1.0 + szz
    z = np.array([d00 * v0 + d01 * v1 + d02 * v2 + c0,
                  d10 * v0 + d11 * v1 + d12 * v2 + c1,
                  d20 * v0 + d21 * v1 + d22 * v2 + c2])
    h = np.array([
        [d02 * v1 - d01 * v2, d00 * v2 - d02 * v0, d01 * v0 - d00 * v1, 0.0, 0.0, 0.0,
         1.0, 0.0, 0.0, v0, 0.0, 0.0, v1, v2, 0.0, 0.0, v2, -v1],
        [d12 * v1 - d11 * v2, d10 * v2 - d12 * v0, d11 * v0 - d10 * v1, 0.0, 0.0, 0.0,
         0.0, 1.0, 0.0, 0.0, v1, 0.0, v0, 0.0, v2, -v2, 0.0, v0],
        [d22 * v1 - d21 * v2, d20 * v2 - d22 * v0, d21 * v0 - d20 * v1, 0.0, 0.0, 0.0,
         0.0, 0.0, 1.0, 0.0, 0.0, v2, 0.0, v0, v1, v1, -v0, 0.0]])
    return z, h


def fss_angles_model(q: FloatArray, sun_gei: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """FSS angles prediction (alpha, beta) (2,), the body sun (3,) and ``H`` (2, 6).

    ``alpha = atan2(s_x, s_y)``, ``beta = atan2(s_z, s_y)`` (DESIGN section 3); the
    angle residuals are ``G y_vec`` with ``G = d(alpha, beta)/ds`` at the predicted
    sun, so ``H = G [-[s x], 0]`` (eq 20 restricted to the two measured angles,
    section 3 "only the corresponding components of y are used").

    ``G = [[g00, g01, 0], [0, g11, g12]]`` with ``g00 = s_y/(s_x^2 + s_y^2)``,
    ``g01 = -s_x/(s_x^2 + s_y^2)``, ``g11 = -s_z/(s_z^2 + s_y^2)``, ``g12 = s_y/(s_z^2 + s_y^2)``
    and ``-[s x] = [[0, s_z, -s_y], [-s_z, 0, s_x], [s_y, -s_x, 0]]``, multiplied out.
    """
    sx, sy, sz = _body_of(q, sun_gei)
    dxy = sx * sx + sy * sy
    dzy = sz * sz + sy * sy
    g00, g01 = sy / dxy, -sx / dxy
    g11, g12 = -sz / dzy, sy / dzy
    h = np.array([[-g01 * sz, g00 * sz, g01 * sx - g00 * sy, 0.0, 0.0, 0.0],
                  [g12 * sy - g11 * sz, -g12 * sx, g11 * sx, 0.0, 0.0, 0.0]])
    return np.array([math.atan2(sx, sy), math.atan2(sz, sy)]), np.array([sx, sy, sz]), h


def fss_tangent_model(
    q: FloatArray, sun_gei: FloatArray, sun_meas_body: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Large-error form of the FSS update: residual (2,) and ``H`` (2, 6).

    When the predicted sun is far from the boresight the angle linearisation is
    poor; the vector residual ``y = V_B - V_B_hat`` of eq 20 is then projected on
    two unit vectors normal to the measured sun (two independent components, as
    the two angles): ``y2 = E^T y``, ``H = E^T [-[V_B_hat x], 0]``.
    """
    s = np.array(_body_of(q, sun_gei))
    m = sun_meas_body / math.sqrt(float(sun_meas_body @ sun_meas_body))
    ref = np.array([1.0, 0.0, 0.0]) if abs(m[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    e1 = cross3(m, ref)
    e1 /= math.sqrt(float(e1 @ e1))
    e2 = cross3(m, e1)
    et = np.stack([e1, e2])
    h = np.zeros((2, 6))
    h[:, :3] = et @ (-skew(s))
    return et @ (m - s), h


def joseph_update(
    p: FloatArray, y: FloatArray, h: FloatArray, r: FloatArray, *, update_b: bool,
    consider: int | slice | None = None,
) -> tuple[FloatArray, FloatArray, float]:
    """Kalman update (eqs 21-22): correction ``x* = K y`` (n,), ``P(+)`` (n, n) and the NIS.

    ``p`` (n, n), ``h`` (k, n), ``r`` (k, k), ``y`` (k,); n = 6 (alpha, Delta b) or more
    with the TAM calibration states appended after them.
    ``K = P H^T (H P H^T + R)^-1`` (eq 21).  When b is not to be updated (between
    t_upd instants, or mode no_b) the b rows of K are zeroed (b is then a
    "consider" state: its uncertainty still enters the attitude covariance); so are the
    states ``consider`` (an index or a slice of the state, basic indexing; None: none).  P(+)
    is the Joseph form ``(I - K H) P (I - K H)^T + K R K^T``, valid for any gain
    and positive definite, then symmetrised (section 3).  NIS = ``y^T S^-1 y``.
    """
    pht = p @ h.T
    s = h @ pht
    s += r
    s_inv = _inv_small(s)
    k = pht @ s_inv
    if not update_b:
        k[3:6] = 0.0
    if consider is not None:
        k[consider] = 0.0
    ikh = _eye(p.shape[0]) - k @ h
    p_new = ikh @ p @ ikh.T
    p_new += k @ r @ k.T
    p_new += p_new.T  # numpy buffers the overlapping transpose
    p_new *= 0.5
    return k @ y, p_new, float(y @ s_inv @ y)


_EYES: dict[int, FloatArray] = {}


def _eye(n: int) -> FloatArray:
    """``np.eye(n)``, built once per size (hot loop)."""
    eye = _EYES.get(n)
    if eye is None:
        eye = _EYES[n] = np.eye(n)
    return eye


def propagate_augmented_covariance(
    p: FloatArray, phi: FloatArray, q_d: FloatArray, q_c: FloatArray
) -> FloatArray:
    """Covariance of ``(x, c)`` after one step, (6 + m, 6 + m): ``x`` the (alpha, Delta b)
    error of eqs 12-19 and ``c`` (m,) constant calibration parameters with a random walk
    of variance ``q_c`` (m,) over the step, so (``Phi_aug = diag(Phi, I)``,
    ``Q_aug = diag(Q_d, diag(q_c))``, ``Phi_aug P Phi_aug^T + Q_aug`` by blocks)::

        P_xx -> Phi P_xx Phi^T + Q_d,   P_xc -> Phi P_xc,   P_cc -> P_cc + diag(q_c)

    ``m = 0`` is eq 19's step alone.  ``p`` must be symmetric (every P of the filter is):
    then only ``P_xx`` needs symmetrising, the other blocks are symmetric by construction.
    """
    n = p.shape[0]
    out = np.empty((n, n))
    pxx = phi @ p[:6, :6] @ phi.T
    pxx += q_d
    pxx += pxx.T  # numpy buffers the overlapping transpose
    pxx *= 0.5
    out[:6, :6] = pxx
    if n > 6:
        pxc = phi @ p[:6, 6:]
        out[:6, 6:] = pxc
        out[6:, :6] = pxc.T
        out[6:, 6:] = p[6:, 6:]
        out.reshape(-1)[_diagonal_after_6(n)] += q_c
    return out


_DIAG_AFTER_6: dict[int, npt.NDArray[np.intp]] = {}


def _diagonal_after_6(n: int) -> npt.NDArray[np.intp]:
    """Flat indices of the diagonal entries 6..n-1 of an (n, n) C-ordered matrix (hot loop)."""
    idx = _DIAG_AFTER_6.get(n)
    if idx is None:
        idx = _DIAG_AFTER_6[n] = np.arange(6, n, dtype=np.intp) * (n + 1)
    return idx


def _inv_small(s: FloatArray) -> FloatArray:
    """Inverse of a 2x2 or 3x3 symmetric positive definite matrix by cofactors (hot loop)."""
    if s.shape == (2, 2):
        a, b, c, d = float(s[0, 0]), float(s[0, 1]), float(s[1, 0]), float(s[1, 1])
        det = a * d - b * c
        inv2: FloatArray = np.array([[d, -b], [-c, a]]) / det
        return inv2
    if s.shape == (3, 3):
        (a, b, c), (d, e, f), (g, h, i) = s.tolist()
        co = np.array([[e * i - f * h, c * h - b * i, b * f - c * e],
                       [f * g - d * i, a * i - c * g, c * d - a * f],
                       [d * h - e * g, b * g - a * h, a * e - b * d]])
        out: FloatArray = co / (a * co[0, 0] + b * co[1, 0] + c * co[2, 0])
        return out
    return np.asarray(np.linalg.inv(s), dtype=np.float64)


def apply_correction(q: FloatArray, b: FloatArray, dx: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Eq 17: ``q(+) = q(-) (x) (dq*)^-1`` and ``b(+) = b(-) + Delta b*`` (``dx[:6]``; entries
    after them, the TAM calibration states, are the caller's).

    With the seed's reversed product, ``A(q+) = A(dq*)^T A(q-)``, i.e.
    ``R(q+) = R(q-) exp(-[alpha* x])``: ``q+ = q- * rotvec(-alpha*)`` (Hamilton).
    """
    px, py, pz, pw = q.tolist()
    d0, d1, d2, d3, d4, d5 = dx[:6].tolist()
    q_new = q_norm(q_mul((px, py, pz, pw), q_exp((-d0, -d1, -d2))))
    b0, b1, b2 = b.tolist()
    return (np.array(q_new) if q_new is not None else np.full(4, np.nan),
            np.array([b0 + d3, b1 + d4, b2 + d5]))
