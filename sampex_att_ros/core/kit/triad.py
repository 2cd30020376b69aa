"""Single-frame attitude from two vector pairs: TRIAD, Davenport's q-method, QUEST.

The onboard ACS of SAMPEX (seed 000 section 2, Figure 3) "would first align the
measured and modeled sunlines", which fixes the attitude up to a rotation about
the sunline, and then picks that rotation by aligning the projections of the
measured and modelled magnetic fields into the planes normal to their sunlines.
That is the TRIAD (algebraic method) with the sunline as the first, exactly
matched vector and the field as the second::

    body triad:  t1 = s_b,  t2 = (s_b x b_b)/|s_b x b_b|,  t3 = t1 x t2
    ref triad:   r1 = s_r,  r2 = (s_r x b_r)/|s_r x b_r|,  r3 = r1 x r2
    A = [t1 t2 t3] [r1 r2 r3]^T          (v_body = A v_gei)

Davenport's q-method and QUEST (seed 002 section 1, its Reference 3) solve
Wahba's problem with weights instead; for noise-free data they agree with TRIAD.
They are here for comparison (seed 002 section 2: "no significant differences
were noticed between QUEST and TRIAD").

:func:`triad_rotation` and :func:`triad` solve one sample in plain floats, compiled
(:func:`.jit.compiled`, :mod:`.quat`); the other functions take stacks: body and reference
vectors of shape (N, 3) (or (3,)), any non-zero length (they are normalised here), and
:func:`triad_matrix` and :func:`triad_q` are compiled loops over :func:`triad_rotation`.
Rows that are degenerate (non-finite or zero vectors, sunline parallel or anti-parallel to
the field) give NaN rows.  Outputs follow :mod:`sampex_att_ros.core.astro.frames`: attitude
matrices ``A`` (N, 3, 3) map GEI to body; quaternions are ``q_gei_body`` in ROS
order (x, y, z, w) with w >= 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.frames import as_vector_stack, attitude_matrix, q_from_attitude_matrix
from sampex_att_ros.core.kit.jit import compiled
from sampex_att_ros.core.kit.quat import Mat33, Quat, Vec3, cross, dot, q_from_matrix, unit

__all__ = [
    "davenport_q",
    "quest_q",
    "sun_b_angle_rad",
    "triad",
    "triad_matrix",
    "triad_q",
    "triad_rotation",
]


#: |s x b| below this (sin of the sun-B angle, ~2e-6 deg) makes TRIAD degenerate.
_MIN_SIN = 1e-8


def _unit_rows(v: ArrayLike, name: str) -> FloatArray:
    """(N, 3) unit rows; non-finite or zero rows become NaN."""
    arr = as_vector_stack(v, name=name)
    norm = np.sqrt(np.einsum("ij,ij->i", arr, arr))
    ok = np.isfinite(norm) & (norm > 0.0)
    out = np.full_like(arr, np.nan)
    out[ok] = arr[ok] / norm[ok, None]
    return out


def _broadcast(*stacks: FloatArray) -> tuple[FloatArray, ...]:
    n = max(s.shape[0] for s in stacks)
    out = []
    for s in stacks:
        if s.shape[0] not in (1, n):
            raise ValueError(f"vector stacks: lengths differ, {[x.shape[0] for x in stacks]}")
        out.append(np.broadcast_to(s, (n, 3)))
    return tuple(out)


def sun_b_angle_rad(sun: ArrayLike, b: ArrayLike) -> FloatArray:
    """Angle (rad, [0, pi]) between sunline and field stacks (N, 3), any frame.

    Seed 000 section 4 gates the ACS on this angle between the *modelled*
    sunline and field.  NaN where either vector is non-finite or zero.
    """
    s, m = _broadcast(_unit_rows(sun, "sun"), _unit_rows(b, "b"))
    cos = np.einsum("ij,ij->i", s, m)
    sin = np.linalg.norm(np.cross(s, m), axis=1)
    return np.asarray(np.arctan2(sin, cos), dtype=np.float64)


@compiled
def triad_rotation(sun_body: Vec3, b_body: Vec3, sun_gei: Vec3, b_gei: Vec3) -> Mat33 | None:
    """TRIAD for one sample: ``R(q) = A^T = [r1 r2 r3] [t1 t2 t3]^T`` (9 floats, row-major,
    body -> GEI), sunline matched exactly, field second (seed 000 section 2).

    ``t1 = s_b``, ``t2 = (s_b x b_b)/|s_b x b_b|``, ``t3 = t1 x t2`` of the unit body
    vectors, likewise ``r1, r2, r3`` of the GEI ones.  None when degenerate (a zero or
    non-finite vector, |s x b| <= 1e-8 in either frame).  Plain floats, compiled.
    """
    usb, ubb, usr, ubr = unit(sun_body), unit(b_body), unit(sun_gei), unit(b_gei)
    if usb is None or ubb is None or usr is None or ubr is None:
        return None
    # unpacked: narrowed from the Optional (numba)
    (sb0, sb1, sb2), (bb0, bb1, bb2), (sr0, sr1, sr2), (br0, br1, br2) = usb, ubb, usr, ubr
    sb, bb, sr, br = (sb0, sb1, sb2), (bb0, bb1, bb2), (sr0, sr1, sr2), (br0, br1, br2)
    t2 = cross(sb, bb)
    st = math.sqrt(dot(t2, t2))
    r2 = cross(sr, br)
    sg = math.sqrt(dot(r2, r2))
    if not (st > _MIN_SIN and sg > _MIN_SIN):
        return None
    t2 = (t2[0] / st, t2[1] / st, t2[2] / st)
    r2 = (r2[0] / sg, r2[1] / sg, r2[2] / sg)
    t3 = cross(sb, t2)
    r3 = cross(sr, r2)
    return (
        sr[0] * sb[0] + r2[0] * t2[0] + r3[0] * t3[0],
        sr[0] * sb[1] + r2[0] * t2[1] + r3[0] * t3[1],
        sr[0] * sb[2] + r2[0] * t2[2] + r3[0] * t3[2],
        sr[1] * sb[0] + r2[1] * t2[0] + r3[1] * t3[0],
        sr[1] * sb[1] + r2[1] * t2[1] + r3[1] * t3[1],
        sr[1] * sb[2] + r2[1] * t2[2] + r3[1] * t3[2],
        sr[2] * sb[0] + r2[2] * t2[0] + r3[2] * t3[0],
        sr[2] * sb[1] + r2[2] * t2[1] + r3[2] * t3[1],
        sr[2] * sb[2] + r2[2] * t2[2] + r3[2] * t3[2],
    )


@compiled
def triad(sun_body: Vec3, b_body: Vec3, sun_gei: Vec3, b_gei: Vec3) -> Quat | None:
    """TRIAD ``q_gei_body`` (x, y, z, w), w >= 0, of one sample (:func:`triad_rotation`);
    None when degenerate.  Plain floats, compiled."""
    r = triad_rotation(sun_body, b_body, sun_gei, b_gei)
    return None if r is None else q_from_matrix(r)


@compiled
def _triad_rows(sb: FloatArray, bb: FloatArray, sr: FloatArray, br: FloatArray, out: FloatArray) -> None:
    """:func:`triad` (``out`` (N, 4)) or :func:`triad_rotation` (``out`` (N, 9)) on each row of
    the (N, 3) stacks (each of 1 or N rows, broadcast); rows left as they are (NaN) where
    degenerate."""
    n0, n1, n2, n3 = sb.shape[0] - 1, bb.shape[0] - 1, sr.shape[0] - 1, br.shape[0] - 1
    for k in range(out.shape[0]):
        i0, i1, i2, i3 = min(k, n0), min(k, n1), min(k, n2), min(k, n3)
        args = ((sb[i0, 0], sb[i0, 1], sb[i0, 2]), (bb[i1, 0], bb[i1, 1], bb[i1, 2]),
                (sr[i2, 0], sr[i2, 1], sr[i2, 2]), (br[i3, 0], br[i3, 1], br[i3, 2]))
        if out.shape[1] == 4:
            q = triad(*args)
            if q is not None:
                x, y, z, w = q  # narrowed from the Optional by unpacking (numba)
                out[k, 0], out[k, 1], out[k, 2], out[k, 3] = x, y, z, w
        else:
            r = triad_rotation(*args)
            if r is not None:
                r0, r1, r2, r3, r4, r5, r6, r7, r8 = r
                out[k, 0], out[k, 1], out[k, 2] = r0, r1, r2
                out[k, 3], out[k, 4], out[k, 5] = r3, r4, r5
                out[k, 6], out[k, 7], out[k, 8] = r6, r7, r8


def _stacks(sun_body: ArrayLike, b_body: ArrayLike, sun_ref: ArrayLike, b_ref: ArrayLike
            ) -> tuple[tuple[FloatArray, FloatArray, FloatArray, FloatArray], int]:
    """The four (N, 3) stacks (contiguous float64; each 1 or N rows) and N."""
    sb, bb, sr, br = (np.ascontiguousarray(as_vector_stack(v, name=n), dtype=np.float64) for v, n in (
        (sun_body, "sun_body"), (b_body, "b_body"), (sun_ref, "sun_ref"), (b_ref, "b_ref")))
    _broadcast(sb, bb, sr, br)  # the lengths checked
    return (sb, bb, sr, br), max(sb.shape[0], bb.shape[0], sr.shape[0], br.shape[0])


def triad_matrix(
    *, sun_body: ArrayLike, b_body: ArrayLike, sun_ref: ArrayLike, b_ref: ArrayLike
) -> FloatArray:
    """TRIAD attitude matrices ``A`` (N, 3, 3), v_body = A v_gei (seed 000 section 2).

    ``sun_body``/``b_body``: measured sunline and field in sampex_body (N, 3);
    ``sun_ref``/``b_ref``: modelled sunline and field in GEI (N, 3), any length.  The
    sunline is matched exactly; the field fixes the rotation about it
    (:func:`triad_rotation` per row, a compiled loop).  Degenerate rows are NaN.
    """
    stacks, n = _stacks(sun_body, b_body, sun_ref, b_ref)
    r = np.full((n, 9), np.nan)
    _triad_rows(*stacks, r)
    return np.asarray(np.transpose(r.reshape(-1, 3, 3), (0, 2, 1)), dtype=np.float64)


def triad_q(
    *, sun_body: ArrayLike, b_body: ArrayLike, sun_ref: ArrayLike, b_ref: ArrayLike
) -> FloatArray:
    """TRIAD as quaternions ``q_gei_body`` (N, 4), (x, y, z, w), w >= 0 (:func:`triad` per
    row, a compiled loop; arguments as :func:`triad_matrix`); NaN rows if degenerate."""
    stacks, n = _stacks(sun_body, b_body, sun_ref, b_ref)
    out = np.full((n, 4), np.nan)
    _triad_rows(*stacks, out)
    return out


def _wahba_terms(
    sun_body: ArrayLike, b_body: ArrayLike, sun_ref: ArrayLike, b_ref: ArrayLike,
    weights: tuple[float, float],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Attitude profile matrix B = sum a_i b_i r_i^T (N, 3, 3), S = B + B^T, z, sigma = tr B."""
    w_sun, w_b = float(weights[0]), float(weights[1])
    if not (w_sun > 0.0 and w_b > 0.0 and np.isfinite(w_sun + w_b)):
        raise ValueError(f"weights: expected two positive finite numbers, got {weights}")
    sb, bb, sr, br = _broadcast(
        _unit_rows(sun_body, "sun_body"),
        _unit_rows(b_body, "b_body"),
        _unit_rows(sun_ref, "sun_ref"),
        _unit_rows(b_ref, "b_ref"),
    )
    prof = w_sun * np.einsum("ni,nj->nij", sb, sr) + w_b * np.einsum("ni,nj->nij", bb, br)
    s = prof + np.transpose(prof, (0, 2, 1))
    z = w_sun * np.cross(sb, sr) + w_b * np.cross(bb, br)
    sigma = np.trace(prof, axis1=1, axis2=2)
    return prof, s, z, sigma


def _degenerate(
    sun_body: ArrayLike, b_body: ArrayLike, sun_ref: ArrayLike, b_ref: ArrayLike
) -> NDArray[np.bool_]:
    sb, bb, sr, br = _broadcast(
        _unit_rows(sun_body, "sun_body"),
        _unit_rows(b_body, "b_body"),
        _unit_rows(sun_ref, "sun_ref"),
        _unit_rows(b_ref, "b_ref"),
    )
    sin_b = np.linalg.norm(np.cross(sb, bb), axis=1)
    sin_r = np.linalg.norm(np.cross(sr, br), axis=1)
    return np.asarray(~((sin_b > _MIN_SIN) & (sin_r > _MIN_SIN)))


def davenport_q(
    *,
    sun_body: ArrayLike,
    b_body: ArrayLike,
    sun_ref: ArrayLike,
    b_ref: ArrayLike,
    weights: tuple[float, float] = (1.0, 1.0),
) -> FloatArray:
    """Davenport's q-method: ``q_gei_body`` (N, 4) maximising the Wahba gain.

    K = [[S - sigma I, z], [z^T, sigma]]; the optimal quaternion is the
    eigenvector of the largest eigenvalue of K.  In Shuster's vector-first
    convention A(q) = (q4^2 - |q|^2) I + 2 q q^T - 2 q4 [q x], which equals
    R(q)^T of scipy/ROS, so the eigenvector *is* ``q_gei_body`` (x, y, z, w).
    ``weights`` = (sun, field).  Degenerate rows are NaN.
    """
    _, s, z, sigma = _wahba_terms(sun_body, b_body, sun_ref, b_ref, weights)
    n = s.shape[0]
    k = np.zeros((n, 4, 4))
    k[:, :3, :3] = s - sigma[:, None, None] * np.eye(3)
    k[:, :3, 3] = z
    k[:, 3, :3] = z
    k[:, 3, 3] = sigma
    bad = _degenerate(sun_body, b_body, sun_ref, b_ref) | ~np.all(np.isfinite(k), axis=(1, 2))
    k[bad] = np.eye(4)
    _, vecs = np.linalg.eigh(k)
    q = np.asarray(vecs[:, :, -1], dtype=np.float64)
    q[q[:, 3] < 0] *= -1.0
    q[bad] = np.nan
    return q


def _quest_once(
    s: FloatArray, z: FloatArray, sigma: FloatArray, lam0: float, iterations: int
) -> FloatArray:
    """Shuster's QUEST: Newton on the characteristic equation, then the Gibbs form.

    Returns unnormalised (x, gamma) rows (N, 4) in the vector-first convention.
    """
    kappa = (
        s[:, 1, 1] * s[:, 2, 2] - s[:, 1, 2] * s[:, 2, 1]
        + s[:, 0, 0] * s[:, 2, 2] - s[:, 0, 2] * s[:, 2, 0]
        + s[:, 0, 0] * s[:, 1, 1] - s[:, 0, 1] * s[:, 1, 0]
    )  # trace of adj(S)
    with np.errstate(invalid="ignore"):
        delta = np.linalg.det(s)
    sz = np.einsum("nij,nj->ni", s, z)
    s2z = np.einsum("nij,nj->ni", s, sz)
    a = sigma**2 - kappa
    b = sigma**2 + np.einsum("ni,ni->n", z, z)
    c = delta + np.einsum("ni,ni->n", z, sz)
    d = np.einsum("ni,ni->n", z, s2z)
    lam = np.full(sigma.shape, lam0)
    for _ in range(iterations):
        f = (lam**2 - a) * (lam**2 - b) - c * lam + c * sigma - d
        df = 2.0 * lam * (2.0 * lam**2 - a - b) - c
        lam = lam - f / df
    alpha = lam**2 - sigma**2 + kappa
    beta = lam - sigma
    gamma = (lam + sigma) * alpha - delta
    x = alpha[:, None] * z + beta[:, None] * sz + s2z
    return np.concatenate([x, gamma[:, None]], axis=1)


def quest_q(
    *,
    sun_body: ArrayLike,
    b_body: ArrayLike,
    sun_ref: ArrayLike,
    b_ref: ArrayLike,
    weights: tuple[float, float] = (1.0, 1.0),
    iterations: int = 8,
) -> FloatArray:
    """QUEST (Shuster): ``q_gei_body`` (N, 4) (x, y, z, w), w >= 0; NaN if degenerate.

    The largest eigenvalue of K is found by Newton's method from lambda0 =
    sum of weights.  The Gibbs form is ill-conditioned for rotations near
    180 deg (gamma ~ 0), so, as in Shuster's method of sequential rotations,
    the problem is also solved with the reference vectors rotated 180 deg about
    each GEI axis, the best-conditioned of the four is kept per row and the
    rotation is composed back through the attitude matrix.
    """
    lam0 = float(weights[0]) + float(weights[1])
    sun_r = as_vector_stack(sun_ref, name="sun_ref")
    b_r = as_vector_stack(b_ref, name="b_ref")
    flips = [np.ones(3), np.array([1.0, -1.0, -1.0]), np.array([-1.0, 1.0, -1.0]),
             np.array([-1.0, -1.0, 1.0])]  # identity, 180 deg about x, y, z
    cands = []
    for flip in flips:
        _, s, z, sigma = _wahba_terms(sun_body, b_body, sun_r * flip, b_r * flip, weights)
        cands.append(_quest_once(s, z, sigma, lam0, iterations))
    # The unnormalised results share one scale factor, so the largest |gamma| is the
    # best-conditioned frame (its |q4| >= 1/2).
    gam = np.stack([np.abs(c[:, 3]) for c in cands], axis=1)
    gam[~np.isfinite(gam)] = -1.0
    best = np.argmax(gam, axis=1)
    q = np.full((best.shape[0], 4), np.nan)
    for k, flip in enumerate(flips):
        rows = np.flatnonzero(best == k)
        if rows.size == 0:
            continue
        qk = cands[k][rows]
        with np.errstate(invalid="ignore", divide="ignore"):
            qk = qk / np.linalg.norm(qk, axis=1, keepdims=True)
        if k == 0:
            q[rows] = qk
            continue
        # A' maps the rotated references to body: b = A' (F r), so A = A' F.
        ok = np.all(np.isfinite(qk), axis=1)
        if np.any(ok):
            q[rows[ok]] = q_from_attitude_matrix(attitude_matrix(qk[ok]) * flip[None, None, :])
    q[q[:, 3] < 0] *= -1.0
    q[_degenerate(sun_body, b_body, sun_ref, b_ref)] = np.nan
    return np.asarray(q, dtype=np.float64)

