"""The ``acs_triad`` node: the onboard ACS (TRIAD + coast gating) on live telemetry.

``python -m sampex_att_ros.nodes.acs_triad --ros-args --params-file config/acs_triad.yaml``

Subscribes /sampex/fss (SunSensor), /sampex/tam (MagneticField) and
/sampex/ephemeris (Ephemeris, PS sets); publishes per processed TAM sample an
/acs/status (sampex_att_msgs/AcsStatus, stamp = TAM time) and, when the AS-set
rule fires, an /acs/attitude (geometry_msgs/QuaternionStamped, frame gei,
sampex_body in gei).  All the work is done by
:class:`sampex_att_ros.core.acs.stream.AcsStream`, the object the batch path
(``sampex-att process``) runs: TAM samples wait until PS sets and FSS samples
at or after their time have arrived, and the rest is flushed when the player
says FINISHED (/replay/status) or at shutdown, so the node's output equals the
batch output message for message at any replay rate (``max_wait_s > 0`` bounds
the wait for a live graph whose FSS or ephemeris may fall silent).  /acs/status
carries the PS eclipse flag and, separately, whether the sunline was measured.

Takes part in the player's flow control as consumer ``consumer_name``; the ACS
parameters (``AcsConfig`` fields) are read at start.  /diagnostics reports
solutions, AS sets, coast time, pending samples and every rejected input.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from geometry_msgs.msg import QuaternionStamped
from sampex_att_msgs.msg import AcsStatus, Ephemeris, SunSensor
from sensor_msgs.msg import MagneticField

from ..core.acs.config import field_problem
from ..core.acs.processor import AcsConfig, AcsConfigError, AcsOutput
from ..core.acs.stream import AcsStream
from ..io import convert as cv
from ..pipeline.process import acs_status_samples
from .common import (
    AckReporter,
    Diagnostics,
    DiagReport,
    ParameterError,
    ParamSpec,
    ProjectNode,
    at_least,
    data_qos,
    non_empty,
    run_node,
)

__all__ = ["AcsTriadNode", "main"]

FSS_TOPIC = "/sampex/fss"
TAM_TOPIC = "/sampex/tam"
PS_TOPIC = "/sampex/ephemeris"
ATTITUDE_TOPIC = "/acs/attitude"
STATUS_TOPIC = "/acs/status"

_DEFAULT = AcsConfig()


def _field_check(name: str) -> Callable[[object], str | None]:
    """The range check of AcsConfig field ``name`` (finite, in range), as a ParamSpec check."""
    def check(value: object) -> str | None:
        problem = field_problem(name, value)
        return None if problem is None else f"must be {problem}"
    return check


_CONFIG_SPECS = (
    ParamSpec("coast_sunlit_deg", _DEFAULT.coast_sunlit_deg,
              "coast if the modelled sun-B angle is below this or above 180 minus it, in sunlight (deg)",
              check=_field_check("coast_sunlit_deg"), read_only=True),
    ParamSpec("coast_eclipse_deg", _DEFAULT.coast_eclipse_deg,
              "the same gate in eclipse, by the PS sets' eclipse flag (deg)",
              check=_field_check("coast_eclipse_deg"), read_only=True),
    ParamSpec("gating_enabled", _DEFAULT.gating_enabled, "false: solve TRIAD even near co-alignment",
              read_only=True),
    ParamSpec("as_threshold_deg", _DEFAULT.as_threshold_deg,
              "issue an AS set when the inertial attitude changed this much (deg, 0 < x <= 180)",
              check=_field_check("as_threshold_deg"), read_only=True),
    ParamSpec("spin_mode", _DEFAULT.spin_mode,
              "AS rule: auto (spin mode detected from the rate), spin (every spin_interval_s), "
              "nonspin (1 deg change)", check=_field_check("spin_mode"), read_only=True),
    ParamSpec("spin_rate_threshold_rps", _DEFAULT.spin_rate_threshold_rps,
              "auto spin detection: enter spin mode when the rotation rate between successive solutions "
              "is above this (rad/s)",
              check=_field_check("spin_rate_threshold_rps"), read_only=True),
    ParamSpec("spin_exit_fraction", _DEFAULT.spin_exit_fraction,
              "auto spin detection, hysteresis: leave spin mode when the rate falls below this fraction "
              "of spin_rate_threshold_rps (0 < f <= 1)", check=_field_check("spin_exit_fraction"),
              read_only=True),
    ParamSpec("spin_detect_max_gap_s", _DEFAULT.spin_detect_max_gap_s,
              "successive solutions further apart give no rate (s)",
              check=_field_check("spin_detect_max_gap_s"), read_only=True),
    ParamSpec("spin_interval_s", _DEFAULT.spin_interval_s, "AS cadence in spin mode (s)",
              check=_field_check("spin_interval_s"), read_only=True),
    ParamSpec("fss_max_age_s", _DEFAULT.fss_max_age_s,
              "an FSS sample older than this at a TAM time is no measurement (s)",
              check=_field_check("fss_max_age_s"), read_only=True),
    ParamSpec("ps_max_gap_s", _DEFAULT.ps_max_gap_s, "longest PS-set spacing interpolated across (s)",
              check=_field_check("ps_max_gap_s"), read_only=True),
    ParamSpec("sun_hold_max_s", _DEFAULT.sun_hold_max_s,
              "in eclipse (PS flag) the last measured body sunline is used at most this long (s)",
              check=_field_check("sun_hold_max_s"), read_only=True),
    ParamSpec("sun_hold_sunlit_s", _DEFAULT.sun_hold_sunlit_s,
              "in sunlight without a sun measurement the last one is used at most this long (s; 0: coast)",
              check=_field_check("sun_hold_sunlit_s"), read_only=True),
    ParamSpec("max_time_jump_s", _DEFAULT.max_time_jump_s,
              "a stamp more than this ahead of its stream is dropped unless the next one confirms it (s)",
              check=_field_check("max_time_jump_s"), read_only=True),
    ParamSpec("max_wait_s", _DEFAULT.max_wait_s,
              "live graphs: a TAM sample waits for FSS/PS data at most until the TAM stream is this far "
              "past it (s, stamp time; 0 = wait for the data or the end of the replay, the batch rule; "
              "else >= ps_max_gap_s)", check=_field_check("max_wait_s"), read_only=True),
)
SPECS = (
    *_CONFIG_SPECS,
    ParamSpec("qos_depth", 10000, "KEEP_LAST depth of the RELIABLE subscriptions and publishers",
              check=at_least(1), read_only=True),
    ParamSpec("consumer_name", "acs_triad", "name in the player's flow control (ReplayAck.consumer)",
              check=non_empty, read_only=True),
)


class AcsTriadNode(ProjectNode):
    """Converts messages to arrays, feeds :class:`AcsStream`, publishes its outputs."""

    def __init__(self) -> None:
        super().__init__("acs_triad", SPECS)
        p = self.params
        try:
            self.config = AcsConfig.from_mapping({name: p[name] for name in AcsConfig.names()},
                                                 source="acs_triad parameters")
        except AcsConfigError as exc:
            raise ParameterError(str(exc)) from None
        self.stream = AcsStream(self.config)
        depth = int(p["qos_depth"])
        self._types = cv.rclpy_types
        self.pub_att = self.create_publisher(QuaternionStamped, ATTITUDE_TOPIC, data_qos(depth))
        self.pub_status = self.create_publisher(AcsStatus, STATUS_TOPIC, data_qos(depth))
        self.published = {ATTITUDE_TOPIC: 0, STATUS_TOPIC: 0}
        self.flushed = False
        self.ack = AckReporter(self, str(p["consumer_name"]), topics=[FSS_TOPIC, PS_TOPIC, TAM_TOPIC],
                               announce=False, on_finished=self.faults.guard(self._on_finished, "finish"))
        self.create_subscription(SunSensor, FSS_TOPIC, self.faults.guard(self._on_fss, "fss"),
                                 data_qos(depth))
        self.create_subscription(MagneticField, TAM_TOPIC, self.faults.guard(self._on_tam, "tam"),
                                 data_qos(depth))
        self.create_subscription(Ephemeris, PS_TOPIC, self.faults.guard(self._on_ps, "ephemeris"),
                                 data_qos(depth))
        self.diagnostics = Diagnostics(self, self._diag)
        self.ack.announce()
        self.get_logger().info(f"acs_triad ready: {self.config}")

    # -- inputs --------------------------------------------------------------------------------
    def _on_fss(self, msg: SunSensor) -> None:
        try:
            self._publish(self.stream.add_fss(cv.fss_from_messages([msg])))
        finally:
            self.ack.received(FSS_TOPIC)

    def _on_tam(self, msg: MagneticField) -> None:
        try:
            self._publish(self.stream.add_tam(cv.tam_from_messages([msg])))
        finally:
            self.ack.received(TAM_TOPIC)

    def _on_ps(self, msg: Ephemeris) -> None:
        try:
            self._publish(self.stream.add_ps(cv.ps_from_messages([msg])))
        finally:
            self.ack.received(PS_TOPIC)

    def _on_finished(self) -> None:
        """The player is done and every message arrived: flush with the batch rule."""
        self._flush()
        self.ack.mark_finished()

    def _flush(self) -> None:
        if self.stream.pending:
            self._publish(self.stream.flush())
        self.flushed = True

    # -- outputs -------------------------------------------------------------------------------
    def _publish(self, out: AcsOutput) -> None:
        if len(out) == 0:
            return
        live = ~out.dropped
        if not live.any():
            return
        status = acs_status_samples(out)
        att = cv.as_sets_to_messages(out.as_sets(), types=self._types)
        statuses = cv.acs_status_to_messages(status, types=self._types)
        # In time order: each AS set goes out right before the status of its sample.
        k = 0
        t_att = out.as_sets().t_s
        for i, st in enumerate(statuses):
            while k < len(att) and t_att[k] <= status.t_s[i]:
                self.pub_att.publish(att[k])
                k += 1
            self.pub_status.publish(st)
        for rest in att[k:]:
            self.pub_att.publish(rest)
        self.published[ATTITUDE_TOPIC] += len(att)
        self.published[STATUS_TOPIC] += len(statuses)

    def _diag(self) -> DiagReport:
        c = self.stream.counters
        rejected = {k: v for k, v in c.items() if ("dropped" in k or "rejected" in k or "bad" in k) and v}
        values: dict[str, object] = {
            "solutions": int(c["solutions"]),
            "as_sets": int(c["as_sets"]),
            "coast_samples": int(c["coast_samples"]),
            "coast_time_s": round(float(c["coast_time_s"]), 3),
            "pending_tam": self.stream.pending,
            "published_attitude": self.published[ATTITUDE_TOPIC],
            "published_status": self.published[STATUS_TOPIC],
            "faults": self.faults.count,
        }
        values.update({k: int(v) if float(v).is_integer() else v for k, v in c.items()})
        level = Diagnostics.WARN if (rejected or self.faults.count) else Diagnostics.OK
        samples = max(1, int(c["samples"]))
        coast_pct = 100.0 * float(c["coast_samples"]) / samples
        sun_b_pct = 100.0 * float(c["coast_sun_b_samples"]) / samples
        msg = (f"{int(c['solutions'])} solutions, {int(c['as_sets'])} AS sets, "
               f"no solution {coast_pct:.1f}% ({float(c['coast_time_s']):.0f} s; "
               f"coast mode on sun-B {sun_b_pct:.1f}%)")
        if c["waiting_for_ephemeris"]:
            msg += f", waiting for ephemeris: {int(c['waiting_for_ephemeris'])}"
        if rejected:
            msg += ", rejected: " + ", ".join(f"{k}={int(v)}" for k, v in sorted(rejected.items()))
        if self.faults.count:
            msg += f", faults={self.faults.count} (last: {self.faults.last})"
        if not math.isfinite(float(c["coast_time_s"])):
            level = Diagnostics.ERROR
        return DiagReport(level, msg, values)

    def close(self, *, interrupted: bool = False) -> None:
        if not self.flushed or self.stream.pending:
            try:
                self._flush()
            except Exception as exc:  # shutting down: count it, do not crash
                self.faults.record("flush", exc)
        c = self.stream.counters
        self.get_logger().info(
            f"acs_triad done: {int(c['tam_received'])} TAM samples, {int(c['solutions'])} solutions, "
            f"{self.published[ATTITUDE_TOPIC]} AS sets published"
        )


def main(args: Sequence[str] | None = None) -> int:
    return run_node(AcsTriadNode, prog="acs_triad", args=args)


if __name__ == "__main__":
    raise SystemExit(main())
