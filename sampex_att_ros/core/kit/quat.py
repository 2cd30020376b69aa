"""Quaternion and 3-vector algebra in plain floats, for the per-sample paths.

Conventions (DESIGN section 3, :mod:`sampex_att_ros.core.astro.frames`): a quaternion is a
tuple ``(x, y, z, w)`` in ROS/scipy order, scalar last; an orientation ``q_gei_body`` maps
body vectors into GEI, ``v_gei = R(q) v_body``, and the seeds' attitude matrix is
``A(q) = R(q)^T``.  The product is Hamilton's, ``R(p * q) = R(p) R(q)``.  A rotation matrix
is 9 floats, row-major (:data:`Mat33`).

Every function here but :func:`vec3` works on tuples of floats only (no objects, no numpy,
no scipy) and is compiled (:func:`.jit.compiled`), so compiled loops of the kit
(:mod:`.ekf`, :mod:`.triad`) call them as they stand; the vectorised forms of the same
conventions for stacks are in :mod:`sampex_att_ros.core.astro.frames`.  ``test/test_kit.py``
checks every function against scipy's Rotation.
"""

from __future__ import annotations

import math
from typing import Any

from sampex_att_ros.core.kit.jit import compiled

__all__ = [
    "Mat33",
    "Quat",
    "Vec3",
    "angle",
    "body_rate_between",
    "cross",
    "dot",
    "matrix_from_q",
    "propagate_body_rate",
    "q_conj",
    "q_dot",
    "q_exp",
    "q_from_matrix",
    "q_log",
    "q_mul",
    "q_norm",
    "q_slerp",
    "rot_body_to_gei",
    "rot_gei_to_body",
    "unit",
    "vec3",
]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
#: A 3x3 matrix as 9 floats, row-major.
Mat33 = tuple[float, float, float, float, float, float, float, float, float]

#: Rotation angle (rad) below which :func:`q_exp` uses its series.
_SMALL_ANGLE_RAD = 1e-8


def vec3(a: Any) -> Vec3:
    """The first three entries of ``a`` (an array or sequence) as a plain-float 3-vector."""
    return (float(a[0]), float(a[1]), float(a[2]))


@compiled
def dot(a: Vec3, b: Vec3) -> float:
    """``a . b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@compiled
def cross(a: Vec3, b: Vec3) -> Vec3:
    """``a x b``."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@compiled
def unit(a: Vec3) -> Vec3 | None:
    """``a / |a|``; None when ``a`` is zero or not finite."""
    n = math.sqrt(dot(a, a))
    if not (n > 0.0 and math.isfinite(n)):
        return None
    return (a[0] / n, a[1] / n, a[2] / n)


@compiled
def angle(a: Vec3, b: Vec3) -> float:
    """Angle (rad, [0, pi]) between two non-zero vectors: ``atan2(|a x b|, a . b)`` (robust
    near 0 and pi)."""
    c = cross(a, b)
    return math.atan2(math.sqrt(dot(c, c)), dot(a, b))


@compiled
def q_norm(q: Quat) -> Quat | None:
    """``q / |q|`` with the sign making w >= 0; None when ``q`` is zero or not finite."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not (n > 0.0 and math.isfinite(n)):
        return None
    s = 1.0 / n if q[3] >= 0.0 else -1.0 / n
    return (q[0] * s, q[1] * s, q[2] * s, q[3] * s)


@compiled
def q_mul(p: Quat, q: Quat) -> Quat:
    """Hamilton product ``p * q`` (x, y, z, w): ``R(p * q) = R(p) R(q)``."""
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz)


@compiled
def q_conj(q: Quat) -> Quat:
    """Conjugate ``(-x, -y, -z, w)``: the inverse of a unit quaternion."""
    return (-q[0], -q[1], -q[2], q[3])


@compiled
def q_dot(q: Quat, w: Vec3) -> Quat:
    """``dq/dt = 1/2 Omega(w) q = 1/2 q * (w, 0)`` (seed 002 eqs 1-2) for the body rate ``w``
    (rad/s): the seed's ``Omega(w) = [[-[w x], w], [-w^T, 0]]`` on (x, y, z, w)."""
    x, y, z, s = q
    wx, wy, wz = w
    return (0.5 * (s * wx + y * wz - z * wy),
            0.5 * (s * wy + z * wx - x * wz),
            0.5 * (s * wz + x * wy - y * wx),
            -0.5 * (x * wx + y * wy + z * wz))


@compiled
def rot_body_to_gei(q: Quat, v: Vec3) -> Vec3:
    """``R(q) v`` for a unit ``q``: ``v + 2 w (u x v) + 2 u x (u x v)``, ``u`` = (x, y, z)."""
    x, y, z, w = q
    vx, vy, vz = v
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx))


@compiled
def rot_gei_to_body(q: Quat, v: Vec3) -> Vec3:
    """``A(q) v = R(q)^T v`` for a unit ``q``: a GEI vector in sampex_body."""
    return rot_body_to_gei((-q[0], -q[1], -q[2], q[3]), v)


@compiled
def q_exp(rotvec: Vec3) -> Quat:
    """Unit quaternion of the rotation vector ``rotvec`` (axis * angle, rad):
    ``(sin(th/2) rotvec/th, cos(th/2))``, a series below 1e-8 rad."""
    th = math.sqrt(dot(rotvec, rotvec))
    if th < _SMALL_ANGLE_RAD:
        return (0.5 * rotvec[0], 0.5 * rotvec[1], 0.5 * rotvec[2], 1.0 - th * th / 8.0)
    s = math.sin(0.5 * th) / th
    return (s * rotvec[0], s * rotvec[1], s * rotvec[2], math.cos(0.5 * th))


@compiled
def q_log(q: Quat) -> tuple[Vec3, float]:
    """(unit axis, angle in [0, pi]) of the unit quaternion ``q`` (the shorter rotation).

    The axis is (0, 0, 0) for the identity.
    """
    if q[3] >= 0.0:
        x, y, z, w = q
    else:
        x, y, z, w = -q[0], -q[1], -q[2], -q[3]
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return (0.0, 0.0, 0.0), 0.0
    return (x / s, y / s, z / s), 2.0 * math.atan2(s, w)


@compiled
def propagate_body_rate(q: Quat, w: Vec3, dt_s: float) -> Quat:
    """``q * exp(w dt / 2)``: eq 1 of seed 002 over ``dt_s`` with a constant body rate ``w``
    (rad/s), exactly (not renormalised)."""
    th = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * dt_s
    if th == 0.0:
        return q
    k = math.sin(0.5 * th) / th * dt_s
    return q_mul(q, (k * w[0], k * w[1], k * w[2], math.cos(0.5 * th)))


@compiled
def body_rate_between(q0: Quat, q1: Quat, dt_s: float) -> Vec3:
    """Constant body rate (rad/s) taking ``q0`` to ``q1`` in ``dt_s``: the rotation vector of
    ``q0^-1 * q1`` (shorter rotation) over ``dt_s``; inverse of :func:`propagate_body_rate`."""
    x, y, z, w = q_mul((-q0[0], -q0[1], -q0[2], q0[3]), q1)
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    s = math.sqrt(x * x + y * y + z * z)
    if s == 0.0:
        return (0.0, 0.0, 0.0)
    k = 2.0 * math.atan2(s, w) / (s * dt_s)
    return (k * x, k * y, k * z)


@compiled
def q_slerp(p: Quat, q: Quat, f: float) -> Quat:
    """Spherical linear interpolation from ``p`` (f = 0) to ``q`` (f = 1), shorter arc, unit
    with w >= 0: ``(sin((1-f) th) p + sin(f th) q) / sin th``, ``cos th = |p . q|``
    (linear, renormalised, when th < 4.5e-4 rad)."""
    d = p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]
    if d < 0.0:
        q = (-q[0], -q[1], -q[2], -q[3])
        d = -d
    if d > 0.9999999:
        out = (p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]),
               p[2] + f * (q[2] - p[2]), p[3] + f * (q[3] - p[3]))
    else:
        th = math.acos(d)
        sa = math.sin((1.0 - f) * th) / math.sin(th)
        sb = math.sin(f * th) / math.sin(th)
        out = (sa * p[0] + sb * q[0], sa * p[1] + sb * q[1],
               sa * p[2] + sb * q[2], sa * p[3] + sb * q[3])
    res = q_norm(out)
    return res if res is not None else p


@compiled
def matrix_from_q(q: Quat) -> Mat33:
    """``R(q)`` (body -> GEI) of a unit quaternion, row-major; ``A(q)`` is its transpose."""
    x, y, z, w = q
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@compiled
def q_from_matrix(r: Mat33) -> Quat:
    """Unit quaternion (w >= 0) of the rotation matrix ``r`` (row-major ``R``, body -> GEI),
    inverse of :func:`matrix_from_q`: from the trace when it is positive, else from the
    largest diagonal entry (Shepperd), then normalised."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    tr = r00 + r11 + r22
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s)
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        q = (0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        q = ((r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        q = ((r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s)
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    sign = 1.0 if q[3] >= 0.0 else -1.0
    return (sign * q[0] / n, sign * q[1] / n, sign * q[2] / n, sign * q[3] / n)
