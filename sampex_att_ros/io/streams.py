"""The stream table: every stream of the project named once.

One :class:`StreamSpec` per stream: its name (the key used by records, estimators and
bag readers), topic, message type, record type and the two converters of
:mod:`sampex_att_ros.io.convert`.  Bag writing and reading, the player, ``process``,
``report``, ``replay`` and the nodes' subscriptions and publishers all read it.

Roles: ``telemetry`` (what the spacecraft sent and the ground computed: the player's
inputs), ``truth`` (simulated days only), ``estimate`` (estimator outputs).  A new
stream is one row here plus its converters and record type.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..core.acs.records import AcsStatusSamples
from ..core.ground.records import GroundAttitude
from ..core.rtsf.records import RtsfOdometry, RtsfStateSamples
from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from ..core.streams.truth import RsTruth, SimEvent, TruthSamples
from . import convert as cv
from .errors import BagError
from .timestamps import stamp_ns

if TYPE_CHECKING:
    from ..core.streams.feed import EstimatorSpec

__all__ = [
    "ESTIMATE",
    "STREAMS",
    "TELEMETRY",
    "TOPIC_TYPES",
    "TRUTH",
    "StreamSpec",
    "output_messages",
    "stream",
    "stream_of_topic",
]

TELEMETRY = "telemetry"
TRUTH = "truth"
ESTIMATE = "estimate"


@dataclass(frozen=True)
class StreamSpec:
    """One stream: ``name``, ``topic`` (absolute, as in bags), ``msgtype``, ``record`` type,
    converters, ``role``; ``events`` for /truth/event, whose record is a tuple of SimEvent."""

    name: str
    topic: str
    msgtype: str
    record: type
    encode: Callable[..., list[Any]]
    decode: Callable[[Sequence[Any]], Any]
    role: str
    description: str

    def to_messages(self, record: Any, *, types: cv.TypeResolver | None = None, **kwargs: Any) -> list[Any]:
        """One message per sample of ``record`` (classes from ``types``: rosbags by default)."""
        return self.encode(record, cv.MessageBuilder(self.msgtype, types), **kwargs)

    def from_messages(self, msgs: Sequence[Any]) -> Any:
        """The record of ``msgs`` (rosbags or rclpy messages)."""
        return self.decode(msgs)


STREAMS: tuple[StreamSpec, ...] = (
    StreamSpec("fss", "/sampex/fss", "sampex_att_msgs/msg/SunSensor", FssSamples,
               cv.fss_to_messages, cv.fss_from_messages, TELEMETRY, "fine sun sensor, 5 s playback"),
    StreamSpec("tam", "/sampex/tam", "sensor_msgs/msg/MagneticField", TamSamples,
               cv.tam_to_messages, cv.tam_from_messages, TELEMETRY, "magnetometer (MF sets), T, body"),
    StreamSpec("wheel", "/sampex/wheel", "sensor_msgs/msg/JointState", WheelSamples,
               cv.wheel_to_messages, cv.wheel_from_messages, TELEMETRY, "momentum-wheel speed, rad/s"),
    StreamSpec("mta", "/sampex/mta", "geometry_msgs/msg/Vector3Stamped", MtaSamples,
               cv.mta_to_messages, cv.mta_from_messages, TELEMETRY, "torquer dipole, A m^2, body"),
    StreamSpec("ps", "/sampex/ephemeris", "sampex_att_msgs/msg/Ephemeris", PsSets,
               cv.ps_to_messages, cv.ps_from_messages, TELEMETRY, "PS sets: ephemeris and model, 6 s"),
    StreamSpec("rs", "/sampex/rs_set", "sampex_att_msgs/msg/RateSet", RsSets,
               cv.rs_to_messages, cv.rs_from_messages, TELEMETRY, "RS sets, spacecraft-clock stamps"),
    StreamSpec("as_sets", "/sampex/as_set", "geometry_msgs/msg/QuaternionStamped", AsSets,
               cv.as_sets_to_messages, cv.as_sets_from_messages, TELEMETRY, "recorded AS sets"),
    StreamSpec("truth", "/truth/state", "sampex_att_msgs/msg/TruthState", TruthSamples,
               cv.truth_to_messages, cv.truth_from_messages, TRUTH, "simulator truth, 5 s"),
    StreamSpec("events", "/truth/event", "sampex_att_msgs/msg/TruthEvent", SimEvent,
               cv.events_to_messages, cv.events_from_messages, TRUTH, "simulator events"),
    StreamSpec("rs_truth", "/truth/rs_set", "sampex_att_msgs/msg/TruthRsSet", RsTruth,
               cv.rs_truth_to_messages, cv.rs_truth_from_messages, TRUTH,
               "simulator truth of each RS set: accumulation start, clock jitter"),
    StreamSpec("acs_attitude", "/acs/attitude", "geometry_msgs/msg/QuaternionStamped", AsSets,
               cv.as_sets_to_messages, cv.as_sets_from_messages, ESTIMATE, "regenerated AS sets"),
    StreamSpec("acs_status", "/acs/status", "sampex_att_msgs/msg/AcsStatus", AcsStatusSamples,
               cv.acs_status_to_messages, cv.acs_status_from_messages, ESTIMATE, "onboard-ACS status"),
    StreamSpec("rtsf_odometry", "/rtsf/odometry", "nav_msgs/msg/Odometry", RtsfOdometry,
               cv.rtsf_odometry_to_messages, cv.rtsf_odometry_from_messages, ESTIMATE,
               "RTSF attitude and rate with covariances from P"),
    StreamSpec("rtsf_state", "/rtsf/state", "sampex_att_msgs/msg/RtsfState", RtsfStateSamples,
               cv.rtsf_state_to_messages, cv.rtsf_state_from_messages, ESTIMATE,
               "RTSF rate corrections, P diagonal, sun angle, NIS, mode"),
    StreamSpec("ground_attitude", "/ground/attitude", "sampex_att_msgs/msg/CorrectedAttitude", GroundAttitude,
               cv.ground_to_messages, cv.ground_from_messages, ESTIMATE,
               "Data Center ground correction: flagged attitude, pitch, zenith, azimuth"),
)

_BY_NAME = {s.name: s for s in STREAMS}
_BY_TOPIC = {s.topic: s for s in STREAMS}

#: Topic -> message type of every stream.
TOPIC_TYPES: dict[str, str] = {s.topic: s.msgtype for s in STREAMS}


def stream(name: str) -> StreamSpec:
    """The stream called ``name`` (KeyError naming the known ones)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"stream {name!r}: not in the stream table (known: {', '.join(_BY_NAME)})") from None


def stream_of_topic(topic: str, *, source: object = None) -> StreamSpec:
    """The stream on ``topic``; BagError naming ``source`` (a file) and the topic otherwise."""
    try:
        return _BY_TOPIC[topic]
    except KeyError:
        where = f"bag {source}: " if source is not None else ""
        raise BagError(f"{where}topic {topic}: not a stream of this project "
                       f"(known: {', '.join(_BY_TOPIC)})") from None


def output_messages(
    spec: EstimatorSpec, outputs: Mapping[str, Any], *, types: cv.TypeResolver | None = None
) -> Iterator[tuple[str, str, int, Any]]:
    """``(topic, msgtype, t_ns, message)`` of an estimator's outputs, in publish order.

    Time order of the stamps; equal stamps in the order of ``spec.outputs`` (the ACS's
    AS set before the status of its sample), then sample order.  The node publishes in
    this order and ``process`` writes it, so both give the same per-topic sequences.
    """
    items: list[tuple[int, int, int, StreamSpec, Any]] = []
    for rank, name in enumerate(spec.outputs):
        record = outputs.get(name)
        if record is None or len(record) == 0:
            continue
        s = stream(name)
        for i, msg in enumerate(s.to_messages(record, types=types)):
            items.append((stamp_ns(msg.header.stamp), rank, i, s, msg))
    items.sort(key=lambda it: (it[0], it[1], it[2]))
    for t_ns, _, _, s, msg in items:
        yield s.topic, s.msgtype, t_ns, msg
