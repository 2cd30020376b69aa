"""Fault injection: telemetry gaps, MF gaps, bad AS quaternions, ephemeris time offset.

- Telemetry gap (TruthEvent KIND_TELEMETRY_GAP): no set of any stream in
  [start, end) — what seed 000 sections 5-6 call a data gap (> 1100 s gives the
  spin flag 103).
- MF gap (KIND_MF_GAP): no TAM samples in [start, end) (seed 000 section 5: "a gap
  in the MF sets", flag 3).
- Bad quaternion (KIND_BAD_QUATERNION): an isolated AS quaternion whose sunline
  jumps well off body +Y (seed 000 section 3: "an isolated jump in the sunline
  direction to well off the spacecraft Y axis"): the good attitude is rotated by
  ``off_axis_deg`` about a random body axis perpendicular to +Y.
- Ephemeris offset (KIND_EPHEMERIS_OFFSET): the PS ephemeris (and the onboard
  model that uses it) is computed at ``t + offset(t)``, an in-track time offset
  growing with drag (seed 000 Appendix B):
  ``offset(t) = offset_s + rate_s_per_day tau + accel_s_per_day2 tau^2``,
  tau = days since the scenario start.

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
    "BadQuaternions",
    "EphemerisOffset",
    "Fault",
    "MfGap",
    "TelemetryGap",
    "ephemeris_offset_s",
    "gap_mask",
    "inject_bad_quaternions",
]



def _positive(name: str, value: float) -> None:
    if not value > 0.0:
        raise ValueError(f"{name}: expected > 0, got {value}")


@dataclass(frozen=True)
class TelemetryGap:
    """No telemetry at all in [start_s, start_s + duration_s) (offsets from scenario start)."""

    start_s: float
    duration_s: float

    def __post_init__(self) -> None:
        _positive("TelemetryGap.duration_s", self.duration_s)


@dataclass(frozen=True)
class MfGap:
    """No TAM (MF set) samples in [start_s, start_s + duration_s)."""

    start_s: float
    duration_s: float

    def __post_init__(self) -> None:
        _positive("MfGap.duration_s", self.duration_s)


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
    """In-track ephemeris time offset (s): offset_s + rate_s_per_day tau + accel_s_per_day2 tau^2."""

    offset_s: float = 0.0
    rate_s_per_day: float = 0.0
    accel_s_per_day2: float = 0.0


Fault = TelemetryGap | MfGap | BadQuaternions | EphemerisOffset


def ephemeris_offset_s(t_s: FloatArray, *, t_ref_s: float, fault: EphemerisOffset) -> FloatArray:
    """Offset (s) at times ``t_s`` (N,) for a scenario starting at ``t_ref_s``."""
    tau = (np.asarray(t_s, dtype=np.float64) - t_ref_s) / SECONDS_PER_DAY
    out = fault.offset_s + fault.rate_s_per_day * tau + fault.accel_s_per_day2 * tau**2
    return np.asarray(out, dtype=np.float64)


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
