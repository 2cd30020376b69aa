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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from sampex_att_ros.core.arrays import BoolArray, FloatArray
from sampex_att_ros.core.streams.records import PsSets

__all__ = [
    "DEFAULT_PS_MAX_GAP_S",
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
