"""Rigid body + momentum wheel dynamics (seed 002 eqs 1-5), fixed-step RK4.

Equations (body = sampex_body, q = q_gei_body in ROS order (x, y, z, w)):

* eq 1-2: ``dq/dt = 1/2 Omega(w) q``.  The seed's quaternion parameterises A = R(q)^T with
  the same components as our q, and ``Omega(w) q`` equals the Hamilton product
  ``q (x) (w, 0)`` (:func:`sampex_att_ros.core.kit.quat.q_dot`);
* eq 5: ``L = I w + h`` with ``h = (0, I_whl w_whl, 0)`` (seed 002 section 3);
* eq 4: ``dL/dt = N - w x L`` in body axes.  Eq 4 is the body-frame form of
  ``d(L_gei)/dt = R(q) N``; this module integrates the inertial momentum ``L_gei`` and
  recovers ``w = I^-1 (R(q)^T L_gei - h)``, which is the same motion but keeps the total
  momentum exactly constant when the external torque N is zero, whatever the step;
* the wheel motor torque ``tau_w`` is internal: ``dh/dt = tau_w`` (on the wheel) and the
  reaction ``-tau_w`` on the body appears through ``w = I^-1 (L_b - h)``.

The hot-loop functions take and return plain float tuples (measured faster than small numpy
arrays for 3- and 4-vectors), with the quaternion algebra of :mod:`sampex_att_ros.core.kit.quat`;
the ``*_stack`` helpers are vectorised for tests and reports.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.arrays import FloatArray
from ..core.astro.frames import as_vector_stack
from ..core.errors import SimError
from ..core.kit.quat import Mat33, Quat, Vec3, q_dot, rot_body_to_gei, rot_gei_to_body

__all__ = [
    "angular_momentum_gei",
    "inverse_inertia_tuple",
    "omega_from_momentum",
    "propagate",
    "rk4_step",
    "steady_spin_omega",
]

TorqueFn = Callable[[Quat, float], Vec3]
"""External body torque (N m) as a function of the stage attitude and the stage time
fraction in [0, 1] within the step."""


def inverse_inertia_tuple(inertia: ArrayLike) -> Mat33:
    """Row-major inverse of a (3, 3) inertia tensor as 9 floats."""
    inv = np.linalg.inv(np.asarray(inertia, dtype=np.float64)).ravel()
    return (
        float(inv[0]), float(inv[1]), float(inv[2]),
        float(inv[3]), float(inv[4]), float(inv[5]),
        float(inv[6]), float(inv[7]), float(inv[8]),
    )  # fmt: skip


def _derivative(q: Quat, l_gei: Vec3, h: float, inv_i: Mat33, torque: Vec3) -> tuple[Quat, Vec3, Vec3]:
    """(dq/dt, dL_gei/dt, w_body) at one stage (eqs 1, 4, 5)."""
    w = omega_from_momentum(q, l_gei, h, inv_i)
    return q_dot(q, w), rot_body_to_gei(q, torque), w


def _stage(
    q: Quat, l_gei: Vec3, step: float, dq: Quat, dl: Vec3, h: float, frac: float, inv_i: Mat33,
    torque_fn: TorqueFn | None,
) -> tuple[Quat, Vec3]:
    """(dq/dt, dL_gei/dt) of an RK4 stage at ``(q + step dq, L_gei + step dL)``: stage time
    fraction ``frac`` of the step, wheel momentum ``h`` (N m s)."""
    qs = (q[0] + step * dq[0], q[1] + step * dq[1], q[2] + step * dq[2], q[3] + step * dq[3])
    ls = (l_gei[0] + step * dl[0], l_gei[1] + step * dl[1], l_gei[2] + step * dl[2])
    n = torque_fn(qs, frac) if torque_fn is not None else (0.0, 0.0, 0.0)
    dqs, dls, _ = _derivative(qs, ls, h, inv_i, n)
    return dqs, dls


def rk4_step(
    q: Quat,
    l_gei: Vec3,
    h: float,
    dt: float,
    wheel_torque: float,
    inv_i: Mat33,
    torque_fn: TorqueFn | None,
) -> tuple[Quat, Vec3, float]:
    """One classical RK4 step of (q, L_gei, h); q is renormalised at the end.

    ``wheel_torque`` (N m, on the wheel about +Y) and the stage torques of ``torque_fn``
    are held over the step except for their dependence on the stage attitude.
    Returns the new (q, L_gei, h).
    """
    hdt = 0.5 * dt
    h2 = h + hdt * wheel_torque
    h3 = h + dt * wheel_torque

    n1 = torque_fn(q, 0.0) if torque_fn is not None else (0.0, 0.0, 0.0)
    dq1, dl1, _ = _derivative(q, l_gei, h, inv_i, n1)
    dq2, dl2 = _stage(q, l_gei, hdt, dq1, dl1, h2, 0.5, inv_i, torque_fn)
    dq3, dl3 = _stage(q, l_gei, hdt, dq2, dl2, h2, 0.5, inv_i, torque_fn)
    dq4, dl4 = _stage(q, l_gei, dt, dq3, dl3, h3, 1.0, inv_i, torque_fn)

    s = dt / 6.0
    nx = q[0] + s * (dq1[0] + 2.0 * (dq2[0] + dq3[0]) + dq4[0])
    ny = q[1] + s * (dq1[1] + 2.0 * (dq2[1] + dq3[1]) + dq4[1])
    nz = q[2] + s * (dq1[2] + 2.0 * (dq2[2] + dq3[2]) + dq4[2])
    nw = q[3] + s * (dq1[3] + 2.0 * (dq2[3] + dq3[3]) + dq4[3])
    inv_norm = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
    q_new = (nx * inv_norm, ny * inv_norm, nz * inv_norm, nw * inv_norm)
    l_new = (
        l_gei[0] + s * (dl1[0] + 2.0 * (dl2[0] + dl3[0]) + dl4[0]),
        l_gei[1] + s * (dl1[1] + 2.0 * (dl2[1] + dl3[1]) + dl4[1]),
        l_gei[2] + s * (dl1[2] + 2.0 * (dl2[2] + dl3[2]) + dl4[2]),
    )
    return q_new, l_new, h3


def omega_from_momentum(q: Quat, l_gei: Vec3, h: float, inv_i: Mat33) -> Vec3:
    """Body rate ``w = I^-1 (R(q)^T L_gei - h y)`` (eq 5 inverted), rad/s; ``inv_i`` row-major."""
    lbx, lby, lbz = rot_gei_to_body(q, l_gei)
    lby -= h
    return (
        inv_i[0] * lbx + inv_i[1] * lby + inv_i[2] * lbz,
        inv_i[3] * lbx + inv_i[4] * lby + inv_i[5] * lbz,
        inv_i[6] * lbx + inv_i[7] * lby + inv_i[8] * lbz,
    )


def propagate(
    q0_gei_body: ArrayLike,
    omega0_body_rps: ArrayLike,
    wheel_momentum0_Nms: float,
    *,
    inertia_kgm2: ArrayLike,
    dt_s: float,
    n_steps: int,
    wheel_torque_Nm: float = 0.0,
    torque_fn: TorqueFn | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Propagate eqs 1, 4, 5 from one state with a constant wheel motor torque.

    Returns ``(q (n+1, 4), omega_body (n+1, 3) rad/s, h (n+1,) N m s)`` at
    ``t = k dt_s``.  Used by tests and as a reference of :func:`rk4_step`.
    """
    if not (dt_s > 0.0 and math.isfinite(dt_s)):
        raise SimError(f"propagate: dt_s must be finite and > 0, got {dt_s}")
    if n_steps < 0:
        raise SimError(f"propagate: n_steps must be >= 0, got {n_steps}")
    inertia = np.asarray(inertia_kgm2, dtype=np.float64)
    inv_i = inverse_inertia_tuple(inertia)
    q0 = as_vector_stack(q0_gei_body, name="q0_gei_body", width=4)[0]
    q0 = q0 / np.linalg.norm(q0)
    w0 = as_vector_stack(omega0_body_rps, name="omega0_body_rps")[0]
    l0 = angular_momentum_gei(q0, w0, wheel_momentum0_Nms, inertia)[0]
    q: Quat = (float(q0[0]), float(q0[1]), float(q0[2]), float(q0[3]))
    lg: Vec3 = (float(l0[0]), float(l0[1]), float(l0[2]))
    h = float(wheel_momentum0_Nms)
    qs = np.empty((n_steps + 1, 4))
    ws = np.empty((n_steps + 1, 3))
    hs = np.empty(n_steps + 1)
    for k in range(n_steps + 1):
        qs[k] = q
        ws[k] = omega_from_momentum(q, lg, h, inv_i)
        hs[k] = h
        if k < n_steps:
            q, lg, h = rk4_step(q, lg, h, dt_s, wheel_torque_Nm, inv_i, torque_fn)
    return qs, ws, hs


def angular_momentum_gei(
    q_gei_body: ArrayLike, omega_body_rps: ArrayLike, wheel_momentum_Nms: ArrayLike, inertia: ArrayLike
) -> FloatArray:
    """Total angular momentum in GEI, ``R(q) (I w + h y)`` (eq 5), (N, 3) N m s."""
    q = as_vector_stack(q_gei_body, name="q_gei_body", width=4)
    w = as_vector_stack(omega_body_rps, name="omega_body_rps")
    h = np.broadcast_to(np.asarray(wheel_momentum_Nms, dtype=np.float64), (w.shape[0],))
    lb = w @ np.asarray(inertia, dtype=np.float64).T
    lb[:, 1] += h
    return np.asarray(Rotation.from_quat(q).apply(lb), dtype=np.float64)


def steady_spin_omega(inertia: ArrayLike, wheel_momentum_Nms: float, omega_y_rps: float) -> FloatArray:
    """Body rate (3,) rad/s of a steady spin with ``w_y = omega_y_rps``: eqs 4-5 with N = 0
    are stationary when ``w x (I w + h y) = 0``, i.e. ``(I - mu) w = -h y`` for a scalar mu.

    With products of inertia the spin axis (and the momentum) is then slightly off +Y
    ("the spacecraft was not balanced for spinning around the Y axis", seed 000
    Appendix B).  Solved by fixed-point iteration on mu (the products are small).
    """
    i = np.asarray(inertia, dtype=np.float64)
    if omega_y_rps == 0.0:
        raise SimError("steady_spin_omega: omega_y_rps must be non-zero")
    w = np.array([0.0, omega_y_rps, 0.0])
    for _ in range(50):
        mu = float((i[1] @ w + wheel_momentum_Nms) / omega_y_rps)
        a = np.array([[i[0, 0] - mu, i[0, 2]], [i[2, 0], i[2, 2] - mu]])
        xz = np.linalg.solve(a, -omega_y_rps * np.array([i[0, 1], i[2, 1]]))
        new = np.array([xz[0], omega_y_rps, xz[1]])
        if np.max(np.abs(new - w)) < 1e-16:
            w = new
            break
        w = new
    return w
