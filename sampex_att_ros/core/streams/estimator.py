"""The shape every estimator has: declared streams, time-ordered records in, a flush at the end.

After robot_localization's FilterBase (a filter core that knows nothing of ROS, fed
neutral measurement records) and Basilisk's pure filter steps: an estimator is a
plain object built from its configuration (one frozen :class:`~sampex_att_ros.core.config.Config`
dataclass) that

- takes records of its input streams (the record types of the stream table, one or
  more samples each) through :meth:`Estimator.process`, and returns the output
  records that became final, keyed by output stream name;
- returns the rest at the end of the data from :meth:`Estimator.flush`;
- counts what it received, rejected and produced in :attr:`Estimator.counters`
  (the node's /diagnostics) and reports what it still holds in
  :attr:`Estimator.pending`.

:class:`EstimatorSpec` declares an estimator once: its name (the node and
executable), its input and output stream names, its configuration class, how it is
built, and its delivery ``ordering``:

- ``"stream"``: each stream's records in stamp order; any interleaving across streams
  gives the same outputs (the estimator synchronises itself, as the onboard ACS does
  with :class:`~sampex_att_ros.core.streams.sync.Synchroniser`).  The batch path
  hands it each whole stream at once.
- ``"time"``: one sample at a time, in nondecreasing stamp order across all its
  streams, ties in the order of ``inputs``, stamp-checked.  :class:`Feed` puts a
  :class:`~sampex_att_ros.core.streams.sync.Synchroniser` in front of it.

:func:`run_batch` is the batch path (whole streams into a :class:`Feed`); the node
feeds the same :class:`Feed` message by message, so node and batch give the same
outputs.  A ``"time"`` estimator that also implements :class:`RowEstimator` is handed
rows of each released record instead of one-sample records (same outputs, less cost).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from ..config import Config
from .merge import take
from .records import record_columns, record_from_columns
from .sync import Synchroniser

__all__ = ["ORDERINGS", "Estimator", "EstimatorSpec", "Feed", "RowEstimator", "concat_outputs", "run_batch"]

ORDERINGS = ("stream", "time")


class Estimator(Protocol):
    """What every estimator offers (see the module doc)."""

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        """Take ``record`` of input stream ``stream``; return the outputs now final."""
        ...

    def flush(self) -> dict[str, Any]:
        """End of the data: return every remaining output."""
        ...

    @property
    def counters(self) -> Mapping[str, float]:
        """Counts for diagnostics (received, rejected by reason, produced, ...)."""
        ...

    @property
    def pending(self) -> int:
        """Input samples held, not yet turned into outputs."""
        ...


@runtime_checkable
class RowEstimator(Estimator, Protocol):
    """An estimator of ``"time"`` ordering that also takes samples as rows of a larger record.

    ``process_row(stream, record, k)`` must do what ``process(stream, take(record, k))``
    does, keeping the outputs; ``take()`` returns the outputs made final since the last
    call.  The :class:`Feed` then hands it the released rows of each stream as one record
    (one shape check per release instead of one per sample, one output record per release
    instead of one per sample): the same outputs, at a fraction of the cost per sample.
    """

    def process_row(self, stream: str, record: Any, k: int) -> None:
        """Take row ``k`` of ``record`` of input stream ``stream``; keep what becomes final."""
        ...

    def take(self) -> dict[str, Any]:
        """The outputs made final since the last call (keyed by output stream name)."""
        ...


@dataclass(frozen=True)
class EstimatorSpec:
    """One estimator, declared once.

    ``name`` is the node and executable name; ``inputs``/``outputs`` are stream names of
    the stream table (io/streams.py); ``config`` the configuration class; ``build``
    makes the estimator from a config; ``ordering`` one of :data:`ORDERINGS`;
    ``concat`` joins output records of one stream (``concat(name, [records])``);
    ``records`` gives the record type of each input stream (for ``"time"`` ordering);
    ``required`` names the inputs without which there is nothing to estimate;
    ``select_inputs(config)``, when given, picks the inputs a configuration uses among
    ``inputs`` (e.g. the recorded or the regenerated AS sets).
    """

    name: str
    description: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    config: type[Config]
    build: Callable[[Any], Estimator]
    concat: Callable[[str, list[Any]], Any]
    ordering: str = "stream"
    records: Mapping[str, type] | None = None
    required: tuple[str, ...] = ()
    select_inputs: Callable[[Any], tuple[str, ...]] | None = None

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
    """What node and batch both put in front of an estimator.

    ``"stream"`` estimators get each record as it comes.  ``"time"`` estimators get
    theirs through a :class:`~sampex_att_ros.core.streams.sync.Synchroniser` over
    their inputs (stamp checks per stream, release once every input has reached a
    time), one sample at a time in time order, ties in the order of ``inputs``.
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
        #: the estimator takes rows (RowEstimator): checked once, not per release (per message)
        self._rows = isinstance(self.estimator, RowEstimator)
        self.inputs = spec.inputs_for(self.config)
        self.sync: Synchroniser | None = None
        if spec.ordering == "time":
            if spec.records is None:
                raise ValueError(f"estimator {spec.name}: time ordering needs the input record types")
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
        """End of the data: release and process everything held, then flush the estimator."""
        parts: list[dict[str, Any]] = []
        if self.sync is not None:
            self.sync.flush()
            parts = self._release()
        last = self.estimator.flush()
        return [*parts, last] if last else parts

    def _release(self) -> list[dict[str, Any]]:
        assert self.sync is not None and self.spec.records is not None
        names, columns, pos, row = self.sync.pop_merged()
        if pos.size == 0:
            return []
        records = [record_from_columns(self.spec.records[n], c) if c["t"].shape[0] else None
                   for n, c in zip(names, columns, strict=True)]
        est = self.estimator
        if self._rows:
            assert isinstance(est, RowEstimator)
            for p, r in zip(pos.tolist(), row.tolist(), strict=True):
                est.process_row(names[p], records[p], r)
            out = est.take()
            return [out] if out else []
        parts: list[dict[str, Any]] = []
        for p, r in zip(pos.tolist(), row.tolist(), strict=True):
            out = est.process(names[p], take(records[p], r))
            if out:
                parts.append(out)
        return parts

    @property
    def pending(self) -> int:
        held = 0 if self.sync is None else sum(
            len(self.sync.buffer(n)) + self.sync.pending(n) for n in self.inputs)
        return held + int(self.estimator.pending)

    @property
    def counters(self) -> dict[str, float]:
        out: dict[str, float] = {} if self.sync is None else dict(self.sync.counters)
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
