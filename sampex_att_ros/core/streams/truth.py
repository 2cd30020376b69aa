"""Simulator truth records: the /truth/state samples and the /truth/event events.

These are part of the data contract (read from any simulated bag without loading the
simulator): :class:`TruthSamples` (truth at the 5 s playback times) and
:class:`SimEvent` (an injected fault, a pointing-mode segment, an onboard-ACS coast
period or an eclipse; ``kind`` is a sampex_att_msgs/TruthEvent KIND_* number).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, cast

from ..arrays import BoolArray, FloatArray, IntArray
from .records import Shapes, _Stream

__all__ = [
    "KIND_AS_EARLY",
    "KIND_AS_GAP",
    "KIND_BAD_QUATERNION",
    "KIND_COAST",
    "KIND_ECLIPSE",
    "KIND_EPHEMERIS_OFFSET",
    "KIND_FLAG_LABEL",
    "KIND_MF_GAP",
    "KIND_MODE_CHANGE",
    "KIND_SPIN_TRANSITION",
    "KIND_TELEMETRY_GAP",
    "RsTruth",
    "SimEvent",
    "TruthSamples",
]


# sampex_att_msgs/TruthEvent KIND_*
KIND_TELEMETRY_GAP = 0
KIND_MF_GAP = 1
KIND_BAD_QUATERNION = 2
KIND_EPHEMERIS_OFFSET = 3
KIND_MODE_CHANGE = 4
KIND_COAST = 5
KIND_ECLIPSE = 6
KIND_AS_GAP = 7
KIND_SPIN_TRANSITION = 8
KIND_AS_EARLY = 9
KIND_FLAG_LABEL = 10


@dataclass(frozen=True)
class SimEvent:
    """A truth event (/truth/event): kind = TruthEvent KIND_*, times UTC s, values SI.

    value / value_end: the kind's value at start / end (NaN if unused); model: its
    declared time law, polynomial coefficients in (t - start_s) s, lowest order first
    (KIND_EPHEMERIS_OFFSET: s, s/s, s/s^2); empty if none.
    """

    kind: int
    start_s: float
    end_s: float
    value: float
    detail: str
    value_end: float = float("nan")
    model: tuple[float, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class RsTruth(_Stream):
    """Truth of every RS set (/truth/rs_set, seed 000 section 3), first axis N.

    t_s: the set's spacecraft-clock stamp (as in RsSets); sequence: its sequence
    number; accumulation_start_s: the true UTC start of its 6 s accumulation; jitter_s:
    the isolated +-1 s stamp jitter (int, 0 = none).
    """

    t_s: FloatArray
    sequence: IntArray
    accumulation_start_s: FloatArray
    jitter_s: IntArray

    def select(self, mask: BoolArray) -> RsTruth:
        """The sets where ``mask`` (N,) is true."""
        return cast(RsTruth, super().select(mask))


@dataclass(frozen=True)
class TruthSamples(_Stream):
    """Truth at the 5 s cadence (/truth/state); all arrays have first axis N.

    q_gei_body (N, 4) xyzw; omega_body_rps (N, 3) body rate w.r.t. GEI; wheel_speed_rps
    (N,); mode (N,) PointingMode; in_eclipse (N,) (illumination < 1); illumination (N,);
    acs_coast (N,) the simulated spacecraft's own onboard ACS state (coast: no TRIAD
    update, seed 000 section 4) at the latest onboard sample, i.e. what that ACS decided,
    not an independent truth (for independent conditions use ``sun_b_angle_rad`` and
    ``in_eclipse``); sun_b_angle_rad (N,) between true sun and true field; b_true_gei_T
    (N, 3) IGRF of date.
    """

    t_s: FloatArray
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    wheel_speed_rps: FloatArray
    mode: IntArray
    in_eclipse: BoolArray
    illumination: FloatArray
    acs_coast: BoolArray
    sun_b_angle_rad: FloatArray
    b_true_gei_T: FloatArray

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,), "omega_body_rps": (3,), "b_true_gei_T": (3,)}
