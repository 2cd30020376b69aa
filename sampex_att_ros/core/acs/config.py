"""Parameters of the onboard ACS and the AcsStatus reason numbers.

:class:`AcsConfig` is shared by the batch path (``sampex-att process``), the
``acs_triad`` node (its ROS parameters have the same names) and the
simulator's onboard run (scenario section ``acs``).  Every field is
type-checked and range-checked on construction; errors name the field, the
expected and the actual value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from sampex_att_ros.core.config_fields import Config, duration, param
from sampex_att_ros.core.errors import AcsConfigError, ConfigError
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


@dataclass(frozen=True)
class AcsConfig(Config):
    """Parameters of the onboard ACS (degrees only in ``*_deg`` fields, else SI).

    Each field's description, unit and range are declared with it (:func:`param`);
    the ``acs_triad`` node's parameters, their checks and config/acs_triad.yaml are
    derived from them.  Notes beyond the one-line descriptions:

    - ``spin_exit_fraction``: 1 means no hysteresis; rates in between keep the state;
      rates from solutions near the coast gate (:data:`SPIN_RATE_MARGIN_DEG`) are ignored.
    - ``sun_hold_max_s``: 3600 s is longer than any eclipse of a 500-700 km orbit (<= ~36 min).
    - ``max_time_jump_s`` (:mod:`~sampex_att_ros.core.streams.stamps`; default 30 s: above
      the nominal 1-6 s cadences, below ``ps_max_gap_s``).  Trade-off: a glitch of less than
      it is accepted and costs the samples of at most that long; a real gap longer than it
      costs one sample of latency, its first sample waiting for the second.
    - ``max_wait_s``: 0 (default) waits for the data or the end of the replay, which makes
      the node's output equal the batch output whatever the order in which DDS delivers
      the topics; else it must be >= ``ps_max_gap_s``.
    """

    error: ClassVar[type[ConfigError]] = AcsConfigError
    label: ClassVar[str] = "ACS"

    coast_sunlit_deg: float = param(
        5.0, unit="deg", lo=0.0, hi=90.0,
        description="coast if the modelled sun-B angle is below this or above 180 minus it, in sunlight "
                    "(seed 000 section 4)")
    coast_eclipse_deg: float = param(
        40.0, unit="deg", lo=0.0, hi=90.0,
        description="the same gate in eclipse, by the PS sets' eclipse flag (seed 000 section 4)")
    gating_enabled: bool = param(True, description="false: solve TRIAD even near co-alignment (for study)")
    as_threshold_deg: float = param(
        1.0, unit="deg", lo=0.0, lo_open=True, hi=180.0,
        description="issue an AS set when the inertial attitude changed this much (seed 000 section 3)")
    spin_mode: str = param(
        "auto", choices=SPIN_MODES,
        description="AS rule: auto (spin mode detected from the rate), spin (every spin_interval_s), "
                    "nonspin (1 deg change)")
    spin_rate_threshold_rps: float = param(
        0.035, unit="rad/s", lo=0.0, lo_open=True,
        description="auto spin detection: enter spin mode when the rotation rate between successive "
                    "solutions is above this (1 rpm = 0.105 rad/s; one turn per orbit ~ 0.001 rad/s)")
    spin_exit_fraction: float = param(
        0.5, lo=0.0, lo_open=True, hi=1.0,
        description="auto spin detection, hysteresis: leave spin mode when the rate falls below this "
                    "fraction of spin_rate_threshold_rps")
    spin_detect_max_gap_s: float = duration(
        30.0, description="successive solutions further apart give no rate")
    spin_interval_s: float = duration(6.0, description="AS cadence in spin mode (seed 000 section 6)")
    fss_max_age_s: float = duration(
        6.0, description="an FSS sample older than this at a TAM time is no measurement")
    ps_max_gap_s: float = duration(
        DEFAULT_PS_MAX_GAP_S, description="longest PS-set spacing interpolated across")
    sun_hold_max_s: float = duration(
        3600.0, description="in eclipse (PS flag) the last measured body sunline is used at most this long "
        "(seed 000 sections 2 and 4)")
    sun_hold_sunlit_s: float = duration(
        0.0, zero=True, description="in sunlight without a sun measurement the last one is used at most "
        "this long (0: coast, reason NO_SUN)")
    max_time_jump_s: float = duration(
        DEFAULT_MAX_TIME_JUMP_S, description="a stamp more than this ahead of its stream is dropped unless "
        "the next one confirms it")
    max_wait_s: float = duration(
        0.0, zero=True, description="live graphs: a TAM sample waits for FSS/PS data at most until the TAM "
        "stream is this far past it (stamp time; 0 = wait for the data or the end of the replay, the batch "
        "rule; else >= ps_max_gap_s)")

    def validate(self) -> None:
        if self.max_wait_s != 0.0 and self.max_wait_s < self.ps_max_gap_s:
            raise AcsConfigError(
                f"AcsConfig.max_wait_s: expected 0 or >= ps_max_gap_s ({self.ps_max_gap_s:g} s) so that a "
                f"bracketing PS set always arrives in time, got {self.max_wait_s!r}"
            )
