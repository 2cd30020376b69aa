"""Fault injection: telemetry gaps, MF gaps, bad AS quaternions, ephemeris time offset.

- Telemetry gap (TruthEvent KIND_TELEMETRY_GAP): no downlinked set of any stream
  in [start, end) — what seed 000 sections 5-6 call a data gap.  The PS sets stay:
  the ground computes them, "always exactly 14,400 PS sets per day" (section 3).
- AS gap (KIND_AS_GAP): no AS sets in [start, end) while every other stream is
  present (an AS-only dropout: > 1800 s on a non-spin day with MF sets present gives
  flag 2, > 1100 s on a spin day with PS and RS sets gives flag 103, section 5-6).
- MF gap (KIND_MF_GAP): no TAM samples in [start, end) (seed 000 section 5: "a gap
  in the MF sets", flag 3).  ``in_coast = k`` places it ``start_s`` after the start
  of the k-th onboard coast period of the span (MF gaps matter in coast, where the
  ground recomputes the attitude from the MF sets).
- Early spin AS sets (KIND_AS_EARLY, :func:`advance_spin_as_sets`): in spin the ACS
  issued AS sets "once every six seconds (sometimes a bit less)" (section 6).
- Bad quaternion (KIND_BAD_QUATERNION): an isolated AS quaternion whose sunline
  jumps well off body +Y (seed 000 section 3: "an isolated jump in the sunline
  direction to well off the spacecraft Y axis"): the good attitude is rotated by
  ``off_axis_deg`` about a random body axis perpendicular to +Y.
- Ephemeris offset (KIND_EPHEMERIS_OFFSET): the onboard propagator under-models the
  drag (seed 000 Appendix B), so the real craft, lower and faster, runs ahead of it
  in-track and the onboard/PS ephemeris LAGS: at time t it gives the true position of
  ``t - offset(t)`` (offset > 0), ``r_ps(t) = r(t - offset(t))``, and the onboard model
  field is evaluated there.  The declared time law over the span is the polynomial
  ``offset(t) = offset_s + rate_s_per_day tau + accel_s_per_day2 tau^2``, tau = days
  since the scenario start (Appendix B fitted one offset per day and tried "a variable
  offset, changing linearly from the start of the day to the end"); the truth event
  carries it in fields (value, value_end, model coefficients per second).

Fault times in scenario files are offsets (s) from the scenario start; the
engine converts them to absolute ``t_s``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.streams.records import AsSets

from ..core.arrays import BoolArray, FloatArray
from ..core.astro.timescale import SECONDS_PER_DAY

__all__ = [
    "AsGap",
    "BadQuaternions",
    "EphemerisOffset",
    "Fault",
    "Gap",
    "MfGap",
    "TelemetryGap",
    "advance_spin_as_sets",
    "ephemeris_offset_model",
    "ephemeris_offset_s",
    "gap_mask",
    "inject_bad_quaternions",
]


def _positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise ValueError(f"{name}: expected > 0, got {value}")


@dataclass(frozen=True)
class Gap:
    """A gap in [start_s, start_s + duration_s) (s, offsets from the scenario start); its
    subclass names what is missing."""

    start_s: float
    duration_s: float

    def __post_init__(self) -> None:
        _positive(f"{type(self).__name__}.duration_s", self.duration_s)


@dataclass(frozen=True)
class TelemetryGap(Gap):
    """No telemetry at all in [start_s, start_s + duration_s) (offsets from scenario start)."""


@dataclass(frozen=True)
class AsGap(Gap):
    """No AS sets in [start_s, start_s + duration_s); the other streams are kept."""


@dataclass(frozen=True)
class MfGap(Gap):
    """No TAM (MF set) samples in [start_s, start_s + duration_s).

    in_coast: -1 = ``start_s`` is an offset from the scenario start; k >= 0 = an offset
    from the start of the k-th onboard coast period of the span (no gap if it has fewer).
    """

    in_coast: int = -1

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.in_coast < -1:
            raise ValueError(f"MfGap.in_coast: expected -1 or a coast index >= 0, got {self.in_coast}")


@dataclass(frozen=True)
class BadQuaternions:
    """``count`` isolated bad AS quaternions at random AS sets in [start_s, start_s + duration_s)
    (duration None = to the end), or at the AS sets nearest the given ``at_s`` offsets.

    off_axis_deg: how far the bad attitude puts the sunline off body +Y (ASSUMED 30 deg).
    """

    count: int = 0
    at_s: tuple[float, ...] = ()
    off_axis_deg: float = 30.0
    start_s: float = 0.0
    duration_s: float | None = None

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ValueError(f"BadQuaternions.count: expected >= 0, got {self.count}")
        if not 5.0 <= self.off_axis_deg <= 180.0:
            raise ValueError(
                f"BadQuaternions.off_axis_deg: expected in [5, 180], got {self.off_axis_deg}"
            )


@dataclass(frozen=True)
class EphemerisOffset:
    """In-track lag (s) of the onboard ephemeris behind the craft (module docstring).

    offset(t) = offset_s + rate_s_per_day tau + accel_s_per_day2 tau^2, tau = days since
    the scenario start; positive = the onboard/PS position is where the craft was
    ``offset`` seconds earlier (drag under-modelled, seed 000 Appendix B).
    """

    offset_s: float = 0.0
    rate_s_per_day: float = 0.0
    accel_s_per_day2: float = 0.0


Fault = TelemetryGap | AsGap | MfGap | BadQuaternions | EphemerisOffset


def ephemeris_offset_s(t_s: FloatArray, *, t_ref_s: float, fault: EphemerisOffset) -> FloatArray:
    """Lag offset(t) (s) at times ``t_s`` (N,) for a scenario starting at ``t_ref_s``."""
    tau = (np.asarray(t_s, dtype=np.float64) - t_ref_s) / SECONDS_PER_DAY
    out = fault.offset_s + fault.rate_s_per_day * tau + fault.accel_s_per_day2 * tau**2
    return np.asarray(out, dtype=np.float64)


def ephemeris_offset_model(fault: EphemerisOffset) -> tuple[float, float, float]:
    """The time law in seconds: (c0 s, c1 s/s, c2 s/s^2) with offset = c0 + c1 dt + c2 dt^2."""
    return (
        float(fault.offset_s),
        float(fault.rate_s_per_day / SECONDS_PER_DAY),
        float(fault.accel_s_per_day2 / SECONDS_PER_DAY**2),
    )


def advance_spin_as_sets(
    t_s: FloatArray,
    emit: BoolArray,
    spin: BoolArray,
    valid: BoolArray,
    *,
    probability: float,
    rng: np.random.Generator,
    period_s: float = 6.0,
    advance_s: float = 1.0,
) -> tuple[BoolArray, FloatArray]:
    """Re-time spin-mode AS emissions: some come ``advance_s`` early (seed 000 section 6).

    ``t_s`` (N,) onboard sample times, ``emit`` (N,) the ACS emissions, ``spin`` (N,) the
    spin AS rule in force, ``valid`` (N,) an attitude solution exists.  Each spin
    emission that follows another one by ``period_s`` is, with ``probability``, issued
    ``advance_s`` earlier, and the rest of that regular 6 s run moves with it (the
    cadence continues from the early set), so the early set is less than 6 s after its
    predecessor and no gap longer than 6 s appears.  A run is moved only if every moved
    emission lands on a sample with a solution.  Returns (new emit mask, times of the
    early sets).
    """
    t = np.asarray(t_s, dtype=np.float64)
    out = np.asarray(emit, dtype=bool).copy()
    if t.size < 3 or probability <= 0.0:
        return out, np.zeros(0, dtype=np.float64)
    dt = float(np.median(np.diff(t)))
    shift = round(advance_s / dt)
    early: list[float] = []
    idx = np.flatnonzero(out & spin)
    k = 1
    while k < idx.size:
        i = int(idx[k])
        regular = abs(t[i] - t[idx[k - 1]] - period_s) < 1e-6
        if not regular or rng.random() >= probability:
            k += 1
            continue
        j = k
        while j + 1 < idx.size and abs(t[idx[j + 1]] - t[idx[j]] - period_s) < 1e-6:
            j += 1
        run = idx[k : j + 1]
        target = run - shift
        if not (np.all(target >= 0) and np.all(valid[target]) and np.all(spin[target])):
            k += 1
            continue
        out[run] = False
        out[target] = True
        early.append(float(t[target[0]]))
        idx = np.flatnonzero(out & spin)
        k = int(np.searchsorted(idx, target[0], side="right"))  # the next set may come early too
    return out, np.asarray(early, dtype=np.float64)


def gap_mask(t_s: FloatArray, intervals: list[tuple[float, float]]) -> BoolArray:
    """True where ``t_s`` (N,) falls in any absolute interval [start, end)."""
    t = np.asarray(t_s, dtype=np.float64)
    inside = np.zeros(t.shape[0], dtype=bool)
    for start, end in intervals:
        inside |= (t >= start) & (t < end)
    return inside


def inject_bad_quaternions(
    as_sets: AsSets,
    *,
    fault: BadQuaternions,
    t_ref_s: float,
    rng: np.random.Generator,
) -> tuple[AsSets, FloatArray]:
    """Replace isolated AS quaternions by bad ones; returns (new sets, times of the bad ones).

    Chosen sets are never the first or last and never adjacent to one another,
    so each bad quaternion is isolated between good neighbours.
    """
    n = len(as_sets)
    if n < 3:
        return as_sets, np.zeros(0, dtype=np.float64)
    t = as_sets.t_s
    candidates = np.arange(1, n - 1)
    chosen: list[int] = []
    if fault.at_s:
        for off in fault.at_s:
            chosen.append(int(candidates[np.argmin(np.abs(t[candidates] - (t_ref_s + off)))]))
    if fault.count > 0:
        start = t_ref_s + fault.start_s
        end = np.inf if fault.duration_s is None else start + fault.duration_s
        pool = candidates[(t[candidates] >= start) & (t[candidates] < end)]
        order = rng.permutation(pool)
        for i in order:
            if len([c for c in chosen if abs(c - int(i)) <= 1]) == 0:
                chosen.append(int(i))
            if len(chosen) >= fault.count + len(fault.at_s):
                break
    idx = np.array(sorted(set(chosen)), dtype=np.int64)
    if idx.size == 0:
        return as_sets, np.zeros(0, dtype=np.float64)
    phi = rng.uniform(0.0, 2.0 * np.pi, idx.size)
    axes = np.stack([np.cos(phi), np.zeros_like(phi), np.sin(phi)], axis=1)
    kick = Rotation.from_rotvec(axes * np.deg2rad(fault.off_axis_deg))
    q = as_sets.q_gei_body.copy()
    # v_gei = R(q) R(kick) v_body: the body frame is rotated by kick, so the body
    # sunline A s moves off +Y by off_axis_deg.
    q[idx] = (Rotation.from_quat(q[idx]) * kick).as_quat()
    return AsSets(t_s=t.copy(), q_gei_body=q), np.asarray(t[idx], dtype=np.float64)
