"""Parameters of the onboard ACS and the AcsStatus reason numbers.

:class:`AcsConfig` is shared by the batch path (``sampex-att process``), the
``acs_triad`` node (its ROS parameters have the same names) and the
simulator's onboard run (scenario section ``acs``).  Every field is
type-checked and range-checked on construction; errors name the field, the
expected and the actual value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from sampex_att_ros.core.errors import CoreError
from sampex_att_ros.core.streams.ps_interp import DEFAULT_PS_MAX_GAP_S
from sampex_att_ros.core.streams.stamps import DEFAULT_MAX_TIME_JUMP_S

__all__ = [
    "REASON_BAD_INPUT",
    "REASON_NONE",
    "REASON_NO_EPHEMERIS",
    "REASON_NO_SUN",
    "REASON_SUN_B_ECLIPSE",
    "REASON_SUN_B_SUNLIT",
    "SPIN_MODES",
    "SPIN_RATE_MARGIN_DEG",
    "AcsConfig",
    "AcsConfigError",
    "field_problem",
]


# sampex_att_msgs/AcsStatus REASON_* numbers.
REASON_NONE = 0            #: attitude updated
REASON_SUN_B_SUNLIT = 1    #: coast: sun-B < coast_sunlit_deg or > 180 - it, in sunlight
REASON_SUN_B_ECLIPSE = 2   #: coast: sun-B < coast_eclipse_deg or > 180 - it, in eclipse
REASON_NO_SUN = 3          #: coast: no usable body sunline (sunlight: none measured; eclipse: none held)
REASON_BAD_INPUT = 4       #: coast: NaN/zero field or model vector, degenerate measured pair, bad stamp
REASON_NO_EPHEMERIS = 5    #: coast: no PS sets around this time (not yet, in a gap, or after the last)

#: Values of ``AcsConfig.spin_mode``: detect from the rate, force the spin-mode AS
#: rule, or force the non-spin rule (words, not on/off: YAML reads those as booleans).
SPIN_MODES = ("auto", "spin", "nonspin")

#: Spin detection in "auto" ignores rates from solutions whose modelled sun-B angle is
#: within this of the sunlit coast gate (below coast_sunlit_deg + it or above 180 minus
#: that): near co-alignment TRIAD noise grows like 1/sin(sun-B) and would fake a rate.
SPIN_RATE_MARGIN_DEG = 10.0

_TYPES: dict[str, tuple[type, ...]] = {"float": (int, float), "bool": (bool,), "str": (str,)}


class AcsConfigError(CoreError):
    """An ACS parameter has the wrong type or is out of range; the message names it."""


@dataclass(frozen=True)
class AcsConfig:
    """Parameters of the onboard ACS (degrees only in ``*_deg`` fields, else SI).

    - ``coast_sunlit_deg`` / ``coast_eclipse_deg``: coast if the modelled sun-B
      angle is below it or above 180 minus it, in sunlight / in eclipse (the PS
      sets' eclipse flag; seed 000 section 4: 5 and 40 deg).
    - ``gating_enabled``: False solves TRIAD even near co-alignment (for study).
    - ``as_threshold_deg``: AS set when the attitude changed this much (seed 000 s3).
    - ``spin_mode``: "auto" (detect from the rate), "spin" or "nonspin".
    - ``spin_rate_threshold_rps``: rotation rate (rad/s) between successive
      solutions above which "auto" enters spin mode (1 rpm = 0.105 rad/s; one
      rotation per orbit ~ 0.001 rad/s).
    - ``spin_exit_fraction``: hysteresis: "auto" leaves spin mode only when the
      rate falls below this fraction of ``spin_rate_threshold_rps`` (0 < f <= 1;
      1: no hysteresis); rates in between keep the state.  Rates from solutions
      near the coast gate (:data:`SPIN_RATE_MARGIN_DEG`) are ignored.
    - ``spin_detect_max_gap_s``: successive solutions further apart give no rate.
    - ``spin_interval_s``: AS cadence in spin mode (seed 000 s6).
    - ``fss_max_age_s``: an FSS sample older than this at a TAM time is not a
      measurement (pairing, :mod:`.acs_stream`).
    - ``ps_max_gap_s``: longest PS spacing interpolated across.
    - ``sun_hold_max_s``: in eclipse (PS flag) the last measured body sunline is
      used (seed 000 sections 2 and 4) at most this long after it was measured;
      3600 s is longer than any eclipse of a 500-700 km orbit (<= ~36 min).
    - ``sun_hold_sunlit_s``: in sunlight without a sun measurement the last
      measured sunline is used at most this long (default 0: coast, NO_SUN).
    - ``max_time_jump_s``: a stamp more than this ahead of its stream's latest
      accepted one is dropped unless the stream's next stamp confirms it
      (:mod:`.stamps`; default 30 s: above the nominal 1-6 s cadences, below
      ``ps_max_gap_s``.  Trade-off: a glitch of less than it is accepted and
      costs the samples of at most that long; a real gap longer than it costs
      one sample of latency, its first sample waiting for the second).
    - ``max_wait_s``: streaming, for live graphs: a TAM sample waits for FSS and PS
      data at or after its time at most until the TAM stream has advanced this
      far beyond it (stamp time); 0 (default) waits for the data or the end of the
      replay, which makes the node's output equal the batch output whatever the
      order in which DDS delivers the topics; else >= ``ps_max_gap_s``.
    """

    coast_sunlit_deg: float = 5.0
    coast_eclipse_deg: float = 40.0
    gating_enabled: bool = True
    as_threshold_deg: float = 1.0
    spin_mode: str = "auto"
    spin_rate_threshold_rps: float = 0.035
    spin_exit_fraction: float = 0.5
    spin_detect_max_gap_s: float = 30.0
    spin_interval_s: float = 6.0
    fss_max_age_s: float = 6.0
    ps_max_gap_s: float = DEFAULT_PS_MAX_GAP_S
    sun_hold_max_s: float = 3600.0
    sun_hold_sunlit_s: float = 0.0
    max_time_jump_s: float = DEFAULT_MAX_TIME_JUMP_S
    max_wait_s: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value: Any = getattr(self, f.name)
            kinds = _TYPES[str(f.type)]
            if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
                raise AcsConfigError(
                    f"AcsConfig.{f.name}: expected {'a number' if f.type == 'float' else f.type}, "
                    f"got {value!r} ({type(value).__name__})"
                    + (" (YAML reads unquoted on/off/yes/no as booleans; use auto, spin or nonspin)"
                       if f.name == "spin_mode" and isinstance(value, bool) else "")
                )
            if f.type == "float":
                object.__setattr__(self, f.name, float(getattr(self, f.name)))
        for f in fields(self):
            problem = field_problem(f.name, getattr(self, f.name))
            if problem is not None:
                raise AcsConfigError(f"AcsConfig.{f.name}: expected {problem}, got {getattr(self, f.name)!r}")
        if self.max_wait_s != 0.0 and self.max_wait_s < self.ps_max_gap_s:
            raise AcsConfigError(
                f"AcsConfig.max_wait_s: expected 0 or >= ps_max_gap_s ({self.ps_max_gap_s:g} s) so that a "
                f"bracketing PS set always arrives in time, got {self.max_wait_s!r}"
            )

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The field names, in order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], *, source: str = "AcsConfig") -> AcsConfig:
        """Config from a mapping of field names (e.g. ROS parameters).

        Unknown keys raise :class:`AcsConfigError` naming them and ``source``;
        so do wrong types and out-of-range values (naming the field).
        """
        names = cls.names()
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise AcsConfigError(
                f"{source}: unknown ACS parameter(s) {', '.join(map(str, unknown))} "
                f"(known: {', '.join(names)})"
            )
        try:
            return cls(**dict(values))
        except AcsConfigError as exc:
            if source == "AcsConfig":
                raise
            raise AcsConfigError(f"{source}: {exc}") from None


# Range of every field: (low, high, low included); None: not a float field.
_RANGES: dict[str, tuple[float, float, bool]] = {
    "coast_sunlit_deg": (0.0, 90.0, True),
    "coast_eclipse_deg": (0.0, 90.0, True),
    "as_threshold_deg": (0.0, 180.0, False),
    "spin_rate_threshold_rps": (0.0, math.inf, False),
    "spin_exit_fraction": (0.0, 1.0, False),
    "spin_detect_max_gap_s": (0.0, math.inf, False),
    "spin_interval_s": (0.0, math.inf, False),
    "fss_max_age_s": (0.0, math.inf, False),
    "ps_max_gap_s": (0.0, math.inf, False),
    "sun_hold_max_s": (0.0, math.inf, False),
    "sun_hold_sunlit_s": (0.0, math.inf, True),
    "max_time_jump_s": (0.0, math.inf, False),
    "max_wait_s": (0.0, math.inf, True),
}


def field_problem(name: str, value: Any) -> str | None:
    """None if ``value`` is in range for :class:`AcsConfig` field ``name``, else what is expected.

    Float fields must be finite and within their range (e.g. ``as_threshold_deg``
    in (0, 180]); ``spin_mode`` one of :data:`SPIN_MODES`.  Types are checked by
    :class:`AcsConfig` itself; the ``acs_triad`` node uses this for its
    parameter checks, so both accept the same values.
    """
    if name == "spin_mode":
        return None if value in SPIN_MODES else f"one of {', '.join(SPIN_MODES)}"
    rng = _RANGES.get(name)
    if rng is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    lo, hi, lo_in = rng
    ok = math.isfinite(value) and (value >= lo if lo_in else value > lo) and value <= hi
    if ok:
        return None
    low = f"{'>=' if lo_in else '>'} {lo:g}"
    return f"a finite number {low}" + (f" and <= {hi:g}" if math.isfinite(hi) else "")
