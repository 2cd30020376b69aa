"""Scalar quaternion and vector helpers for the per-sample path of the ground correction.

The ground correction runs sample by sample (node == batch); a day is ~50,000
samples and the target is under 2 s, so the per-record arithmetic is plain Python
floats instead of scipy calls on one-row arrays (the measured hot loop exception of
DESIGN section 3; ``bench/ground_flags.py`` times it).  Conventions are those of
:mod:`sampex_att_ros.core.astro.frames`: quaternions ``(x, y, z, w)`` in ROS/scipy
order, ``q_gei_body`` maps body vectors into GEI (``v_gei = R(q) v_body``), the
product is Hamilton's, ``R(p * q) = R(p) R(q)``.  ``test/test_ground_qmath.py``
checks every function against scipy and the core TRIAD.
"""

from __future__ import annotations

import math

__all__ = [
    "Quat",
    "Vec",
    "angle",
    "boresight_angles_one",
    "cross",
    "dot",
    "q_conj",
    "q_exp",
    "q_from_matrix_rows",
    "q_log",
    "q_mul",
    "q_norm",
    "q_slerp",
    "rot_body_to_gei",
    "rot_gei_to_body",
    "triad",
    "unit",
]

Vec = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a: Vec) -> Vec | None:
    """``a / |a|``; None when ``a`` is zero or not finite."""
    n = math.sqrt(dot(a, a))
    if not (n > 0.0 and math.isfinite(n)):
        return None
    return (a[0] / n, a[1] / n, a[2] / n)


def angle(a: Vec, b: Vec) -> float:
    """Angle (rad, [0, pi]) between two non-zero vectors (atan2 form, robust near 0 and pi)."""
    c = cross(a, b)
    return math.atan2(math.sqrt(dot(c, c)), dot(a, b))


def q_norm(q: Quat) -> Quat | None:
    """Unit quaternion with w >= 0; None when zero or not finite."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not (n > 0.0 and math.isfinite(n)):
        return None
    s = 1.0 / n if q[3] >= 0.0 else -1.0 / n
    return (q[0] * s, q[1] * s, q[2] * s, q[3] * s)


def q_mul(p: Quat, q: Quat) -> Quat:
    """Hamilton product ``p * q`` (x, y, z, w): ``R(p * q) = R(p) R(q)``."""
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz)


def q_conj(q: Quat) -> Quat:
    return (-q[0], -q[1], -q[2], q[3])


def rot_body_to_gei(q: Quat, v: Vec) -> Vec:
    """``R(q) v`` (unit ``q``)."""
    x, y, z, w = q
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty,
            v[1] + w * ty + z * tx - x * tz,
            v[2] + w * tz + x * ty - y * tx)


def rot_gei_to_body(q: Quat, v: Vec) -> Vec:
    """``A(q) v = R(q)^T v`` (unit ``q``): a GEI vector in sampex_body."""
    return rot_body_to_gei(q_conj(q), v)


def q_exp(rotvec: Vec) -> Quat:
    """Quaternion of the rotation vector ``rotvec`` (axis * angle, rad)."""
    th = math.sqrt(dot(rotvec, rotvec))
    if th < 1e-12:
        return (0.5 * rotvec[0], 0.5 * rotvec[1], 0.5 * rotvec[2], 1.0)
    s = math.sin(0.5 * th) / th
    return (rotvec[0] * s, rotvec[1] * s, rotvec[2] * s, math.cos(0.5 * th))


def q_log(q: Quat) -> tuple[Vec, float]:
    """(unit axis, angle in [0, pi]) of the unit quaternion ``q`` (the shorter rotation).

    The axis is (0, 0, 0) for the identity.
    """
    x, y, z, w = q if q[3] >= 0.0 else (-q[0], -q[1], -q[2], -q[3])
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return (0.0, 0.0, 0.0), 0.0
    return (x / s, y / s, z / s), 2.0 * math.atan2(s, w)


def q_slerp(p: Quat, q: Quat, f: float) -> Quat:
    """Spherical linear interpolation from ``p`` (f = 0) to ``q`` (f = 1), shorter arc."""
    d = p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]
    if d < 0.0:
        q = (-q[0], -q[1], -q[2], -q[3])
        d = -d
    if d > 0.9999999:
        out = tuple(a + f * (b - a) for a, b in zip(p, q, strict=True))
    else:
        th = math.acos(d)
        sa = math.sin((1.0 - f) * th) / math.sin(th)
        sb = math.sin(f * th) / math.sin(th)
        out = tuple(sa * a + sb * b for a, b in zip(p, q, strict=True))
    res = q_norm((out[0], out[1], out[2], out[3]))
    return res if res is not None else p


def q_from_matrix_rows(m: tuple[Vec, Vec, Vec]) -> Quat:
    """Unit quaternion (w >= 0) of the rotation matrix with rows ``m`` (Shepperd's method)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = m
    tr = m00 + m11 + m22
    if tr >= m00 and tr >= m11 and tr >= m22:
        w = 0.5 * math.sqrt(max(1.0 + tr, 0.0))
        k = 0.25 / w
        q = ((m21 - m12) * k, (m02 - m20) * k, (m10 - m01) * k, w)
    elif m00 >= m11 and m00 >= m22:
        x = 0.5 * math.sqrt(max(1.0 + m00 - m11 - m22, 0.0))
        k = 0.25 / x
        q = (x, (m01 + m10) * k, (m02 + m20) * k, (m21 - m12) * k)
    elif m11 >= m22:
        y = 0.5 * math.sqrt(max(1.0 - m00 + m11 - m22, 0.0))
        k = 0.25 / y
        q = ((m01 + m10) * k, y, (m12 + m21) * k, (m02 - m20) * k)
    else:
        z = 0.5 * math.sqrt(max(1.0 - m00 - m11 + m22, 0.0))
        k = 0.25 / z
        q = ((m02 + m20) * k, (m12 + m21) * k, z, (m10 - m01) * k)
    res = q_norm(q)
    assert res is not None
    return res


def _frame(first: Vec, second: Vec) -> tuple[Vec, Vec, Vec] | None:
    t2 = unit(cross(first, second))
    if t2 is None or math.sqrt(dot(cross(first, second), cross(first, second))) < 1e-8:
        return None
    return first, t2, cross(first, t2)


def triad(sun_body: Vec, b_body: Vec, sun_gei: Vec, b_gei: Vec) -> Quat | None:
    """TRIAD ``q_gei_body``, sunline matched exactly, field second (seed 000 section 2).

    Same algorithm as :func:`sampex_att_ros.core.acs.triad.triad_q`: body triad
    ``[t1 t2 t3]`` and reference triad ``[r1 r2 r3]`` with ``t1 = s_b``, ``t2 = s_b x b_b
    / |.|``; ``R(q) = [r1 r2 r3] [t1 t2 t3]^T`` (= ``A^T``).  None when degenerate
    (zero or non-finite vectors, sunline parallel to the field).
    """
    sb, bb, sr, br = unit(sun_body), unit(b_body), unit(sun_gei), unit(b_gei)
    if sb is None or bb is None or sr is None or br is None:
        return None
    tb = _frame(sb, bb)
    tr = _frame(sr, br)
    if tb is None or tr is None:
        return None
    rows = tuple(
        (tr[0][i] * tb[0][0] + tr[1][i] * tb[1][0] + tr[2][i] * tb[2][0],
         tr[0][i] * tb[0][1] + tr[1][i] * tb[1][1] + tr[2][i] * tb[2][1],
         tr[0][i] * tb[0][2] + tr[1][i] * tb[1][2] + tr[2][i] * tb[2][2])
        for i in range(3))
    return q_from_matrix_rows((rows[0], rows[1], rows[2]))


_NAN3 = (math.nan, math.nan, math.nan)


def boresight_angles_one(q: Quat | None, r_gei: Vec, b_gei: Vec, bore_body: Vec) -> Vec:
    """(pitch, zenith, azimuth) rad of one record, the definitions of
    :func:`sampex_att_ros.core.ground.pointing.boresight_angles` (DESIGN section 3).

    NaN where the attitude, the position or the field is missing or zero; azimuth NaN
    at the poles.
    """
    if q is None:
        return _NAN3
    up = unit(r_gei)
    b = unit(b_gei)
    bore = rot_body_to_gei(q, bore_body)
    if up is None:
        return _NAN3
    pitch = angle(b, (-bore[0], -bore[1], -bore[2])) if b is not None else math.nan
    zenith = angle(bore, up)
    east = unit((-up[1], up[0], 0.0))  # Z x up
    if east is None:
        return pitch, zenith, math.nan
    north = cross(up, east)
    az = math.atan2(dot(bore, east), dot(bore, north)) % (2.0 * math.pi)
    return pitch, zenith, az
