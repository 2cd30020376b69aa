"""Telemetry streams <-> rosbag2 bags (mcap or sqlite3), and streams read from any source.

:func:`write_telemetry_bag` writes every present stream of a
:class:`~sampex_att_ros.io.telemetry_streams.TelemetryStreams` on its topic of the
DESIGN section 4 table (see :mod:`sampex_att_ros.io.convert`), in time order, with
bag time = header stamp; :func:`read_telemetry_bag` is its exact inverse: float64
values come back bit-exactly, times exactly for ``t_s`` after mid-1970 (stamps are
rounded to the nearest ns; float64 ``t_s`` of 2026 resolves ~0.24 us).

:func:`read_streams` and :func:`read_telemetry` read an opened
:class:`~sampex_att_ros.io.sources.Source` (a bag or an MDF directory), so a caller
that needs the source's topics as well opens it once.

A stream that is None is not written (no topic) and reads back as None; an
empty stream is written as a topic without messages and reads back empty.
Messages with NaN fields are written as they are (the estimators flag them).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.errors import BagError
from .bags import BagMessage, MessageTable, open_bag_writer
from .sources import Source, open_source
from .streams import StreamSpec, stream
from .telemetry_streams import STREAM_TOPICS, TelemetryStreams, iter_stream_messages

__all__ = [
    "SourceCopy",
    "read_bag_metadata",
    "read_streams",
    "read_telemetry",
    "read_telemetry_bag",
    "write_telemetry_bag",
]


def read_bag_metadata(path: Path | str) -> dict[str, str]:
    """The custom_data strings of the bag or MDF directory at ``path`` (e.g. the sim's assumed
    truth JSON)."""
    with open_source(path) as src:
        return src.custom_data


def write_telemetry_bag(
    path: Path | str,
    streams: TelemetryStreams,
    *,
    storage: str = "mcap",
    tam_noise_T: float | None = None,
) -> dict[str, int]:
    """Write ``streams`` to a new bag at ``path``; returns the message count per topic.

    ``tam_noise_T`` (1-sigma, T) fills the MagneticField covariance diagonal; None
    leaves it all zeros (unknown). Refuses an existing ``path`` (BagError naming it).
    """
    path = Path(path)
    if path.exists() or path.is_symlink():
        raise BagError(f"bag {path}: already exists, not overwriting")
    present = streams.present()
    with open_bag_writer(path, storage=storage) as bag:
        for name in present:
            bag.add_topic(stream(name).topic, stream(name).msgtype)
        for key, value in streams.metadata.items():
            bag.set_custom_data(key, value)
        rows = list(iter_stream_messages(streams, tam_noise_T=tam_noise_T))
        bag.write_table(MessageTable.of([r[0] for r in rows], [r[2] for r in rows], [r[3] for r in rows]))
        return {t: info.count for t, info in bag.topics.items()}


@dataclass
class SourceCopy:
    """What :func:`read_streams` saw of a source besides the streams (``copy=``): the type of
    every topic (empty ones too) and every message (a
    :class:`~sampex_att_ros.io.bags.MessageTable`, time order), so a copy of the source needs
    no second read (an MDF directory is parsed whole on every open)."""

    types: dict[str, str] = field(default_factory=dict)
    table: MessageTable = field(default_factory=lambda: MessageTable.of([], [], []))


def read_streams(source: Source, names: Iterable[str], *, copy: SourceCopy | None = None) -> dict[str, Any]:
    """The records of streams ``names`` (stream-table names) in the opened ``source``.

    A stream the source lacks is absent from the result; a topic of the wrong type, or
    messages that do not convert, raise BagError naming the file and the topic.  ``copy``,
    when given, is filled with every topic and message of the source (:class:`SourceCopy`).
    """
    path = source.path
    specs = [stream(n) for n in names]
    wanted = {s.topic: s for s in specs}
    topics = source.topics
    for topic, info in topics.items():
        spec = wanted.get(topic)
        if spec is not None and info.msgtype != spec.msgtype:
            raise BagError(f"bag {path}: topic {topic} has type {info.msgtype}, expected {spec.msgtype}")
    present = [t for t in topics if t in wanted]
    if copy is not None:
        copy.types.update({t: info.msgtype for t, info in topics.items()})
        copy.table = table = source.table()
    else:
        table = source.table(present) if present else MessageTable.of([], [], [])
    out: dict[str, Any] = {}
    for topic in present:
        data = table.of_topic(topic)
        spec = wanted[topic]
        try:
            out[spec.name] = _record(source, spec, data)
        except ValueError as exc:
            raise BagError(f"bag {path}: topic {topic}: {exc}") from exc
    return out


def _record(source: Source, spec: StreamSpec, data: list[bytes]) -> Any:
    """The record of the CDR messages ``data`` of ``spec``'s topic (:meth:`StreamSpec.from_cdr`;
    a message that does not decode is deserialised by the source, whose errors name the file
    and the topic)."""
    return spec.from_cdr(data, source.typestore_of(spec.topic),
                         lambda d: source.deserialize(BagMessage(spec.topic, spec.msgtype, 0, d)))


def _telemetry_names(path: Path | str, topics: Iterable[str] | None) -> list[str]:
    """The TelemetryStreams fields of ``topics`` (None: all); BagError naming unknown topics."""
    wanted = set(STREAM_TOPICS.values()) if topics is None else set(topics)
    unknown = sorted(wanted - set(STREAM_TOPICS.values()))
    if unknown:
        raise BagError(
            f"bag {path}: cannot read topics {', '.join(unknown)} as telemetry "
            f"(known: {', '.join(STREAM_TOPICS.values())})"
        )
    return [n for n, t in STREAM_TOPICS.items() if t in wanted]


def read_telemetry(source: Source, *, topics: Iterable[str] | None = None) -> TelemetryStreams:
    """The streams of the opened ``source`` (bag or MDF directory) with its metadata.

    ``topics`` limits reading to those topics of
    :data:`~sampex_att_ros.io.telemetry_streams.STREAM_TOPICS` (others None); a topic the
    source lacks gives None (events: ()). Other topics are ignored.  Events come back in
    bag-time (= start-time) order.
    """
    values = read_streams(source, _telemetry_names(source.path, topics))
    values.setdefault("events", ())
    values["metadata"] = source.custom_data
    return TelemetryStreams(**values)


def read_telemetry_bag(path: Path | str, *, topics: Iterable[str] | None = None) -> TelemetryStreams:
    """The streams of the bag or MDF directory at ``path`` (inverse of :func:`write_telemetry_bag`):
    :func:`read_telemetry` of the source opened once (``topics`` checked before it is opened)."""
    _telemetry_names(path, topics)
    with open_source(path) as src:
        return read_telemetry(src, topics=topics)
