"""Truth labels: the Table 1 flag each PS set should get (seed 000 sections 5-7).

The labels are computed from the simulator's truth and fault bookkeeping, not from any
ground-correction code, so they can score it.  Per PS set at time t (rules of seed 000,
thresholds from its text):

- the day's algorithm (section 7: "either spinning or non-spinning algorithms were used
  on whole days' data") is Table A1's (core.ground.spin_rates.SpinTable.spin_day);
- non-spin day: 0 when the onboard ACS was updating (not in coast) and no AS-only or
  telemetry gap covers t ("valid attitude data straight from the PS set"); otherwise the
  ground recomputes: 3 when the latest MF set is more than 5 s old, else 4 when the
  modelled sun-field angle is below 10 deg (or above 170 deg), else 2 when the latest
  good AS set is more than 1800 s old, else 1;
- spin day: with ``t_prev``/``t_next`` the good AS sets (bad quaternions deleted, as
  the Data Center did, section 3) bracketing t: 100 when they are at most 6 s apart,
  103 when more than 1100 s apart (or one is missing), 102 when the TRUE rotation
  between the true attitudes at those times has its axis more than 2.5 deg off body
  +Y, else 101;
- +10 inside a Table A1 transition for that algorithm (Appendix A;
  SpinTable.transition_mask), and on a spin-algorithm day wherever the craft was not
  in a full-spin span of the table (the "partial day" of section 7).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.astro.timescale import SECONDS_PER_DAY
from ..core.ground.spin_rates import SpinTable
from ..core.streams.truth import KIND_FLAG_LABEL, SimEvent

__all__ = [
    "AS_STALE_S",
    "MF_STALE_S",
    "SPIN_AXIS_LIMIT_RAD",
    "SPIN_GAP_LONG_S",
    "SPIN_SPACING_S",
    "SUN_B_MIN_RAD",
    "flag_label_events",
    "rotation_axis_off_y_rad",
    "table1_flag_labels",
]

MF_STALE_S = 5.0
AS_STALE_S = 1800.0
SUN_B_MIN_RAD = float(np.deg2rad(10.0))
SPIN_SPACING_S = 6.0
SPIN_GAP_LONG_S = 1100.0
SPIN_AXIS_LIMIT_RAD = float(np.deg2rad(2.5))


def rotation_axis_off_y_rad(q_a: FloatArray, q_b: FloatArray) -> FloatArray:
    """(N,) angle (rad) between body +-Y and the axis of the body rotation from q_a to q_b.

    ``R(q_a)^T R(q_b)`` is the rotation in body axes; rotations under 1e-6 rad have no
    defined axis and give 0.
    """
    rel = (Rotation.from_quat(q_a).inv() * Rotation.from_quat(q_b)).as_rotvec()
    norm = np.linalg.norm(rel, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.abs(rel[:, 1]) / norm
    out = np.arccos(np.clip(np.where(norm > 1e-6, cos, 1.0), -1.0, 1.0))
    return np.asarray(out, dtype=np.float64)


def _age(t_ref: FloatArray, t: FloatArray) -> FloatArray:
    """Age (s) of the latest ``t_ref`` at or before each ``t`` (inf if none)."""
    i = np.searchsorted(t_ref, t + 1e-9, side="right") - 1
    return np.where(i >= 0, t - t_ref[np.clip(i, 0, None)], np.inf)


def table1_flag_labels(
    t_ps: FloatArray,
    *,
    as_good_t_s: FloatArray,
    tam_t_s: FloatArray,
    acs_coast_at_ps: BoolArray,
    gap_at_ps: BoolArray,
    sun_b_model_rad: FloatArray,
    true_q_at: Callable[[FloatArray], FloatArray],
    spin_table: SpinTable,
) -> IntArray:
    """(N,) Table 1 flag of each PS time ``t_ps`` (module docstring).

    ``as_good_t_s`` increasing times of the downlinked AS sets less the bad ones;
    ``tam_t_s`` the downlinked MF set times; ``acs_coast_at_ps`` / ``gap_at_ps`` (N,) the
    onboard coast state and injected AS/telemetry gaps at the PS times;
    ``sun_b_model_rad`` (N,) the PS-set model sun-field angle; ``true_q_at(t)`` the true
    q_gei_body (M, 4) at times (M,).
    """
    t = np.asarray(t_ps, dtype=np.float64)
    n = t.shape[0]
    flags = np.zeros(n, dtype=np.int64)
    days = np.floor(t / SECONDS_PER_DAY) * SECONDS_PER_DAY
    spin_day = np.array([spin_table.spin_day(float(d)) for d in days]) if n else np.zeros(0, bool)
    ta = np.asarray(as_good_t_s, dtype=np.float64)
    # non-spin rules (section 5)
    mf_age = _age(np.asarray(tam_t_s, dtype=np.float64), t)
    as_age = _age(ta, t)
    sb = np.asarray(sun_b_model_rad, dtype=np.float64)
    degenerate = (sb < SUN_B_MIN_RAD) | (sb > np.pi - SUN_B_MIN_RAD)
    redo = np.asarray(acs_coast_at_ps, dtype=bool) | np.asarray(gap_at_ps, dtype=bool)
    non = np.where(mf_age > MF_STALE_S, 3, np.where(degenerate, 4, np.where(as_age > AS_STALE_S, 2, 1)))
    flags = np.where(redo, non, 0)
    # spin rules (section 6)
    if np.any(spin_day):
        hi = np.searchsorted(ta, t, side="left")
        hi = np.where((hi < ta.size) & (ta[np.clip(hi, 0, max(ta.size - 1, 0))] == t), hi + 1, hi)
        lo = np.searchsorted(ta, t, side="right") - 1
        both = (lo >= 0) & (hi < ta.size)
        lo_c = np.clip(lo, 0, max(ta.size - 1, 0))
        hi_c = np.clip(hi, 0, max(ta.size - 1, 0))
        spacing = np.where(both, ta[hi_c] - ta[lo_c], np.inf) if ta.size else np.full(n, np.inf)
        spin_flags = np.full(n, 103, dtype=np.int64)
        spin_flags[spacing <= SPIN_SPACING_S] = 100
        mid = (spacing > SPIN_SPACING_S) & (spacing <= SPIN_GAP_LONG_S)
        if np.any(mid):
            off = rotation_axis_off_y_rad(true_q_at(ta[lo_c[mid]]), true_q_at(ta[hi_c[mid]]))
            spin_flags[mid] = np.where(off > SPIN_AXIS_LIMIT_RAD, 102, 101)
        flags = np.where(spin_day, spin_flags, flags)
    plus = np.zeros(n, dtype=bool)
    for algo in (False, True):
        sel = spin_day == algo
        if np.any(sel):
            plus[sel] = spin_table.transition_mask(t[sel], spin_algorithm=algo)
    if np.any(spin_day):
        full = np.zeros(n, dtype=bool)
        for row in spin_table.rows:
            span = row.full_spin_span_s()
            if span is not None:
                full |= (t >= span[0]) & (t <= span[1])
        plus |= spin_day & ~full
    return np.asarray(flags + 10 * plus, dtype=np.int64)


def flag_label_events(t_ps: FloatArray, flags: IntArray, *, period_s: float = 6.0) -> list[SimEvent]:
    """KIND_FLAG_LABEL events: one per run of PS sets with the same label, [first, last + 6 s)."""
    t = np.asarray(t_ps, dtype=np.float64)
    f = np.asarray(flags, dtype=np.int64)
    if t.size == 0:
        return []
    cut = np.flatnonzero((np.diff(f) != 0) | (np.diff(t) > period_s + 1e-6)) + 1
    starts = np.concatenate([[0], cut])
    ends = np.concatenate([cut, [t.size]])
    return [
        SimEvent(
            KIND_FLAG_LABEL,
            float(t[a]),
            float(t[b - 1] + period_s),
            float(f[a]),
            f"PS sets should get Table 1 flag {int(f[a])} (truth label, seed 000 sections 5-7)",
        )
        for a, b in zip(starts, ends, strict=True)
    ]
