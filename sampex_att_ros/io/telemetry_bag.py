"""Telemetry streams <-> rosbag2 bags (mcap or sqlite3).

:func:`write_telemetry_bag` writes every present stream of a
:class:`TelemetryStreams` on its topic of the DESIGN section 4 table (see
:mod:`sampex_att_ros.io.convert`), in time order, with bag time = header
stamp; :func:`read_telemetry_bag` is its exact inverse: float64 values come
back bit-exactly, times exactly for ``t_s`` after mid-1970 (stamps are rounded
to the nearest ns; float64 ``t_s`` of 2026 resolves ~0.24 us).

A stream that is None is not written (no topic) and reads back as None; an
empty stream is written as a topic without messages and reads back empty.
Messages with NaN fields are written as they are (the estimators flag them).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from ..core.streams.truth import RsTruth, SimEvent, TruthSamples
from .bags import open_bag_writer
from .errors import BagError
from .streams import StreamSpec, stream
from .timestamps import stamp_ns
from .typestore import project_typestore

__all__ = [
    "STREAM_TOPICS",
    "SourceCopy",
    "TelemetryStreams",
    "iter_stream_messages",
    "read_bag_metadata",
    "read_streams",
    "read_telemetry_bag",
    "write_telemetry_bag",
]

#: The streams a :class:`TelemetryStreams` holds (its field names), in tie-break order.
TELEMETRY_FIELDS = ("fss", "tam", "wheel", "mta", "ps", "rs", "as_sets", "truth", "rs_truth", "events")

#: TelemetryStreams field -> topic (from the stream table).
STREAM_TOPICS: dict[str, str] = {name: stream(name).topic for name in TELEMETRY_FIELDS}


@dataclass(frozen=True)
class TelemetryStreams:
    """All streams of one telemetry span; a stream is None when absent.

    ``truth`` (/truth/state), ``rs_truth`` (/truth/rs_set) and ``events`` (/truth/event,
    a tuple of SimEvent) exist only for simulated days.  ``metadata``: bag custom_data
    strings (a simulated bag carries its spacecraft constants under
    sim.assumed_truth.ASSUMED_TRUTH_KEY; an MDF directory in its METADATA.json).
    """

    fss: FssSamples | None = None
    tam: TamSamples | None = None
    wheel: WheelSamples | None = None
    mta: MtaSamples | None = None
    ps: PsSets | None = None
    rs: RsSets | None = None
    as_sets: AsSets | None = None
    truth: TruthSamples | None = None
    rs_truth: RsTruth | None = None
    events: tuple[SimEvent, ...] = field(default_factory=tuple)
    metadata: dict[str, str] = field(default_factory=dict)

    @classmethod
    def from_sim_day(cls, day: Any) -> TelemetryStreams:
        """The streams of a sim ``SimDay`` (telemetry, AS sets, truth and events)."""
        return cls(
            fss=day.fss,
            tam=day.tam,
            wheel=day.wheel,
            mta=day.mta,
            ps=day.ps,
            rs=day.rs,
            as_sets=day.as_sets,
            truth=day.truth,
            rs_truth=getattr(day, "rs_truth", None),
            events=tuple(day.events),
            metadata=_sim_metadata(day),
        )

    def present(self) -> dict[str, Any]:
        """Field -> stream of the streams that are present (events only when non-empty)."""
        out = {}
        for name in STREAM_TOPICS:
            value = getattr(self, name)
            if name == "events":
                if value:
                    out[name] = value
            elif value is not None:
                out[name] = value
        return out


def _sim_metadata(day: Any) -> dict[str, str]:
    """The bag metadata of a sim day: its assumed-truth spacecraft constants (JSON)."""
    import json

    record = getattr(day, "assumed_truth", None)
    if not record:
        return {}
    return {"sampex_att_ros.assumed_truth": json.dumps(record, sort_keys=True)}


def read_bag_metadata(path: Path | str) -> dict[str, str]:
    """The custom_data strings of the bag or MDF directory at ``path`` (e.g. the sim's assumed
    truth JSON)."""
    from .sources import open_source  # sources -> mdf -> this module: import at call time

    with open_source(path) as src:
        return src.custom_data


def iter_stream_messages(
    streams: TelemetryStreams, *, tam_noise_T: float | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, msgtype, t_ns, cdr_bytes) of every message of ``streams`` in time order.

    Ties keep the order of :data:`STREAM_TOPICS`, then sample order. Bag time =
    header stamp (for /truth/event: the event start).
    """
    store = project_typestore()
    items: list[tuple[int, int, int, str, bytes]] = []
    specs: dict[str, StreamSpec] = {}
    for rank, (name, record) in enumerate(streams.present().items()):
        spec = specs[STREAM_TOPICS[name]] = stream(name)
        kwargs: dict[str, Any] = {"noise_sigma_T": tam_noise_T} if name == "tam" else {}
        for i, msg in enumerate(spec.to_messages(record, **kwargs)):
            items.append(
                (stamp_ns(msg.header.stamp), rank, i, spec.topic,
                 bytes(store.serialize_cdr(msg, spec.msgtype)))
            )
    items.sort(key=lambda it: (it[0], it[1], it[2]))
    for t_ns, _, _, topic, data in items:
        yield topic, specs[topic].msgtype, t_ns, data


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
        for topic, _, t_ns, data in iter_stream_messages(streams, tam_noise_T=tam_noise_T):
            bag.write(topic, t_ns, data)
        return {t: info.count for t, info in bag.topics.items()}


@dataclass
class SourceCopy:
    """What :func:`read_streams` saw of a source besides the streams (``copy=``): the type of
    every topic (empty ones too) and ``(t_ns, topic, CDR bytes)`` of every message in time
    order, so a copy of the source needs no second read (an MDF directory is parsed whole
    on every open)."""

    types: dict[str, str] = field(default_factory=dict)
    messages: list[tuple[int, str, bytes]] = field(default_factory=list)


def read_streams(path: Path | str, names: Iterable[str], *, copy: SourceCopy | None = None) -> dict[str, Any]:
    """The records of streams ``names`` (stream-table names) in the bag or MDF directory at ``path``.

    A stream the source lacks is absent from the result; a topic of the wrong type, or
    messages that do not convert, raise BagError naming the file and the topic.  ``copy``,
    when given, is filled with every topic and message of the source (:class:`SourceCopy`).
    """
    from .sources import open_source  # sources -> mdf -> this module: import at call time

    specs = [stream(n) for n in names]
    wanted = {s.topic: s for s in specs}
    with open_source(path) as src:
        for topic, info in src.topics.items():
            spec = wanted.get(topic)
            if spec is not None and info.msgtype != spec.msgtype:
                raise BagError(f"bag {path}: topic {topic} has type {info.msgtype}, expected {spec.msgtype}")
        present = [t for t in src.topics if t in wanted]
        msgs: dict[str, list[Any]] = {t: [] for t in present}
        if copy is not None:
            copy.types.update({t: info.msgtype for t, info in src.topics.items()})
            for m in src.messages():
                copy.messages.append((m.t_ns, m.topic, m.data))
                if m.topic in msgs:
                    msgs[m.topic].append(src.deserialize(m))
        elif present:
            for m in src.messages(topics=present):
                msgs[m.topic].append(src.deserialize(m))
    out: dict[str, Any] = {}
    for topic, lst in msgs.items():
        spec = wanted[topic]
        try:
            out[spec.name] = spec.from_messages(lst)
        except ValueError as exc:
            raise BagError(f"bag {path}: topic {topic}: {exc}") from exc
    return out


def read_telemetry_bag(path: Path | str, *, topics: Iterable[str] | None = None) -> TelemetryStreams:
    """The streams of the bag or MDF directory at ``path`` (inverse of :func:`write_telemetry_bag`).

    ``topics`` limits reading to those topics of :data:`STREAM_TOPICS` (others None);
    a topic the source lacks gives None (events: ()). Other topics are ignored.
    Events come back in bag-time (= start-time) order.
    """
    wanted = set(STREAM_TOPICS.values()) if topics is None else set(topics)
    unknown = sorted(wanted - set(STREAM_TOPICS.values()))
    if unknown:
        raise BagError(
            f"bag {path}: cannot read topics {', '.join(unknown)} as telemetry "
            f"(known: {', '.join(STREAM_TOPICS.values())})"
        )
    names = [n for n, t in STREAM_TOPICS.items() if t in wanted]
    values = read_streams(path, names)
    values.setdefault("events", ())
    values["metadata"] = read_bag_metadata(path)
    return TelemetryStreams(**values)
