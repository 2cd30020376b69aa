"""Scoring attitude estimates against the simulator's truth.

The one place where attitude error is defined, for ``sampex-att report`` and the
accuracy benchmarks:

- :func:`truth_at` interpolates the truth orientation (the /truth/state stream,
  ``q_gei_body`` (M, 4), ROS order (x, y, z, w)) to arbitrary times by Slerp;
  times outside the truth coverage get NaN rows.
- :func:`attitude_error_rad` is the total error, the angle of the rotation
  between estimate and truth (:func:`~sampex_att_ros.core.astro.frames.rotation_angle_rad`).
- :func:`axis_errors_rad` splits it into body-axis components: the rotation
  vector of the small rotation ``dR = R(q_truth)^-1 R(q_est)`` (``R(q_est) =
  R(q_truth) dR``: the estimated body axes are the true ones turned by ``dR``,
  expressed in sampex_body).  Columns: roll about X, pitch about Y and yaw
  about Z.  Body +Y is the nominal sunline (DESIGN section 3), so the pitch
  error is the rotation about the sunline: the component that only the
  magnetometer determines and that TRIAD loses when the sun and field are
  co-aligned (seed 000 section 4).  A positive component is a positive
  (right-handed) rotation of the estimate about that body axis.
- :class:`ErrorStats` summarises error magnitudes (NaN ignored) in degrees.
- :func:`coast_fraction` is the fraction of samples flagged coast.
- :func:`score_attitude` does all of it for one estimate stream (times and
  quaternions) against the truth stream: the :class:`AttitudeScore`.

Arrays: quaternions (N, 4) or (4,), times ``t_s`` (N,) float64 seconds UTC.
A NaN row of an estimate (no solution) gives NaN errors.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation, Slerp

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.frames import as_vector_stack, rotation_angle_rad
from sampex_att_ros.core.errors import ScoringError

__all__ = [
    "AXIS_NAMES",
    "AttitudeScore",
    "ErrorStats",
    "attitude_error_rad",
    "axis_errors_rad",
    "coast_fraction",
    "score_attitude",
    "truth_at",
]


#: Column names of :func:`axis_errors_rad` (rotations about body X, Y, Z).
AXIS_NAMES = ("roll", "pitch", "yaw")


def _times(t_s: ArrayLike, *, name: str) -> FloatArray:
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    if t.ndim != 1:
        raise ScoringError(f"{name}: expected shape (N,), got {np.shape(t_s)}")
    return t


def _quaternions(q: ArrayLike, t: FloatArray, *, name: str, times: str) -> FloatArray:
    """``q`` as an (N, 4) stack with one row per time of ``t`` (N,), named ``times`` in messages."""
    try:
        out = as_vector_stack(q, name=name, width=4)
    except ValueError as exc:
        raise ScoringError(str(exc)) from None
    if out.shape[0] != t.shape[0]:
        raise ScoringError(f"{name}: expected {t.shape[0]} rows ({times}), got {out.shape[0]}")
    return out


def _pair(q_est: ArrayLike, q_truth: ArrayLike) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Both stacks as (N, 4) (one side may be a single row) and the rows where both are finite."""
    try:
        qe = as_vector_stack(q_est, name="q_est", width=4)
        qt = as_vector_stack(q_truth, name="q_truth", width=4)
    except ValueError as exc:
        raise ScoringError(str(exc)) from None
    if qe.shape[0] != qt.shape[0] and 1 not in (qe.shape[0], qt.shape[0]):
        raise ScoringError(f"q_est and q_truth: {qe.shape[0]} vs {qt.shape[0]} rows")
    n = max(qe.shape[0], qt.shape[0])
    qe = np.broadcast_to(qe, (n, 4))
    qt = np.broadcast_to(qt, (n, 4))
    ok = np.all(np.isfinite(qe), axis=1) & np.all(np.isfinite(qt), axis=1)
    ok &= (np.linalg.norm(qe, axis=1) > 0.0) & (np.linalg.norm(qt, axis=1) > 0.0)
    return qe, qt, ok


def truth_at(truth_t_s: ArrayLike, truth_q_gei_body: ArrayLike, t_s: ArrayLike) -> FloatArray:
    """Truth orientation (N, 4) at times ``t_s`` (N,), Slerp between truth samples.

    ``truth_t_s`` (M,) must be strictly increasing and ``truth_q_gei_body`` (M, 4)
    finite unit quaternions.  Rows of ``t_s`` outside ``[truth_t_s[0],
    truth_t_s[-1]]`` (or non-finite) are NaN; with a single truth sample only that
    exact time is covered.
    """
    tt = _times(truth_t_s, name="truth_t_s")
    qt = _quaternions(truth_q_gei_body, tt, name="truth_q_gei_body", times="truth_t_s")
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(qt))):
        raise ScoringError("truth_t_s, truth_q_gei_body: expected finite values")
    if tt.size > 1 and not np.all(np.diff(tt) > 0.0):
        raise ScoringError("truth_t_s: expected strictly increasing times")
    t = _times(t_s, name="t_s")
    out = np.full((t.shape[0], 4), np.nan)
    if tt.size == 0:
        return out
    inside = np.isfinite(t) & (t >= tt[0]) & (t <= tt[-1])
    if not inside.any():
        return out
    if tt.size == 1:
        out[inside] = qt[0] / np.linalg.norm(qt[0])
        return out
    slerp = Slerp(tt, Rotation.from_quat(qt))
    out[inside] = slerp(t[inside]).as_quat()
    return out


def attitude_error_rad(q_est: ArrayLike, q_truth: ArrayLike) -> FloatArray:
    """Total attitude error (N,), rad in [0, pi]: angle of the rotation from truth to estimate.

    NaN where either row is NaN (or zero).  One side may be a single quaternion.
    """
    qe, qt, ok = _pair(q_est, q_truth)
    out = np.full(qe.shape[0], np.nan)
    if ok.any():
        out[ok] = rotation_angle_rad(qt[ok], qe[ok])
    return out


def axis_errors_rad(q_est: ArrayLike, q_truth: ArrayLike) -> FloatArray:
    """Body-axis errors (N, 3), rad: rotation vector of ``R(q_truth)^-1 R(q_est)``.

    Columns (:data:`AXIS_NAMES`): roll about body X, pitch about body Y (the
    sunline), yaw about body Z; the norm of a row is :func:`attitude_error_rad`.
    NaN rows where either input row is NaN.
    """
    qe, qt, ok = _pair(q_est, q_truth)
    out = np.full((qe.shape[0], 3), np.nan)
    if ok.any():
        d = Rotation.from_quat(qt[ok]).inv() * Rotation.from_quat(qe[ok])
        out[ok] = d.as_rotvec()
    return out


@dataclass(frozen=True)
class ErrorStats:
    """Statistics of error magnitudes in degrees; ``n`` finite values (NaN stats if 0)."""

    n: int
    median_deg: float
    p95_deg: float
    max_deg: float
    rms_deg: float

    @classmethod
    def from_errors(cls, errors_rad: ArrayLike) -> ErrorStats:
        """Stats of ``|errors_rad|`` (any shape, rad); NaN values are ignored."""
        e = np.abs(np.asarray(errors_rad, dtype=np.float64).ravel())
        e = e[np.isfinite(e)]
        if e.size == 0:
            return cls(n=0, median_deg=math.nan, p95_deg=math.nan, max_deg=math.nan, rms_deg=math.nan)
        d = np.degrees(e)
        return cls(
            n=int(d.size),
            median_deg=float(np.median(d)),
            p95_deg=float(np.percentile(d, 95.0)),
            max_deg=float(d.max()),
            rms_deg=float(np.sqrt(np.mean(d * d))),
        )

    def as_dict(self) -> dict[str, float | int | None]:
        """Plain dict for JSON (NaN becomes None)."""
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(self).items()}


def coast_fraction(coast: ArrayLike, *, valid: ArrayLike | None = None) -> float:
    """Fraction (0..1) of samples whose coast flag is set; NaN with no samples.

    ``valid`` (same shape, bool) restricts the count to those samples (e.g. not dropped).
    """
    c = np.asarray(coast, dtype=bool).ravel()
    if valid is not None:
        v = np.asarray(valid, dtype=bool).ravel()
        if v.shape != c.shape:
            raise ScoringError(f"valid: expected shape {c.shape} (coast), got {v.shape}")
        c = c[v]
    return float(np.mean(c)) if c.size else math.nan


@dataclass(frozen=True)
class AttitudeScore:
    """One estimate stream scored against truth (N estimate samples).

    ``total_rad`` (N,) :func:`attitude_error_rad`; ``axes_rad`` (N, 3)
    :func:`axis_errors_rad` (roll, pitch, yaw); both NaN without a solution or
    outside the truth coverage.  ``included`` (N,) the samples the statistics
    use (finite error and in the caller's ``include`` mask); ``total``, ``roll``,
    ``pitch``, ``yaw`` their :class:`ErrorStats` (magnitudes, deg).
    """

    t_s: FloatArray
    total_rad: FloatArray
    axes_rad: FloatArray
    included: NDArray[np.bool_]
    total: ErrorStats
    roll: ErrorStats
    pitch: ErrorStats
    yaw: ErrorStats


def score_attitude(
    t_s: ArrayLike,
    q_gei_body: ArrayLike,
    truth_t_s: ArrayLike,
    truth_q_gei_body: ArrayLike,
    *,
    include: ArrayLike | None = None,
) -> AttitudeScore:
    """Score estimates ``q_gei_body`` (N, 4) at ``t_s`` (N,) against the truth stream.

    Truth is Slerp-interpolated to ``t_s`` (:func:`truth_at`).  ``include`` (N,)
    bool limits the statistics (e.g. ``~coast``); None = every sample.
    """
    t = _times(t_s, name="t_s")
    q = _quaternions(q_gei_body, t, name="q_gei_body", times="t_s")
    q_truth = truth_at(truth_t_s, truth_q_gei_body, t)
    total = attitude_error_rad(q, q_truth)
    axes = axis_errors_rad(q, q_truth)
    included = np.isfinite(total)
    if include is not None:
        inc = np.asarray(include, dtype=bool)
        if inc.shape != t.shape:
            raise ScoringError(f"include: expected shape {t.shape} (t_s), got {inc.shape}")
        included &= inc
    return AttitudeScore(
        t_s=t,
        total_rad=total,
        axes_rad=axes,
        included=included,
        total=ErrorStats.from_errors(total[included]),
        roll=ErrorStats.from_errors(axes[included, 0]),
        pitch=ErrorStats.from_errors(axes[included, 1]),
        yaw=ErrorStats.from_errors(axes[included, 2]),
    )
