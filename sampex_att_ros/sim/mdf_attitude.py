"""The MDF generator's own attitude in the PS and RS sets (seed 000 sections 3, 4 and 6).

These are the attitude values the science teams received, which the Data Center's
ground correction replaces; the simulator computes them exactly as the seed says the
MDF generation software did, from the downlinked AS sets (bad quaternions included:
the generator did not scrub them, seed 000 section 3):

- PS sets (section 3): "The MDF generation software combined attitude from the most
  recent quaternion with the spacecraft's location and the model field at that location
  to calculate the pitch angle ..., the angle between the boresight direction and the
  local zenith, and the azimuth ...  along with a direction cosine array calculated from
  the most recent quaternion.  (If there were any PS sets with time stamps before the
  first quaternion of the day, then that first quaternion was used ... instead of the
  last one from the previous day.)"  The MDF is per UTC day, so "most recent" means the
  latest AS set of the same day at or before the PS time.  Through coast and gaps the
  attitude therefore stays frozen in GEI (section 4).  The direction cosines are
  ``A = R(q)^T`` (DESIGN section 3; :func:`direction_cosines`); the angles come from
  :func:`sampex_att_ros.core.ground.pointing.boresight_angles`.
- RS sets on spin days (section 3): "the two quaternions on either side of the midpoint of
  the RS set accumulation interval (time stamp plus 3 seconds) were identified, and they
  were interpolated to that midpoint"; in coast (section 6: "A gap between quaternions of
  more than six seconds indicated coast mode or a data gap") "the spacecraft was assumed
  to be rotating at a constant rate of 0.1053 radians per second about its Y axis ... from
  the last available quaternion to the midpoint".  Interpolation is the slerp of the two
  quaternions (scipy Slerp).  The field at the midpoint is the PS-set model field
  interpolated linearly to it (the sets are 6 s apart, the same onboard model), and the
  position likewise (chord error < 40 m in 6 s).  RS sets before the first quaternion of
  the day have no "last available quaternion" and stay NaN.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.astro.timescale import SECONDS_PER_DAY
from ..core.ground.pointing import BORESIGHT_BODY, boresight_angles
from ..core.streams.ps_interp import interpolate_model
from ..core.streams.records import AsSets, PsSets, RsSets

__all__ = [
    "MDF_SPIN_RATE_RPS",
    "RS_MIDPOINT_S",
    "SPIN_AS_MAX_SPACING_S",
    "direction_cosines",
    "latest_of_day",
    "ps_mdf_attitude",
    "rs_mdf_attitude",
]

MDF_SPIN_RATE_RPS = 0.1053
"""The MDF generator's assumed spin rate about body +Y, rad/s (seed 000 section 6)."""

RS_MIDPOINT_S = 3.0
"""RS accumulation midpoint after its stamp, s (seed 000 sections 3 and 6)."""

SPIN_AS_MAX_SPACING_S = 6.0
"""Quaternions further apart than this bracket coast or a gap (seed 000 section 6)."""


def direction_cosines(q_gei_body: ArrayLike) -> FloatArray:
    """(N, 3, 3) direction cosine matrices ``A = R(q)^T`` (v_body = A v_gei); NaN rows stay NaN."""
    q = np.atleast_2d(np.asarray(q_gei_body, dtype=np.float64))
    out = np.full((q.shape[0], 3, 3), np.nan)
    good = np.all(np.isfinite(q), axis=1)
    if np.any(good):
        out[good] = np.transpose(Rotation.from_quat(q[good]).as_matrix(), (0, 2, 1))
    return out


def _canonical(*arrays: FloatArray) -> tuple[FloatArray, ...]:
    """The arrays with every NaN the canonical quiet NaN (arithmetic can flip its sign)."""
    return tuple(np.where(np.isnan(a), np.nan, a) for a in arrays)


def _day(t_s: FloatArray) -> FloatArray:
    return np.asarray(np.floor(t_s / SECONDS_PER_DAY) * SECONDS_PER_DAY, dtype=np.float64)


def latest_of_day(t_as_s: FloatArray, t_s: FloatArray) -> IntArray:
    """Index (N,) of the latest AS time of the same UTC day at or before each ``t_s``.

    Before the first AS set of its day: that first set (seed 000 section 3); -1 when the
    day has no AS set.  ``t_as_s`` must be increasing.
    """
    t = np.asarray(t_s, dtype=np.float64)
    ta = np.asarray(t_as_s, dtype=np.float64)
    out = np.full(t.shape[0], -1, dtype=np.int64)
    if ta.size == 0 or t.size == 0:
        return out
    day_t = _day(t)
    first = np.searchsorted(ta, day_t, side="left")  # first AS of the day
    end = np.searchsorted(ta, day_t + SECONDS_PER_DAY, side="left")
    latest = np.searchsorted(ta, t + 1e-9, side="right") - 1
    has = first < end
    idx = np.where(latest < first, first, latest)
    out[has] = idx[has]
    return out


def ps_mdf_attitude(
    ps: PsSets, as_sets: AsSets, *, boresight_body: ArrayLike = BORESIGHT_BODY
) -> PsSets:
    """``ps`` with its ``mdf_*`` fields set from the AS sets (module docstring, seed 000 sec. 3).

    ``as_sets`` (times increasing) are the downlinked AS sets as the MDF holds them.
    Returns a new :class:`PsSets`; the other fields are shared.
    """
    idx = latest_of_day(as_sets.t_s, ps.t_s)
    n = len(ps)
    q = np.full((n, 4), np.nan)
    age = np.full(n, np.nan)
    ok = idx >= 0
    q[ok] = as_sets.q_gei_body[idx[ok]]
    age[ok] = ps.t_s[ok] - as_sets.t_s[idx[ok]]
    pitch, zenith, azimuth = _canonical(*boresight_angles(q, ps.r_gei_m, ps.b_model_gei_T, boresight_body))
    return PsSets(
        **{
            **ps.__dict__,
            "q_mdf_gei_body": q,
            "mdf_pitch_rad": pitch,
            "mdf_zenith_rad": zenith,
            "mdf_azimuth_rad": azimuth,
            "mdf_quaternion_age_s": age,
        }
    )


def _interp_rows(t_ps: FloatArray, values: FloatArray, t: FloatArray) -> FloatArray:
    return np.stack([np.interp(t, t_ps, values[:, k]) for k in range(values.shape[1])], axis=1)


def rs_mdf_attitude(
    rs: RsSets,
    as_sets: AsSets,
    ps: PsSets,
    spin_mask: BoolArray,
    *,
    boresight_body: ArrayLike = BORESIGHT_BODY,
    spin_rate_rps: float = MDF_SPIN_RATE_RPS,
) -> RsSets:
    """``rs`` with its ``mdf_*`` fields: the MDF generator's spin-day RS-set attitude.

    ``spin_mask`` (N,) marks the RS sets of spin days (the others stay NaN).  At
    ``tm = stamp + 3 s``: the slerp of the same-day AS quaternions on either side when
    they are at most 6 s apart, else ``q_last * Ry(spin_rate (tm - t_last))`` (coast rule,
    ``mdf_coast`` true).  Angles with the PS position and model field interpolated to
    ``tm`` (module docstring).
    """
    n = len(rs)
    mask = np.asarray(spin_mask, dtype=bool)
    if mask.shape != (n,):
        raise ValueError(f"rs_mdf_attitude spin_mask: expected shape ({n},), got {mask.shape}")
    q = np.full((n, 4), np.nan)
    coast = np.zeros(n, dtype=bool)
    tm = rs.t_s + RS_MIDPOINT_S
    ta = as_sets.t_s
    if ta.size and np.any(mask):
        day = _day(tm)
        first = np.searchsorted(ta, day, side="left")
        end = np.searchsorted(ta, day + SECONDS_PER_DAY, side="left")
        lo = np.searchsorted(ta, tm, side="right") - 1  # last quaternion at or before tm
        hi = lo + 1
        usable = mask & (lo >= first) & (lo < end)
        both = usable & (hi < end)
        hi_c = np.minimum(hi, ta.size - 1)
        lo_c = np.clip(lo, 0, ta.size - 1)
        spacing = np.where(both, ta[hi_c] - ta[lo_c], np.inf)
        interp = both & (spacing <= SPIN_AS_MAX_SPACING_S)
        for i in np.flatnonzero(interp):
            a, b = int(lo[i]), int(hi[i])
            ra = Rotation.from_quat(as_sets.q_gei_body[a])
            rb = Rotation.from_quat(as_sets.q_gei_body[b])
            frac = (tm[i] - ta[a]) / (ta[b] - ta[a])
            # slerp: ra * exp(frac * log(ra^-1 rb)), the shortest arc
            q[i] = (ra * Rotation.from_rotvec(frac * (ra.inv() * rb).as_rotvec())).as_quat()
        rule = usable & ~interp
        if np.any(rule):
            i_r = np.flatnonzero(rule)
            angle = spin_rate_rps * (tm[i_r] - ta[lo_c[i_r]])
            spin = Rotation.from_rotvec(np.outer(angle, [0.0, 1.0, 0.0]))
            q[i_r] = (Rotation.from_quat(as_sets.q_gei_body[lo_c[i_r]]) * spin).as_quat()
            coast[i_r] = True
    if len(ps):
        _, b_gei, _, valid = interpolate_model(
            ps.t_s, ps.sun_gei, ps.b_model_gei_T, ps.in_eclipse, tm, max_gap_s=12.0
        )
        r_gei = _interp_rows(ps.t_s, ps.r_gei_m, tm)
        r_gei[~valid] = np.nan
    else:
        b_gei = np.full((n, 3), np.nan)
        r_gei = np.full((n, 3), np.nan)
    pitch, zenith, azimuth = _canonical(*boresight_angles(q, r_gei, b_gei, boresight_body))
    return RsSets(
        **{
            **rs.__dict__,
            "q_mdf_gei_body": q,
            "mdf_pitch_rad": pitch,
            "mdf_zenith_rad": zenith,
            "mdf_azimuth_rad": azimuth,
            "mdf_coast": coast,
        }
    )
