"""Truth records of a simulated day: the 5 s truth samples and the truth events.

- :class:`TruthSamples`: the /truth/state stream (truth at the playback times).
- :class:`SimEvent`: one /truth/event (sampex_att_msgs/TruthEvent): an injected
  fault (telemetry gap, AS-only gap, MF gap, bad AS quaternion, early spin AS set,
  ephemeris offset with its declared time law), a pointing mode segment, a Table A1
  spin transition, an onboard-ACS coast period (seed 000 section 4) or an eclipse.

The record types live in :mod:`sampex_att_ros.core.streams.truth` (the data
contract); the builders here turn the engine's arrays into those records, and the
engine (sim.engine.simulate) calls them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sampex_att_ros.core.acs.config import (
    REASON_BAD_INPUT,
    REASON_NO_EPHEMERIS,
    REASON_NO_SUN,
    REASON_SUN_B_ECLIPSE,
    REASON_SUN_B_SUNLIT,
)
from sampex_att_ros.core.acs.processor import AcsOutput

from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.streams.truth import (
    KIND_AS_EARLY,
    KIND_AS_GAP,
    KIND_BAD_QUATERNION,
    KIND_COAST,
    KIND_ECLIPSE,
    KIND_EPHEMERIS_OFFSET,
    KIND_MF_GAP,
    KIND_MODE_CHANGE,
    KIND_TELEMETRY_GAP,
    SimEvent,
    TruthSamples,
)
from .faults import (
    AsGap,
    BadQuaternions,
    EphemerisOffset,
    Fault,
    Gap,
    MfGap,
    TelemetryGap,
    ephemeris_offset_model,
    ephemeris_offset_s,
)
from .scenarios import MODE_NAMES
from .true_motion import Environment, TruthTrajectory

__all__ = [
    "FaultIntervals",
    "as_early_events",
    "bad_quaternion_events",
    "coast_events",
    "coast_runs",
    "eclipse_events",
    "fault_intervals",
    "mode_events",
    "truth_samples",
]


def _runs(mask: BoolArray) -> list[tuple[int, int]]:
    """Index ranges [i0, i1) of consecutive True values."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def _angle(a: FloatArray, b: FloatArray) -> FloatArray:
    an = a / np.linalg.norm(a, axis=1, keepdims=True)
    bn = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.asarray(np.arccos(np.clip(np.sum(an * bn, axis=1), -1.0, 1.0)), dtype=np.float64)


def truth_samples(
    t_pb: FloatArray, i_pb: IntArray, env: Environment, truth: TruthTrajectory, acs: AcsOutput
) -> TruthSamples:
    """Truth at the playback times ``t_pb`` (grid indices ``i_pb``); ``acs_coast`` = the
    simulated ACS's own coast state at the latest onboard sample (not independent truth)."""
    j = np.searchsorted(acs.t_s, t_pb + 1e-6, side="right") - 1
    coast = np.where(j >= 0, acs.coast[np.clip(j, 0, None)], False)
    return TruthSamples(
        t_s=t_pb.copy(),
        q_gei_body=truth.q_gei_body[i_pb].copy(),
        omega_body_rps=truth.omega_body_rps[i_pb].copy(),
        wheel_speed_rps=truth.wheel_speed_rps[i_pb].copy(),
        mode=np.asarray(truth.mode[i_pb], dtype=np.int64),
        in_eclipse=env.illumination[i_pb] < 1.0,
        illumination=env.illumination[i_pb].copy(),
        acs_coast=np.asarray(coast, dtype=bool),
        sun_b_angle_rad=_angle(env.sun_gei[i_pb], env.b_gei_T[i_pb]),
        b_true_gei_T=env.b_gei_T[i_pb].copy(),
    )


@dataclass(frozen=True)
class FaultIntervals:
    """Absolute [start, end) intervals of the gap faults of a span, and their events."""

    telemetry: list[tuple[float, float]]
    as_only: list[tuple[float, float]]
    mf: list[tuple[float, float]]
    events: list[SimEvent]


def fault_intervals(
    faults: tuple[Fault, ...],
    *,
    t0: float,
    t1: float,
    coast_runs: list[tuple[float, float]] | None = None,
) -> FaultIntervals:
    """Absolute telemetry-gap, AS-gap and MF-gap intervals [start, end) and their events.

    Also the ephemeris-offset event (one per fault, spanning the span, with its time
    law in fields: value at start, value_end, model coefficients per second).  Offsets
    in the scenario are from its start ``t0`` (an MF gap with ``in_coast = k`` from the
    start of ``coast_runs[k]``); ``t1`` is the end of the span: gaps starting at or
    after it (a shortened run) are left out.
    """
    events: list[SimEvent] = []
    tm: list[tuple[float, float]] = []
    as_only: list[tuple[float, float]] = []
    mf: list[tuple[float, float]] = []
    runs = coast_runs or []
    for f in faults:
        if isinstance(f, Gap):
            base = t0
            if isinstance(f, MfGap) and f.in_coast >= 0:
                if f.in_coast >= len(runs):
                    continue
                base = runs[f.in_coast][0]
            a, b = base + f.start_s, base + f.start_s + f.duration_s
            if a >= t1:
                continue
            if isinstance(f, TelemetryGap):
                kind, label, target = KIND_TELEMETRY_GAP, "telemetry gap (PS sets kept)", tm
            elif isinstance(f, AsGap):
                kind, label, target = KIND_AS_GAP, "AS-only gap", as_only
            else:
                kind, label, target = KIND_MF_GAP, "MF gap", mf
            target.append((a, b))
            events.append(SimEvent(kind, a, b, f.duration_s, f"{label} of {f.duration_s:g} s"))
        elif isinstance(f, EphemerisOffset):
            off = ephemeris_offset_s(np.array([t0, t1]), t_ref_s=t0, fault=f)
            events.append(
                SimEvent(
                    KIND_EPHEMERIS_OFFSET,
                    t0,
                    t1,
                    float(off[0]),
                    "onboard/PS ephemeris lags the craft in-track, r_ps(t) = r(t - offset(t)); "
                    "value/value_end = offset (s) at start/end, model = its polynomial in "
                    "t - start (seed 000 Appendix B)",
                    value_end=float(off[1]),
                    model=ephemeris_offset_model(f),
                )
            )
    return FaultIntervals(tm, as_only, mf, events)


def as_early_events(times_s: FloatArray, advance_s: float) -> list[SimEvent]:
    """One KIND_AS_EARLY event per spin-mode AS set issued early (value = advance, s)."""
    return _instant_events(KIND_AS_EARLY, times_s, float(advance_s),
                           f"spin-mode AS set {advance_s:g} s early (seed 000 section 6)")


def _instant_events(kind: int, times_s: FloatArray, value: float, text: str) -> list[SimEvent]:
    """One ``kind`` event of no duration at each of ``times_s`` (UTC s), with ``value`` and ``text``."""
    return [SimEvent(kind, float(t), float(t), value, text) for t in times_s]


def coast_runs(acs: AcsOutput, period_s: float) -> list[tuple[float, float]]:
    """[start, end) UTC s of every onboard-ACS coast run (gated on the sun-B angle)."""
    out = []
    for a, b in _runs(acs.coast_sun_b):
        end = float(acs.t_s[b]) if b < acs.t_s.shape[0] else float(acs.t_s[b - 1] + period_s)
        out.append((float(acs.t_s[a]), end))
    return out


def bad_quaternion_events(fault: BadQuaternions, times_s: FloatArray) -> list[SimEvent]:
    """One KIND_BAD_QUATERNION event per injected bad AS quaternion (value = off-axis, rad)."""
    return _instant_events(KIND_BAD_QUATERNION, times_s, float(np.deg2rad(fault.off_axis_deg)),
                           f"bad AS quaternion, sunline {fault.off_axis_deg:g} deg off body +Y")


def mode_events(truth: TruthTrajectory, t_grid: FloatArray) -> list[SimEvent]:
    """One KIND_MODE_CHANGE event per run of the truth mode label (value = mode)."""
    mode = np.asarray(truth.mode)
    change = np.flatnonzero(np.diff(mode) != 0) + 1
    starts = [0, *change.tolist()]
    out = []
    for k, i in enumerate(starts):
        end = float(t_grid[starts[k + 1]]) if k + 1 < len(starts) else float(t_grid[-1])
        m = int(mode[i])
        out.append(
            SimEvent(KIND_MODE_CHANGE, float(t_grid[i]), end, float(m), f"mode {MODE_NAMES[m]}")
        )
    return out


_REASONS = {
    REASON_SUN_B_SUNLIT: "sun-B angle (sunlit)",
    REASON_SUN_B_ECLIPSE: "sun-B angle (eclipse)",
    REASON_NO_SUN: "no sun",
    REASON_BAD_INPUT: "bad input",
    REASON_NO_EPHEMERIS: "no ephemeris",
}


def coast_events(acs: AcsOutput, period_s: float) -> list[SimEvent]:
    """One KIND_COAST event per onboard-ACS coast run (value = its minimum sun-B angle)."""
    out = []
    for a, b in _runs(acs.coast):
        end = float(acs.t_s[b]) if b < acs.t_s.shape[0] else float(acs.t_s[b - 1] + period_s)
        reason = int(acs.reason[a])
        angles = acs.sun_b_angle_rad[a:b]
        value = float(np.nanmin(angles)) if np.any(np.isfinite(angles)) else float("nan")
        out.append(
            SimEvent(
                KIND_COAST,
                float(acs.t_s[a]),
                end,
                value,
                f"onboard ACS coast: {_REASONS.get(reason, 'reason ' + str(reason))}",
            )
        )
    return out


def eclipse_events(env: Environment, dt: float) -> list[SimEvent]:
    """One KIND_ECLIPSE event per run of illumination < 1 (value = minimum illumination)."""
    out = []
    t = env.t_s
    for a, b in _runs(env.illumination < 1.0):
        end = float(t[b]) if b < t.shape[0] else float(t[b - 1] + dt)
        out.append(
            SimEvent(
                KIND_ECLIPSE,
                float(t[a]),
                end,
                float(np.min(env.illumination[a:b])),
                "eclipse (umbra or penumbra); value = minimum illumination",
            )
        )
    return out
