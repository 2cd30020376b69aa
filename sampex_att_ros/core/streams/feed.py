"""The input stage every estimator sits behind, and the shape of an estimator.

After robot_localization (a filter core that knows nothing of ROS, fed a time-ordered
queue of neutral ``Measurement`` records; it predicts to each measurement's time and
corrects with it) and Basilisk's pure filter steps.  An estimator is a plain object
built from its configuration (one frozen :class:`~sampex_att_ros.core.config_fields.Config`
dataclass) and declared once by an :class:`EstimatorSpec`: its name (the node and
executable), input and output stream names, configuration class, constructor and
delivery ``ordering``:

- ``"time"`` (a :class:`TimeEstimator`: the RTSF, the ground correction).  The
  :class:`Feed` is its whole input stage: a
  :class:`~sampex_att_ros.core.streams.sync.Synchroniser` stamp-checks every input
  stream once (non-finite, duplicate, out-of-order and unconfirmed-jump stamps dropped
  and counted, ``<stream>_dropped_<reason>``), releases each time once every input has
  reached it, and the released samples of all inputs go to the estimator in
  nondecreasing time order (ties in the order of ``inputs``) as
  :class:`~sampex_att_ros.core.streams.measurement.Measurement` records (vector by the
  stream's layout, validity by its rule, bad vectors counted ``<stream>_bad_vector``).
  For each: ``predict(m.t_s)`` (the estimator's time reaches ``t_s``: nothing earlier
  will come), then ``correct(m)``; once per release ``take()`` returns the outputs made
  final, already keyed by output stream name.  The estimator neither buffers its
  inputs for ordering nor checks a stamp.
- ``"stream"`` (a :class:`StreamEstimator`: the onboard ACS, vectorised over whole
  batches of TAM samples): each stream's records go to ``process(stream, record)`` as
  they come; the estimator pairs its streams itself (the ACS through its own
  synchroniser, the one stamp check of its inputs) and any interleaving gives the same
  outputs.

Both end with ``flush()`` and report ``counters`` (the node's /diagnostics) and
``pending``.  :func:`run_batch` is the batch path (whole streams into a :class:`Feed`);
the estimator node feeds the same :class:`Feed` message batch by message batch, so node
and batch give the same outputs (tested).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from ..arrays import FloatArray
from ..config_fields import Config
from .measurement import LAYOUTS, Layout, Measurement, measurement_columns
from .records import record_columns
from .sync import Synchroniser

__all__ = [
    "ORDERINGS",
    "EstimatorSpec",
    "Feed",
    "StreamEstimator",
    "TimeEstimator",
    "concat_outputs",
    "run_batch",
]

ORDERINGS = ("stream", "time")


class _Counted(Protocol):
    def flush(self) -> dict[str, Any]:
        """End of the data: every remaining output, keyed by output stream name."""
        ...

    @property
    def counters(self) -> Mapping[str, float]:
        """Counts for diagnostics (rejected by reason, produced, ...)."""
        ...

    @property
    def pending(self) -> int:
        """Input samples held, not yet turned into outputs."""
        ...


class StreamEstimator(_Counted, Protocol):
    """An estimator of ``"stream"`` ordering (module doc)."""

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        """Take ``record`` of input stream ``stream``; return the outputs now final."""
        ...


class TimeEstimator(_Counted, Protocol):
    """An estimator of ``"time"`` ordering: a core fed time-ordered measurements (module doc)."""

    def predict(self, t_s: float) -> None:
        """Time has reached ``t_s`` (s): no measurement earlier than it will come."""
        ...

    def correct(self, measurement: Measurement) -> None:
        """Take one measurement (its time is the latest :meth:`predict` time)."""
        ...

    def take(self) -> dict[str, Any]:
        """The outputs made final since the last call, keyed by output stream name."""
        ...


@dataclass(frozen=True)
class EstimatorSpec:
    """One estimator, declared once.

    ``name`` is the node and executable name; ``inputs``/``outputs`` are stream names of
    the stream table (io/streams.py); ``config`` the configuration class; ``build``
    makes the estimator from a config (and the shipped data of ``needs``, as keyword
    arguments); ``ordering`` one of :data:`ORDERINGS`; ``concat`` joins output records of
    one stream (``concat(name, [records])``); ``records`` gives the record type of each
    input stream (for ``"time"`` ordering: its measurement layout); ``required`` names
    the inputs without which there is nothing to estimate; ``select_inputs(config)``,
    when given, picks the inputs a configuration uses among ``inputs`` (e.g. the
    recorded or the regenerated AS sets); ``needs`` names shipped data the build takes
    beyond the config (e.g. ``"spin_table"``), which the registry
    (sampex_att_ros/io/registry.py) loads and binds: core reads no file.
    """

    name: str
    description: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    config: type[Config]
    build: Callable[..., Any]
    concat: Callable[[str, list[Any]], Any]
    ordering: str = "stream"
    records: Mapping[str, type] | None = None
    required: tuple[str, ...] = ()
    select_inputs: Callable[[Any], tuple[str, ...]] | None = None
    needs: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if self.ordering not in ORDERINGS:
            raise ValueError(f"estimator {self.name}: ordering must be one of {ORDERINGS}")

    def inputs_for(self, config: Any) -> tuple[str, ...]:
        """The input streams a configuration reads (all of ``inputs`` unless ``select_inputs``)."""
        if self.select_inputs is None:
            return self.inputs
        chosen = self.select_inputs(config)
        return tuple(n for n in self.inputs if n in chosen)


def concat_outputs(spec: EstimatorSpec, parts: list[dict[str, Any]]) -> dict[str, Any]:
    """Join a sequence of output dicts into one record per output stream (absent: empty)."""
    out: dict[str, Any] = {}
    for name in spec.outputs:
        out[name] = spec.concat(name, [p[name] for p in parts if name in p])
    return out


class Feed:
    """What node and batch both put in front of an estimator (the input stage, module doc).

    ``max_time_jump_s`` comes from the config when it has one (without it no stamp is
    judged a jump: sparse streams such as the AS sets legitimately pause for minutes);
    ``live_max_wait_s``, when the config has it and it is above 0, lets a live graph
    release a time once some input is that far past it although another input is
    silent (bounded latency, at the cost of node == batch); by default the feed waits
    for every input, so the node's outputs equal the batch outputs whatever the order in
    which DDS delivers the topics.
    """

    def __init__(self, spec: EstimatorSpec, config: Any | None = None) -> None:
        self.spec = spec
        self.config = spec.config() if config is None else config
        self.estimator = spec.build(self.config)
        self.inputs = spec.inputs_for(self.config)
        self.sync: Synchroniser | None = None
        self._layouts: dict[str, Layout] = {}
        self._bad: dict[str, float] = {}
        if spec.ordering == "time":
            if spec.records is None:
                raise ValueError(f"estimator {spec.name}: time ordering needs the input record types")
            self._layouts = {n: LAYOUTS[spec.records[n]] for n in self.inputs}
            self._bad = {f"{n}_bad_vector": 0.0 for n in self.inputs}
            self.sync = Synchroniser(
                dict.fromkeys(self.inputs),
                max_time_jump_s=float(getattr(self.config, "max_time_jump_s", math.inf)),
                max_wait_s=float(getattr(self.config, "live_max_wait_s", 0.0)))

    def add(self, stream: str, record: Any, *, release: bool = True) -> list[dict[str, Any]]:
        """Feed ``record`` of input ``stream``; the output dicts that became final.

        ``release=False`` (batch: whole streams one after the other) only buffers, so a
        live-graph ``max_wait_s`` cannot release one stream before the others are in.
        """
        if self.sync is None:
            out = self.estimator.process(stream, record)
            return [out] if out else []
        self.sync.add(stream, record_columns(record))
        return self._release() if release else []

    def flush(self) -> list[dict[str, Any]]:
        """End of the data: release and deliver everything held, then flush the estimator."""
        parts: list[dict[str, Any]] = []
        if self.sync is not None:
            self.sync.flush()
            parts = self._release()
        last = self.estimator.flush()
        return [*parts, last] if last else parts

    def _release(self) -> list[dict[str, Any]]:
        assert self.sync is not None
        names, columns, pos, row = self.sync.pop_merged()
        if pos.size == 0:
            return []
        per_stream: list[tuple[list[float], FloatArray, list[bool]] | None] = []
        for n, c in zip(names, columns, strict=True):
            if c["t"].shape[0] == 0:
                per_stream.append(None)
                continue
            vector, valid, bad = measurement_columns(self._layouts[n], c)
            self._bad[f"{n}_bad_vector"] += bad
            per_stream.append((c["t"].tolist(), vector, valid.tolist()))
        est = self.estimator
        nan = math.nan
        for p, r in zip(pos.tolist(), row.tolist(), strict=True):
            got = per_stream[p]
            assert got is not None
            t = got[0][r]
            est.predict(t)
            est.correct(Measurement(t, got[1][r], nan, names[p], got[2][r]))
        out = est.take()
        return [out] if out else []

    @property
    def pending(self) -> int:
        held = 0 if self.sync is None else sum(
            len(self.sync.buffer(n)) + self.sync.pending(n) for n in self.inputs)
        return held + int(self.estimator.pending)

    @property
    def counters(self) -> dict[str, float]:
        out: dict[str, float] = {} if self.sync is None else dict(self.sync.counters)
        out.update(self._bad)
        out.update(self.estimator.counters)
        return out


def run_batch(
    spec: EstimatorSpec, streams: Mapping[str, Any], config: Any | None = None
) -> tuple[dict[str, Any], dict[str, float]]:
    """The estimator over whole streams (``{name: record or None}``): (outputs, counters).

    A missing input stream is treated as empty.  Each present input stream goes whole
    into a :class:`Feed`, in the order of ``inputs``, then the feed is flushed: the node
    feeds the same object message by message, so both give the same outputs.
    """
    feed = Feed(spec, config)
    parts: list[dict[str, Any]] = []
    for name in feed.inputs:
        if streams.get(name) is not None:
            parts += feed.add(name, streams[name], release=False)
    parts += feed.flush()
    return concat_outputs(spec, parts), feed.counters
