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

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from . import convert as cv
from .bags import open_bag_reader, open_bag_writer
from .errors import BagError
from .typestore import project_typestore

__all__ = [
    "STREAM_TOPICS",
    "TelemetryStreams",
    "iter_stream_messages",
    "read_bag_metadata",
    "read_telemetry_bag",
    "write_telemetry_bag",
]

#: TelemetryStreams field -> topic (the events of ``events`` go on /truth/event).
STREAM_TOPICS: dict[str, str] = {
    "fss": "/sampex/fss",
    "tam": "/sampex/tam",
    "wheel": "/sampex/wheel",
    "mta": "/sampex/mta",
    "ps": "/sampex/ephemeris",
    "rs": "/sampex/rs_set",
    "as_sets": "/sampex/as_set",
    "truth": "/truth/state",
    "rs_truth": "/truth/rs_set",
    "events": "/truth/event",
}

_TO_MESSAGES: dict[str, Callable[..., list[Any]]] = {
    "fss": cv.fss_to_messages,
    "tam": cv.tam_to_messages,
    "wheel": cv.wheel_to_messages,
    "mta": cv.mta_to_messages,
    "ps": cv.ps_to_messages,
    "rs": cv.rs_to_messages,
    "as_sets": cv.as_sets_to_messages,
    "truth": cv.truth_to_messages,
    "rs_truth": cv.rs_truth_to_messages,
    "events": cv.events_to_messages,
}

_FROM_MESSAGES: dict[str, Callable[[Sequence[Any]], Any]] = {
    "fss": cv.fss_from_messages,
    "tam": cv.tam_from_messages,
    "wheel": cv.wheel_from_messages,
    "mta": cv.mta_from_messages,
    "ps": cv.ps_from_messages,
    "rs": cv.rs_from_messages,
    "as_sets": cv.as_sets_from_messages,
    "truth": cv.truth_from_messages,
    "rs_truth": cv.rs_truth_from_messages,
    "events": cv.events_from_messages,
}


@dataclass(frozen=True)
class TelemetryStreams:
    """All streams of one telemetry span; a stream is None when absent.

    ``truth`` is a sim ``TruthSamples`` (/truth/state), ``rs_truth`` an ``RsTruth``
    (/truth/rs_set) and ``events`` a tuple of sim ``SimEvent`` (/truth/event); they
    exist only for simulated days.  ``metadata``: bag custom_data strings (a simulated
    bag carries its spacecraft constants under sim.assumed_truth.ASSUMED_TRUTH_KEY).
    """

    fss: FssSamples | None = None
    tam: TamSamples | None = None
    wheel: WheelSamples | None = None
    mta: MtaSamples | None = None
    ps: PsSets | None = None
    rs: RsSets | None = None
    as_sets: AsSets | None = None
    truth: Any | None = None
    rs_truth: Any | None = None
    events: tuple[Any, ...] = field(default_factory=tuple)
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
    """The custom_data strings of the bag at ``path`` (e.g. the sim's assumed truth JSON)."""
    with open_bag_reader(path) as bag:
        return bag.custom_data


def iter_stream_messages(
    streams: TelemetryStreams, *, tam_noise_T: float | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, msgtype, t_ns, cdr_bytes) of every message of ``streams`` in time order.

    Ties keep the order of :data:`STREAM_TOPICS`, then sample order. Bag time =
    header stamp (for /truth/event: the event start).
    """
    store = project_typestore()
    items: list[tuple[int, int, int, str, bytes]] = []
    for rank, (name, stream) in enumerate(streams.present().items()):
        topic = STREAM_TOPICS[name]
        msgtype = cv.TOPIC_TYPES[topic]
        kwargs = {"noise_sigma_T": tam_noise_T} if name == "tam" else {}
        for i, msg in enumerate(_TO_MESSAGES[name](stream, **kwargs)):
            items.append(
                (cv.stamp_ns(msg.header.stamp), rank, i, topic, bytes(store.serialize_cdr(msg, msgtype)))
            )
    items.sort(key=lambda it: (it[0], it[1], it[2]))
    for t_ns, _, _, topic, data in items:
        yield topic, cv.TOPIC_TYPES[topic], t_ns, data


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
            topic = STREAM_TOPICS[name]
            bag.add_topic(topic, cv.TOPIC_TYPES[topic])
        for key, value in streams.metadata.items():
            bag.set_custom_data(key, value)
        for topic, _, t_ns, data in iter_stream_messages(streams, tam_noise_T=tam_noise_T):
            bag.write(topic, t_ns, data)
        return {t: info.count for t, info in bag.topics.items()}


def read_telemetry_bag(path: Path | str, *, topics: Iterable[str] | None = None) -> TelemetryStreams:
    """The streams of the bag at ``path`` (inverse of :func:`write_telemetry_bag`).

    ``topics`` limits reading to those topics of :data:`STREAM_TOPICS` (others None);
    a topic the bag lacks gives None (events: ()). Other topics of the bag are ignored.
    Events come back in bag-time (= start-time) order.
    """
    wanted = set(STREAM_TOPICS.values()) if topics is None else set(topics)
    unknown = sorted(wanted - set(STREAM_TOPICS.values()))
    if unknown:
        raise BagError(
            f"bag {path}: cannot read topics {', '.join(unknown)} as telemetry "
            f"(known: {', '.join(STREAM_TOPICS.values())})"
        )
    by_topic = {t: n for n, t in STREAM_TOPICS.items()}
    values: dict[str, Any] = {}
    with open_bag_reader(path) as bag:
        values["metadata"] = bag.custom_data
        for topic, info in bag.topics.items():
            if topic in wanted and info.msgtype != cv.TOPIC_TYPES[topic]:
                raise BagError(
                    f"bag {path}: topic {topic} has type {info.msgtype}, expected {cv.TOPIC_TYPES[topic]}"
                )
        present = [t for t in bag.topics if t in wanted]
        msgs: dict[str, list[Any]] = {t: [] for t in present}
        if present:
            for m in bag.messages(topics=present):
                msgs[m.topic].append(bag.deserialize(m))
    for topic, lst in msgs.items():
        name = by_topic[topic]
        try:
            values[name] = _FROM_MESSAGES[name](lst)
        except ValueError as exc:
            raise BagError(f"bag {path}: topic {topic}: {exc}") from exc
    if "events" not in values:
        values["events"] = ()
    return TelemetryStreams(**values)
