"""The streams of one telemetry span in memory, and their messages in time order.

:class:`TelemetryStreams` holds every stream of a span (a stream is None when
absent); :func:`iter_stream_messages` gives the messages a bag or an MDF directory
of those streams holds, as ``(topic, msgtype, t_ns, CDR bytes)`` in time order.
Both the bag writer (:mod:`sampex_att_ros.io.telemetry_bag`) and the MDF tables
(:mod:`sampex_att_ros.io.mdf`) build on them.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from ..core.streams.truth import RsTruth, SimEvent, TruthSamples
from .streams import StreamSpec, stream

__all__ = ["STREAM_TOPICS", "TELEMETRY_FIELDS", "TelemetryStreams", "iter_stream_messages"]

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
    record = getattr(day, "assumed_truth", None)
    if not record:
        return {}
    return {"sampex_att_ros.assumed_truth": json.dumps(record, sort_keys=True)}


def iter_stream_messages(
    streams: TelemetryStreams, *, tam_noise_T: float | None = None
) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, msgtype, t_ns, cdr_bytes) of every message of ``streams`` in time order.

    Ties keep the order of :data:`STREAM_TOPICS`, then sample order. Bag time =
    header stamp (for /truth/event: the event start).
    """
    items: list[tuple[int, int, int, str, bytes]] = []
    specs: dict[str, StreamSpec] = {}
    for rank, (name, record) in enumerate(streams.present().items()):
        spec = specs[STREAM_TOPICS[name]] = stream(name)
        kwargs: dict[str, Any] = {"noise_sigma_T": tam_noise_T} if name == "tam" else {}
        t_ns, data = spec.to_cdr(record, **kwargs)  # columns encoded whole where the stream has them
        items += [(t, rank, i, spec.topic, d)
                  for i, (t, d) in enumerate(zip(t_ns.tolist(), data, strict=True))]
    items.sort(key=lambda it: (it[0], it[1], it[2]))
    for t, _, _, topic, d in items:
        yield topic, specs[topic].msgtype, t, d
