"""The stream table: every stream of the project named once.

One :class:`StreamSpec` per stream: its name (the key used by records, estimators and
bag readers), topic, message type, record type and its two converters.  Bag writing and
reading, the player, ``process``, ``report``, ``replay`` and the nodes' subscriptions and
publishers all read it (:func:`stream`, :func:`stream_of_topic`, :func:`streams`).

Roles: ``telemetry`` (what the spacecraft sent and the ground computed: the player's
inputs), ``truth`` (simulated days only), both rows of :data:`INPUT_STREAMS` here with their
converters in :mod:`sampex_att_ros.io.convert`; and ``estimate``: the outputs of the
estimators, each row derived from the :class:`~sampex_att_ros.io.registry.OutputStream` its
registry entry declares (:mod:`sampex_att_ros.io.registry`; those joined through its
environment variable included), so an estimator's topics and message types are stated
once, in its registration.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import BagError, EstimatorLoadError
from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from ..core.streams.truth import RsTruth, SimEvent, TruthSamples
from . import cdr_columns
from . import convert as cv
from .bags import MessageTable
from .registry import ENV_VAR, Registration, convert_functions, registrations, resolve
from .timestamps import NS_PER_S, stamp_ns
from .typestore import project_typestore

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

    from ..core.streams.feed import EstimatorSpec

__all__ = [
    "ESTIMATE",
    "INPUT_STREAMS",
    "TELEMETRY",
    "TRUTH",
    "StreamSpec",
    "output_cdr",
    "output_messages",
    "publish_order",
    "stream",
    "stream_of_topic",
    "streams",
    "topic_types",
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

    @property
    def encode_columns(self) -> Callable[..., cv.Columns] | None:
        """The columnar twin of ``encode`` (record -> message columns), None if it has none."""
        return _twin(self.encode, "_to_messages", "_to_columns")

    @property
    def decode_columns(self) -> Callable[[cv.Columns], Any] | None:
        """The columnar twin of ``decode`` (message columns -> record), None if it has none."""
        return _twin(self.decode, "_from_messages", "_from_columns")

    def from_cdr(self, data: Sequence[bytes], store: Typestore | None = None,
                 deserialize: Callable[[bytes], Any] | None = None) -> Any:
        """The record of the CDR messages ``data``: the columns decoded whole
        (:func:`~sampex_att_ros.io.cdr_columns.decode`) when the stream has a columnar decoder
        and the messages share one layout; else each message deserialised (``deserialize``;
        by default ``store``'s, the project type store) and converted (:meth:`from_messages`).
        A message that does not decode raises that decoder's error."""
        store = project_typestore() if store is None else store
        from_columns = self.decode_columns
        if from_columns is not None and data:
            try:
                columns = cdr_columns.decode(store, self.msgtype, data)
            except ValueError:  # another layout in some message, or a malformed one: rosbags decides
                pass
            else:
                return from_columns(columns)
        if deserialize is None:
            msgtype = self.msgtype
            return self.from_messages([store.deserialize_cdr(d, msgtype) for d in data])
        return self.from_messages([deserialize(d) for d in data])

    def to_cdr(self, record: Any, **kwargs: Any) -> tuple[NDArray[np.int64], list[bytes]]:
        """Header stamps (ns) and CDR bytes of the messages of ``record`` (in sample order):
        its columns encoded whole (:mod:`~sampex_att_ros.io.cdr_columns`) when the stream has
        columnar converters, else each message built and serialised by rosbags."""
        store = project_typestore()
        to_columns = self.encode_columns
        if to_columns is not None:
            columns = to_columns(record, **kwargs)
            sec = np.asarray(columns["header.stamp.sec"], dtype=np.int64)
            t_ns = sec * NS_PER_S + np.asarray(columns["header.stamp.nanosec"], dtype=np.int64)
            return t_ns, cdr_columns.encode(store, self.msgtype, columns, sec.shape[0])
        msgs = self.to_messages(record, **kwargs)
        t_ns = np.fromiter((stamp_ns(m.header.stamp) for m in msgs), dtype=np.int64, count=len(msgs))
        return t_ns, [bytes(store.serialize_cdr(m, self.msgtype)) for m in msgs]


@functools.cache
def _twin(func: Callable[..., Any], suffix: str, twin_suffix: str) -> Callable[..., Any] | None:
    """``<stem><twin_suffix>`` of ``func``'s module when ``func`` is ``<stem><suffix>``, else None."""
    name = getattr(func, "__name__", "")
    module = sys.modules.get(getattr(func, "__module__", "") or "")
    if module is None or not name.endswith(suffix):
        return None
    twin = getattr(module, name[: -len(suffix)] + twin_suffix, None)
    return twin if callable(twin) else None


def _input_row(name: str, topic: str, msgtype: str, record: type, role: str, description: str) -> StreamSpec:
    """A row whose converters are io.convert's ``<name>_to_messages`` and ``<name>_from_messages``
    (:func:`~sampex_att_ros.io.registry.convert_functions`)."""
    encode, decode = (resolve(f, what=f"stream {name}") for f in convert_functions(name))
    return StreamSpec(name, topic, msgtype, record, encode, decode, role, description)


#: The telemetry and truth streams: every stream that is not an estimator's output.
INPUT_STREAMS: tuple[StreamSpec, ...] = (
    _input_row("fss", "/sampex/fss", "sampex_att_msgs/msg/SunSensor", FssSamples, TELEMETRY,
               "fine sun sensor, 5 s playback"),
    _input_row("tam", "/sampex/tam", "sensor_msgs/msg/MagneticField", TamSamples, TELEMETRY,
               "magnetometer (MF sets), T, body"),
    _input_row("wheel", "/sampex/wheel", "sensor_msgs/msg/JointState", WheelSamples, TELEMETRY,
               "momentum-wheel speed, rad/s"),
    _input_row("mta", "/sampex/mta", "geometry_msgs/msg/Vector3Stamped", MtaSamples, TELEMETRY,
               "torquer dipole, A m^2, body"),
    _input_row("ps", "/sampex/ephemeris", "sampex_att_msgs/msg/Ephemeris", PsSets, TELEMETRY,
               "PS sets: ephemeris and model, 6 s"),
    _input_row("rs", "/sampex/rs_set", "sampex_att_msgs/msg/RateSet", RsSets, TELEMETRY,
               "RS sets, spacecraft-clock stamps"),
    _input_row("as_sets", "/sampex/as_set", "geometry_msgs/msg/QuaternionStamped", AsSets, TELEMETRY,
               "recorded AS sets"),
    _input_row("truth", "/truth/state", "sampex_att_msgs/msg/TruthState", TruthSamples, TRUTH,
               "simulator truth, 5 s"),
    _input_row("events", "/truth/event", "sampex_att_msgs/msg/TruthEvent", SimEvent, TRUTH,
               "simulator events"),
    _input_row("rs_truth", "/truth/rs_set", "sampex_att_msgs/msg/TruthRsSet", RsTruth, TRUTH,
               "simulator truth of each RS set: accumulation start, clock jitter"),
)


def _estimator_rows(registry: Mapping[str, Registration]) -> tuple[StreamSpec, ...]:
    """The output streams every registry entry declares, converters and records resolved."""
    rows = []
    for name, reg in registry.items():
        wanted = reg.report_fields()
        for o in reg.outputs:
            what = f"estimator {name}: output {o.name}"
            record = resolve(o.record, what=what)
            have = {f.name for f in dataclasses.fields(record)} if dataclasses.is_dataclass(record) else set()
            missing = [a for a in wanted.get(o.name, ()) if a not in have]
            if missing:
                raise EstimatorLoadError(f"{what}: its record {o.record} has no field {', '.join(missing)} "
                                         "(named in the registration's report needs)")
            rows.append(StreamSpec(o.name, o.topic, o.msgtype, record, resolve(o.encode, what=what),
                                   resolve(o.decode, what=what), ESTIMATE, o.description))
    return tuple(rows)


@dataclass(frozen=True)
class _Table:
    streams: tuple[StreamSpec, ...]
    by_name: dict[str, StreamSpec]
    by_topic: dict[str, StreamSpec]


@functools.cache
def _table(extra: str) -> _Table:
    """The stream table for the registry with :data:`ENV_VAR` = ``extra`` (built once per value)."""
    rows = (*INPUT_STREAMS, *_estimator_rows(registrations()))
    by_name: dict[str, StreamSpec] = {}
    by_topic: dict[str, StreamSpec] = {}
    for s in rows:
        if s.name in by_name or s.topic in by_topic:
            other = by_name.get(s.name) or by_topic[s.topic]
            raise EstimatorLoadError(f"stream {s.name} ({s.topic}): its name or topic is taken by stream "
                                     f"{other.name} ({other.topic})")
        by_name[s.name], by_topic[s.topic] = s, s
    return _Table(rows, by_name, by_topic)


def _current() -> _Table:
    return _table(os.environ.get(ENV_VAR, ""))


def streams() -> tuple[StreamSpec, ...]:
    """Every stream: :data:`INPUT_STREAMS`, then each registered estimator's outputs in registry order."""
    return _current().streams


def topic_types() -> dict[str, str]:
    """Topic -> message type of every stream."""
    return {s.topic: s.msgtype for s in _current().streams}


_INPUT_BY_NAME = {s.name: s for s in INPUT_STREAMS}
_INPUT_BY_TOPIC = {s.topic: s for s in INPUT_STREAMS}


def stream(name: str) -> StreamSpec:
    """The stream called ``name`` (KeyError naming the known ones).  An input stream is found
    without loading the registry."""
    found = _INPUT_BY_NAME.get(name)
    if found is not None:
        return found
    by_name = _current().by_name
    try:
        return by_name[name]
    except KeyError:
        raise KeyError(f"stream {name!r}: not in the stream table (known: {', '.join(by_name)})") from None


def stream_of_topic(topic: str, *, source: object = None) -> StreamSpec:
    """The stream on ``topic``; BagError naming ``source`` (a file) and the topic otherwise."""
    found = _INPUT_BY_TOPIC.get(topic)
    if found is not None:
        return found
    by_topic = _current().by_topic
    try:
        return by_topic[topic]
    except KeyError:
        where = f"bag {source}: " if source is not None else ""
        raise BagError(f"{where}topic {topic}: not a stream of this project "
                       f"(known: {', '.join(by_topic)})") from None


def output_messages(
    spec: EstimatorSpec, outputs: Mapping[str, Any], *, types: cv.TypeResolver | None = None
) -> Iterator[tuple[str, str, int, Any]]:
    """``(topic, msgtype, t_ns, message)`` of an estimator's outputs, in publish order
    (:func:`publish_order`).  The node publishes in this order and ``process`` writes it
    (:func:`output_cdr`), so both give the same per-topic sequences."""
    runs: list[tuple[StreamSpec, list[Any]]] = []
    for name in spec.outputs:
        record = outputs.get(name)
        if record is not None and len(record) > 0:
            runs.append((stream(name), stream(name).to_messages(record, types=types)))
    stamps = [np.fromiter((stamp_ns(m.header.stamp) for m in msgs), dtype=np.int64, count=len(msgs))
              for _, msgs in runs]
    run, sample = publish_order(stamps)
    for k, i in zip(run.tolist(), sample.tolist(), strict=True):
        s, msgs = runs[k]
        yield s.topic, s.msgtype, int(stamps[k][i]), msgs[i]


def output_cdr(spec: EstimatorSpec, outputs: Mapping[str, Any]) -> MessageTable:
    """The messages of :func:`output_messages` serialised (bag time = header stamp), in its
    order, encoded whole where the streams have columnar converters (:meth:`StreamSpec.to_cdr`)."""
    names: list[str] = []
    stamps: list[NDArray[np.int64]] = []
    data: list[bytes] = []
    for name in spec.outputs:
        record = outputs.get(name)
        if record is not None and len(record) > 0:
            t_ns, encoded = stream(name).to_cdr(record)
            names.append(stream(name).topic)
            stamps.append(t_ns)
            data += encoded
    run, sample = publish_order(stamps)
    start = np.cumsum([0] + [len(t) for t in stamps])[:-1].astype(np.int64)
    at = start[run] + sample
    t_all = np.concatenate(stamps) if stamps else np.zeros(0, dtype=np.int64)
    return MessageTable(tuple(names), run, t_all[at], [data[i] for i in at.tolist()])


def publish_order(stamps: Sequence[NDArray[np.int64]]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(output, sample)`` indices of the messages of an estimator's outputs (``stamps[k]``:
    header stamps, ns, of output k's messages, in ``spec.outputs`` order) in publish order:
    time order of the stamps; equal stamps in output order (the ACS's AS set before the status
    of its sample), then sample order."""
    if not stamps:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    t_ns = np.concatenate(stamps)
    run = np.concatenate([np.full(len(t), k, dtype=np.int64) for k, t in enumerate(stamps)])
    sample = np.concatenate([np.arange(len(t), dtype=np.int64) for t in stamps])
    order = np.lexsort((sample, run, t_ns))
    return run[order], sample[order]
