"""Telemetry set schedules and the RS-set clock and count models (seed 000 section 3).

- Playback streams (FSS, TAM/MF, wheel, MTA): every 5 s (SAMPEX_FACTS, seed 002
  section 4), anchored at the start of the UTC day plus a phase.
- PS sets: exactly 14,400 a day, the first 0-5 s into the day, then every 6 s
  (seed 000 section 3 and SAMPEX_FACTS "14,400 PS sets a day").  They are computed on
  the ground, so they exist in telemetry gaps too.  Their phase is that of the first
  RS set of the day: "the phasing was chosen so that a PS set time stamp would
  synchronize with the time stamp of the first RS set of the day"
  (:func:`ps_phase_of_day`: that whole-second stamp modulo 6 s).
- The RS accumulations start on whole UTC seconds, the first of each day
  ``rs_phase_s`` (an integer 0-5 s) into it (ASSUMED: drawn from the seed when None).
- RS sets: 6 s accumulations starting at their time stamp (seed 000 section 3).
  The stamp is "read off a spacecraft clock": whole clock seconds (the clock
  reading at the start of the accumulation, truncated to its 1 s tick), from a
  clock that drifts against UTC (about 1 s by the end of each UTC day, linear
  from 00:00 UTC, a parameter: "a drift of 1 second or occasionally more ... by
  the end of the day") and jitters: an isolated stamp is off by +-1 s so that
  successive spacings read 6, 6, 5, 7, 6 ... and shifting that one stamp by 1 s
  restores the 6 s cadence (seed 000 section 3).  The drift itself shows as a
  single 7 s (or 5 s) spacing when the clock error crosses a tick.
- RS counts: a deliberately simple model (ASSUMED, documented here): channel
  ``c`` counts Poisson(rate_c * 6 s) with
  ``rate_c = background_c + peak_c * clip((B_ref - |B|) / B_ref, 0, 1)**2``,
  ``B_ref = 0.3 G`` (the MORR low-field threshold of seed 000 section 1), so the
  rates rise where the field is weak (the South Atlantic Anomaly / inner zone).

Schedules anchored at the day start make partial days and multi-day spans
consistent with the full-day rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sampex_att_ros.core.streams.records import RsSets

from ..core.arrays import BoolArray, FloatArray
from ..core.astro.timescale import SECONDS_PER_DAY
from ..core.ground.spin import straighten_rs_stamp

__all__ = [
    "RsCountModel",
    "TelemetryParams",
    "correct_rs_jitter",
    "make_rs_sets",
    "periodic_schedule",
    "ps_phase_of_day",
    "ps_schedule",
    "rs_clock_stamps",
    "rs_clock_ticks",
    "rs_counts",
    "rs_schedule",
]


@dataclass(frozen=True)
class RsCountModel:
    """RS count rates (counts/s) per channel: background + peak in weak field (ASSUMED)."""

    background_cps: tuple[float, ...] = (5.0, 2.0, 1.0, 0.5)
    peak_cps: tuple[float, ...] = (2000.0, 500.0, 100.0, 20.0)
    b_ref_T: float = 3.0e-5

    def __post_init__(self) -> None:
        if len(self.background_cps) != len(self.peak_cps) or not self.background_cps:
            raise ValueError(
                "RsCountModel: background_cps and peak_cps must be non-empty and of equal "
                f"length, got {len(self.background_cps)} and {len(self.peak_cps)}"
            )
        if self.b_ref_T <= 0.0:
            raise ValueError(f"RsCountModel.b_ref_T: expected > 0, got {self.b_ref_T}")

    def rate_cps(self, b_mag_T: FloatArray) -> FloatArray:
        """Rates (N, C) counts/s at field magnitudes (N,) tesla."""
        b = np.asarray(b_mag_T, dtype=np.float64)
        weak = np.clip((self.b_ref_T - b) / self.b_ref_T, 0.0, 1.0) ** 2
        bg = np.asarray(self.background_cps, dtype=np.float64)
        pk = np.asarray(self.peak_cps, dtype=np.float64)
        return np.asarray(bg[None, :] + pk[None, :] * weak[:, None], dtype=np.float64)


@dataclass(frozen=True)
class TelemetryParams:
    """Telemetry cadences, phases and the RS clock (seed 000 section 3).

    playback_period_s: 5 s playback streams; playback_phase_s: offset from the day
      start (ASSUMED 0; rounded to the simulation grid by the engine).
    ps_period_s: 6 s (the PS phase follows the first RS stamp of each day).
    rs_phase_s: the first RS accumulation of each UTC day starts this many whole
      seconds into it, 0-5; None = drawn from {0, ..., 5} with the scenario seed.
    rs_period_s: 6 s accumulation.
    rs_clock_offset_s: spacecraft clock minus UTC at 00:00 UTC of each day (ASSUMED 0).
    rs_clock_drift_s_per_day: linear clock drift over each UTC day (seed 000: about 1 s
      by the end of the day).
    rs_jitter_probability: chance that an RS stamp is off by +-1 s (ASSUMED 0.01);
      jittered sets are isolated (never two in a row).
    onboard_period_s: cadence of the onboard ACS samples (ASSUMED 1 s; 0.5 s with a 0.5 s
      real-time stream, seed 002 section 4 "0.5 sec for real-time data").
    spin_as_early_probability: chance that a spin-mode AS set comes 1 s early, after which
      the 6 s cadence continues from it (seed 000 section 6: "once every six seconds
      (sometimes a bit less)"; ASSUMED 0.01).
    count_model: RS count rates.
    """

    playback_period_s: float = 5.0
    playback_phase_s: float = 0.0
    ps_period_s: float = 6.0
    rs_phase_s: int | None = None
    rs_period_s: float = 6.0
    rs_clock_offset_s: float = 0.0
    rs_clock_drift_s_per_day: float = 1.0
    rs_jitter_probability: float = 0.01
    onboard_period_s: float = 1.0
    spin_as_early_probability: float = 0.01
    count_model: RsCountModel = RsCountModel()

    def __post_init__(self) -> None:
        for name in ("playback_period_s", "ps_period_s", "rs_period_s", "onboard_period_s"):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f"TelemetryParams.{name}: expected > 0, got {value}")
        if self.rs_phase_s is not None and (
            isinstance(self.rs_phase_s, bool) or self.rs_phase_s not in range(6)
        ):
            raise ValueError(
                f"TelemetryParams.rs_phase_s: expected an integer 0-5 s, got {self.rs_phase_s!r}"
            )
        if not 0.0 <= self.spin_as_early_probability <= 0.5:
            raise ValueError(
                "TelemetryParams.spin_as_early_probability: expected in [0, 0.5], "
                f"got {self.spin_as_early_probability}"
            )
        if not 0.0 <= self.playback_phase_s < self.playback_period_s:
            raise ValueError(
                "TelemetryParams.playback_phase_s: expected in [0, playback_period_s), "
                f"got {self.playback_phase_s}"
            )
        if not 0.0 <= self.rs_jitter_probability <= 0.5:
            raise ValueError(
                "TelemetryParams.rs_jitter_probability: expected in [0, 0.5], "
                f"got {self.rs_jitter_probability}"
            )


def periodic_schedule(
    t_start_s: float, t_end_s: float, *, period_s: float, phase_s: float
) -> FloatArray:
    """Times ``floor-day(t_start) + phase + k period`` inside [t_start, t_end) (float64)."""
    if t_end_s <= t_start_s:
        return np.zeros(0, dtype=np.float64)
    anchor = np.floor(t_start_s / SECONDS_PER_DAY) * SECONDS_PER_DAY + phase_s
    k0 = int(np.ceil((t_start_s - anchor) / period_s - 1e-9))
    k1 = int(np.ceil((t_end_s - anchor) / period_s - 1e-9))
    t = anchor + np.arange(k0, k1, dtype=np.float64) * period_s
    return np.asarray(t[(t >= t_start_s) & (t < t_end_s)], dtype=np.float64)


def ps_schedule(
    t_start_s: float,
    t_end_s: float,
    *,
    phase_s: float | dict[float, float],
    period_s: float = 6.0,
) -> FloatArray:
    """PS set times in [t_start, t_end): per UTC day ``day + phase + 6 k``, k < 14,400.

    With ``phase_s`` in [0, 5] a full day holds exactly 14,400 sets, the first
    0-5 s into the day (seed 000 section 3).  ``phase_s`` may map each day start
    (UTC s) to its own phase (:func:`ps_phase_of_day`); a day it lacks takes the
    phase of the nearest listed day.
    """
    phases = phase_s if isinstance(phase_s, dict) else {0.0: float(phase_s)}
    if not phases:
        raise ValueError("ps_schedule phase_s: expected at least one phase")
    for ph in phases.values():
        if not 0.0 <= ph <= 5.0:
            raise ValueError(f"ps_schedule phase_s: expected in [0, 5], got {ph}")
    per_day = round(SECONDS_PER_DAY / period_s)
    day0 = np.floor(t_start_s / SECONDS_PER_DAY) * SECONDS_PER_DAY
    out: list[FloatArray] = []
    day = day0
    keys = sorted(phases)
    while day < t_end_s:
        ph = phases[min(keys, key=lambda k: abs(k - day))]
        t = day + ph + np.arange(per_day, dtype=np.float64) * period_s
        out.append(t[(t >= t_start_s) & (t < t_end_s)])
        day += SECONDS_PER_DAY
    if not out:
        return np.zeros(0, dtype=np.float64)
    return np.asarray(np.concatenate(out), dtype=np.float64)


def ps_phase_of_day(
    rs_stamps_s: FloatArray, day_starts_s: FloatArray, *, default_phase_s: float, period_s: float = 6.0
) -> dict[float, float]:
    """PS phase (s, 0-5) of each UTC day: its first RS stamp modulo the 6 s period.

    Seed 000 section 3: "the phasing was chosen so that a PS set time stamp would
    synchronize with the time stamp of the first RS set of the day".  ``rs_stamps_s``
    are the downlinked (whole-second) RS stamps, increasing; a day without one takes
    ``default_phase_s`` (the scheduled first stamp of the day).
    """
    stamps = np.asarray(rs_stamps_s, dtype=np.float64)
    out: dict[float, float] = {}
    for day in np.asarray(day_starts_s, dtype=np.float64):
        inside = stamps[(stamps >= day) & (stamps < day + SECONDS_PER_DAY)]
        phase = float(np.mod(inside[0] - day, period_s)) if inside.size else float(default_phase_s)
        out[float(day)] = phase
    return out


def rs_schedule(
    t_start_s: float, t_end_s: float, *, phase_s: float, period_s: float = 6.0
) -> FloatArray:
    """True (UTC) start times of the RS accumulations in [t_start, t_end - period]."""
    t = periodic_schedule(t_start_s, t_end_s, period_s=period_s, phase_s=phase_s % period_s)
    return np.asarray(t[t + period_s <= t_end_s + 1e-9], dtype=np.float64)


def rs_clock_ticks(
    t_true_s: FloatArray, *, clock_offset_s: float, drift_s_per_day: float, tick_s: float = 1.0
) -> FloatArray:
    """Whole-tick spacecraft-clock readings (N,) at the UTC times ``t_true_s`` (no jitter).

    ``floor((t + offset + drift (t - day_start) / 86400) / tick) tick`` (see
    :func:`rs_clock_stamps`).
    """
    t = np.asarray(t_true_s, dtype=np.float64)
    day = np.floor(t / SECONDS_PER_DAY) * SECONDS_PER_DAY
    clock = t + clock_offset_s + drift_s_per_day * (t - day) / SECONDS_PER_DAY
    # 1e-6 s guards stamps that sit exactly on a tick against rounding of t
    return np.asarray(np.floor(clock / tick_s + 1e-6) * tick_s, dtype=np.float64)


def rs_clock_stamps(
    t_true_s: FloatArray,
    *,
    clock_offset_s: float,
    drift_s_per_day: float,
    jitter_probability: float,
    rng: np.random.Generator,
    tick_s: float = 1.0,
) -> tuple[FloatArray, BoolArray]:
    """Spacecraft-clock stamps (N,) of RS sets starting at the UTC times ``t_true_s`` (N,).

    ``clock = t_true + offset + drift (t_true - day_start(t_true)) / 86400`` (the
    drift restarts at 00:00 UTC of each day), read as whole ticks
    ``floor(clock / tick_s) tick_s``, plus ``j`` = +-1 s on isolated sets
    (probability ``jitter_probability``; never the first or last set, never two in
    a row), else 0 (seed 000 section 3).  Returns (stamps, jitter mask).
    """
    if not tick_s > 0.0:
        raise ValueError(f"rs_clock_stamps tick_s: expected > 0, got {tick_s}")
    t = np.asarray(t_true_s, dtype=np.float64)
    n = t.shape[0]
    ticks = rs_clock_ticks(t, clock_offset_s=clock_offset_s, drift_s_per_day=drift_s_per_day, tick_s=tick_s)
    draw = rng.random(n) < jitter_probability
    signs = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    jitter = np.zeros(n, dtype=bool)
    for i in np.flatnonzero(draw):
        # isolated: not the first or last set, and neighbours clean
        if 0 < i < n - 1 and not jitter[i - 1]:
            jitter[i] = True
    stamps = ticks + np.where(jitter, signs, 0.0)
    return np.asarray(stamps, dtype=np.float64), jitter


def correct_rs_jitter(stamps_s: FloatArray, *, period_s: float = 6.0) -> FloatArray:
    """Undo isolated stamp jitter of whole-second RS stamps (seed 000 section 3), keeping the
    gradual drift: the ground correction's rule,
    :func:`sampex_att_ros.core.ground.spin.straighten_rs_stamp` (1 s ticks, spacings off by
    more than 2.5 s are data gaps and left alone), scanned in order, each stamp against its
    corrected predecessor.  A jitter that merely moves a drift tick by one set (spacings
    7, 6 instead of 6, 7) cannot be told from the drift and stays.
    """
    s = np.asarray(stamps_s, dtype=np.float64).copy()
    for i in range(1, s.shape[0] - 1):
        s[i] = straighten_rs_stamp(float(s[i - 1]), float(s[i]), float(s[i + 1]), period_s=period_s,
                                   tick_s=1.0, max_off_s=2.5)
    return s


def rs_counts(
    b_mag_mid_T: FloatArray,
    *,
    model: RsCountModel,
    period_s: float,
    rng: np.random.Generator,
) -> FloatArray:
    """Counts (N, C) accumulated over ``period_s`` with |B| (N,) at mid-accumulation."""
    lam = model.rate_cps(b_mag_mid_T) * period_s
    return np.asarray(rng.poisson(lam).astype(np.float64), dtype=np.float64)


def make_rs_sets(stamps_s: FloatArray, counts: FloatArray, *, first_sequence: int = 0) -> RsSets:
    """Assemble :class:`RsSets` (stamp = spacecraft clock) with running sequence numbers."""
    n = stamps_s.shape[0]
    return RsSets(
        t_s=np.asarray(stamps_s, dtype=np.float64),
        sequence=np.arange(first_sequence, first_sequence + n, dtype=np.int64),
        counts=np.asarray(counts, dtype=np.float64).reshape(n, -1),
    )
