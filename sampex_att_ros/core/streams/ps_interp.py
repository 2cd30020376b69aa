"""Modelled sun and field at arbitrary times from PS sets (seed 000 section 3).

The ACS evaluates its orbit propagator and field model continuously; on the
ground we only have them every 6 s in the PS sets.  The modelled sunline and
field at a magnetometer sample time are taken linearly between the two PS sets
that bracket it (the sunline renormalised), never from the nearest, possibly
stale, set.  Times outside PS coverage, or inside a gap between PS sets longer
than ``max_gap_s``, are invalid.

A PS set stream is usable only in strictly increasing time order with finite
vectors; :func:`usable_ps_mask` gives the rule (the same rule the streaming
pairing in :mod:`sampex_att_ros.core.acs.stream` applies message by message):
a set with a non-finite or zero sun or field vector, or a non-finite stamp, is
unusable; of the rest, a set whose stamp is not later than every earlier usable
stamp (duplicate or out of order) is dropped.

Two forms of the one rule: :func:`interpolate_model` over many times at once (numpy,
the onboard ACS over a batch of TAM samples) and :class:`PsTrack`, the PS sets of a
time-ordered estimator held as they arrive and evaluated one time at a time in plain
floats (the RTSF's measurement epochs, the ground correction's MF times and RS
midpoints), where numpy on one row costs more than the arithmetic.  A test keeps the
two equal.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from numpy.typing import ArrayLike

from sampex_att_ros.core.arrays import BoolArray, FloatArray
from sampex_att_ros.core.streams.records import PsSets

__all__ = [
    "DEFAULT_PS_MAX_GAP_S",
    "PsModel",
    "PsTrack",
    "increasing_mask",
    "interpolate_model",
    "interpolate_ps",
    "usable_ps_mask",
]


#: Longest PS-set spacing (s) interpolated across; PS sets are nominally 6 s apart.
DEFAULT_PS_MAX_GAP_S = 60.0


def increasing_mask(t_s: ArrayLike, *, after: float = -np.inf) -> tuple[BoolArray, BoolArray, BoolArray]:
    """Keep-mask of a stream read in order, dropping stamps not later than all earlier ones.

    Returns ``(keep, duplicate, out_of_order)`` (N,) bool: ``duplicate`` where a
    stamp equals the latest earlier kept stamp (or ``after``), ``out_of_order``
    where it is earlier, and non-finite stamps are neither kept nor in either
    class.  ``after`` is the latest stamp kept before this chunk.
    """
    t = np.asarray(t_s, dtype=np.float64)
    finite = np.isfinite(t)
    prev = np.fmax.accumulate(np.concatenate([[after], np.where(finite, t, np.nan)]))[:-1]
    keep = finite & (t > prev)
    dup = finite & (t == prev)
    ooo = finite & (t < prev)
    return keep, dup, ooo


def _good_rows(*stacks: FloatArray) -> BoolArray:
    ok = np.ones(stacks[0].shape[0], dtype=bool)
    for s in stacks:
        ok &= np.all(np.isfinite(s), axis=1) & np.any(s != 0.0, axis=1)
    return ok


def usable_ps_mask(ps: PsSets) -> tuple[BoolArray, dict[str, int]]:
    """Mask (N,) of the PS sets usable for interpolation, and the reject counts.

    Counts: ``bad_vector`` (non-finite/zero sun or field, or non-finite stamp),
    ``duplicate`` and ``out_of_order`` stamps.
    """
    good = _good_rows(ps.sun_gei, ps.b_model_gei_T) & np.isfinite(ps.t_s)
    t_good = np.where(good, ps.t_s, np.nan)
    keep, dup, ooo = increasing_mask(t_good)
    counts = {
        "bad_vector": int(np.count_nonzero(~good)),
        "duplicate": int(np.count_nonzero(dup)),
        "out_of_order": int(np.count_nonzero(ooo)),
    }
    return keep, counts


def interpolate_model(
    ps_t_s: FloatArray,
    ps_sun_gei: FloatArray,
    ps_b_gei_T: FloatArray,
    ps_in_eclipse: BoolArray,
    t_s: ArrayLike,
    *,
    max_gap_s: float = DEFAULT_PS_MAX_GAP_S,
) -> tuple[FloatArray, FloatArray, BoolArray, BoolArray]:
    """Linear interpolation between bracketing PS sets (``ps_t_s`` strictly increasing).

    Returns ``(sun_gei (N, 3) unit, b_model_gei_T (N, 3) T, in_eclipse (N,),
    valid (N,))``.  A time equal to a PS stamp takes that set's values exactly.
    ``in_eclipse`` is true if either bracketing set is in eclipse (the stricter
    eclipse gating then applies, seed 000 section 4).  Invalid rows are NaN /
    False.
    """
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    n = t.shape[0]
    sun = np.full((n, 3), np.nan)
    b = np.full((n, 3), np.nan)
    ecl = np.zeros(n, dtype=bool)
    m = ps_t_s.shape[0]
    if m == 0 or n == 0:
        return sun, b, ecl, np.zeros(n, dtype=bool)
    hi = np.searchsorted(ps_t_s, t, side="left")  # first PS at or after t
    hi_c = np.minimum(hi, m - 1)
    exact = (hi < m) & (ps_t_s[hi_c] == t)
    lo = np.where(exact, hi_c, hi - 1)
    valid = np.isfinite(t) & (exact | ((hi > 0) & (hi < m)))
    lo_c = np.clip(lo, 0, m - 1)
    hi_e = np.where(exact, lo_c, hi_c)
    span = ps_t_s[hi_e] - ps_t_s[lo_c]
    valid &= span <= max_gap_s
    idx_lo, idx_hi = lo_c[valid], hi_e[valid]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(exact[valid], 0.0, (t[valid] - ps_t_s[idx_lo]) / span[valid])
    s = ps_sun_gei[idx_lo] + w[:, None] * (ps_sun_gei[idx_hi] - ps_sun_gei[idx_lo])
    sun[valid] = s / np.linalg.norm(s, axis=1, keepdims=True)
    b[valid] = ps_b_gei_T[idx_lo] + w[:, None] * (ps_b_gei_T[idx_hi] - ps_b_gei_T[idx_lo])
    ecl[valid] = ps_in_eclipse[idx_lo] | ps_in_eclipse[idx_hi]
    return sun, b, ecl, valid


def interpolate_ps(
    ps: PsSets, t_s: ArrayLike, *, max_gap_s: float = DEFAULT_PS_MAX_GAP_S
) -> tuple[FloatArray, FloatArray, BoolArray, BoolArray]:
    """Modelled sun (N, 3), field (N, 3, T, gei), eclipse (N,) and validity (N,) at ``t_s``.

    Unusable PS sets (:func:`usable_ps_mask`) are ignored; see
    :func:`interpolate_model` for the rule.
    """
    keep, _ = usable_ps_mask(ps)
    return interpolate_model(
        ps.t_s[keep], ps.sun_gei[keep], ps.b_model_gei_T[keep], ps.in_eclipse[keep], t_s,
        max_gap_s=max_gap_s,
    )


#: The PS-set model at one time: (sun_gei unit, b_model_gei_T T, r_gei_m m, in_eclipse).
PsModel = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float], bool]


class PsTrack:
    """The usable PS sets of a time-ordered stream, held as they arrive (plain floats).

    :meth:`append` takes a set (stamps strictly increasing, vectors finite and non-zero:
    the input stage's rule); :meth:`at` gives the model at one time by the rule of
    :func:`interpolate_model`, the position by the same linear rule; :meth:`drop_front`
    forgets the oldest sets.  Rows are ``(t, sun x3, b x3, r x3, eclipse)``.
    """

    def __init__(self) -> None:
        self.t_s: list[float] = []
        self._rows: list[tuple[float, ...]] = []

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def last_t_s(self) -> float:
        """Stamp of the latest set (-inf before the first)."""
        return self.t_s[-1] if self.t_s else -math.inf

    def latest_sun(self) -> tuple[float, float, float]:
        """The unit sunline (gei) of the latest set (the track must not be empty)."""
        r = self._rows[-1]
        n = math.sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3])
        return (r[1] / n, r[2] / n, r[3] / n)

    def append(self, t_s: float, vector: FloatArray) -> None:
        """Add a PS set: ``vector`` (10,) as the PS measurement layout (sun_gei, b_model_gei_T,
        r_gei_m, in_eclipse; core.streams.measurement)."""
        self.t_s.append(t_s)
        self._rows.append((t_s, *vector.tolist()))

    def drop_front(self, count: int) -> None:
        """Forget the ``count`` oldest sets."""
        if count > 0:
            del self.t_s[:count]
            del self._rows[:count]

    def at(self, t_s: float, max_gap_s: float) -> PsModel | None:
        """Sun (unit), field and position (gei) and eclipse at ``t_s``; None where
        :func:`interpolate_model` calls the time invalid.

        Linear between the bracketing sets (a stamp equal to a set takes it exactly), the
        sun renormalised, invalid outside the sets or across a gap above ``max_gap_s``;
        eclipse if either set says so.
        """
        ts = self.t_s
        m = len(ts)
        if m == 0 or not math.isfinite(t_s):
            return None
        hi = bisect.bisect_left(ts, t_s)  # first set at or after t_s
        if hi < m and ts[hi] == t_s:
            r = self._rows[hi]
            n = math.sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3])
            return ((r[1] / n, r[2] / n, r[3] / n), (r[4], r[5], r[6]), (r[7], r[8], r[9]), r[10] != 0.0)
        if not 0 < hi < m:
            return None
        a, c = self._rows[hi - 1], self._rows[hi]
        span = c[0] - a[0]
        if not span <= max_gap_s:
            return None
        w = (t_s - a[0]) / span
        v = [a[i] + w * (c[i] - a[i]) for i in range(1, 10)]
        n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        return ((v[0] / n, v[1] / n, v[2] / n), (v[3], v[4], v[5]), (v[6], v[7], v[8]),
                (a[10] != 0.0) or (c[10] != 0.0))
