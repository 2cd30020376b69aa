"""Attitude conventions, written once.

An orientation ``q_gei_body`` is a unit quaternion in ROS order (x, y, z, w) that
rotates body vectors into GEI: ``v_gei = R(q) v_body``.  The seeds' attitude
matrix ``A`` maps the other way, ``v_body = A v_gei`` (seed 002 section 3,
"A(q)"; seed 000 section 2), so ``A = R(q)^T``.

The fine sun sensor looks along body +Y (seed 002 section 2):
``alpha = atan2(s_x, s_y)``, ``beta = atan2(s_z, s_y)`` for the body sun unit
vector ``s``.

All functions accept a single item or a stack along the first axis (scipy's Rotation);
the same conventions for one sample in plain floats are :mod:`sampex_att_ros.core.kit.quat`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.arrays import FloatArray

__all__ = [
    "as_vector_stack",
    "attitude_matrix",
    "fss_angles",
    "fss_unit_vector",
    "normalize",
    "q_from_attitude_matrix",
    "rotate_body_to_gei",
    "rotate_gei_to_body",
    "rotation_angle_rad",
]



def as_vector_stack(v: ArrayLike, *, name: str, width: int = 3) -> FloatArray:
    """Return ``v`` as a float array of shape (N, width).

    Raises ``ValueError`` naming ``name`` and the expected and actual shapes.
    """
    arr = np.asarray(v, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(
            f"{name}: expected shape ({width},) or (N, {width}), got {np.shape(v)}"
        )
    return arr


def normalize(v: ArrayLike, *, name: str = "vector") -> FloatArray:
    """Unit vectors of a (N, 3) stack; rows of zero norm become NaN."""
    arr = as_vector_stack(v, name=name)
    norm = np.linalg.norm(arr, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        out: FloatArray = np.asarray(arr / norm, dtype=np.float64)
    out[~np.isfinite(norm[:, 0]) | (norm[:, 0] == 0.0)] = np.nan
    return out


def attitude_matrix(q_gei_body: ArrayLike) -> FloatArray:
    """Seed attitude matrix ``A`` (v_body = A v_gei) of shape (N, 3, 3).

    ``q_gei_body`` is (4,) or (N, 4) in ROS order (x, y, z, w).
    """
    q = as_vector_stack(q_gei_body, name="q_gei_body", width=4)
    r_body_to_gei = Rotation.from_quat(q).as_matrix()
    return np.asarray(np.transpose(r_body_to_gei, (0, 2, 1)), dtype=np.float64)


def q_from_attitude_matrix(a_body_from_gei: ArrayLike) -> FloatArray:
    """Inverse of :func:`attitude_matrix`: (N, 3, 3) ``A`` -> (N, 4) ``q_gei_body``.

    The returned quaternions have w >= 0.
    """
    a = np.asarray(a_body_from_gei, dtype=np.float64)
    if a.ndim == 2:
        a = a[np.newaxis]
    if a.ndim != 3 or a.shape[1:] != (3, 3):
        raise ValueError(
            f"a_body_from_gei: expected shape (3, 3) or (N, 3, 3), got {np.shape(a_body_from_gei)}"
        )
    q = Rotation.from_matrix(np.transpose(a, (0, 2, 1))).as_quat()
    q[q[:, 3] < 0] *= -1.0
    return np.asarray(q, dtype=np.float64)


def rotate_gei_to_body(q_gei_body: ArrayLike, v_gei: ArrayLike) -> FloatArray:
    """``v_body = A(q) v_gei`` for stacks (N, 4) and (N, 3) (or broadcastable 1)."""
    q = as_vector_stack(q_gei_body, name="q_gei_body", width=4)
    v = as_vector_stack(v_gei, name="v_gei")
    return np.asarray(Rotation.from_quat(q).apply(v, inverse=True), dtype=np.float64)


def rotate_body_to_gei(q_gei_body: ArrayLike, v_body: ArrayLike) -> FloatArray:
    """``v_gei = R(q) v_body`` for stacks (N, 4) and (N, 3) (or broadcastable 1)."""
    q = as_vector_stack(q_gei_body, name="q_gei_body", width=4)
    v = as_vector_stack(v_body, name="v_body")
    return np.asarray(Rotation.from_quat(q).apply(v), dtype=np.float64)


def rotation_angle_rad(q_a: ArrayLike, q_b: ArrayLike) -> FloatArray:
    """Angle (rad, in [0, pi]) of the rotation between two orientation stacks."""
    qa = Rotation.from_quat(as_vector_stack(q_a, name="q_a", width=4))
    qb = Rotation.from_quat(as_vector_stack(q_b, name="q_b", width=4))
    return np.asarray((qa.inv() * qb).magnitude(), dtype=np.float64)


def fss_angles(s_body: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """FSS angles (alpha, beta) in rad of body sun vectors (N, 3).

    ``alpha = atan2(s_x, s_y)``, ``beta = atan2(s_z, s_y)`` (DESIGN section 3).
    """
    s = as_vector_stack(s_body, name="s_body")
    return np.arctan2(s[:, 0], s[:, 1]), np.arctan2(s[:, 2], s[:, 1])


def fss_unit_vector(alpha_rad: ArrayLike, beta_rad: ArrayLike) -> FloatArray:
    """Inverse of :func:`fss_angles` for a sun in the +Y hemisphere: (N, 3) unit."""
    a = np.atleast_1d(np.asarray(alpha_rad, dtype=np.float64))
    b = np.atleast_1d(np.asarray(beta_rad, dtype=np.float64))
    if a.shape != b.shape:
        raise ValueError(f"alpha_rad and beta_rad: shapes differ, {a.shape} vs {b.shape}")
    s = np.stack([np.tan(a), np.ones_like(a), np.tan(b)], axis=1)
    return np.asarray(s / np.linalg.norm(s, axis=1, keepdims=True), dtype=np.float64)
