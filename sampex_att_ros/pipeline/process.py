"""Batch processing without ROS (``sampex-att process``): every estimator of the registry.

:func:`process_bag` reads the input streams of the estimators from an opened source
(a bag or an MDF directory, :func:`~sampex_att_ros.io.sources.open_source`), runs
each estimator with :func:`~sampex_att_ros.core.streams.feed.run_batch`
(the same :class:`~sampex_att_ros.core.streams.feed.Feed` the estimator node
runs), and writes a new bag holding every input message (raw CDR, unchanged bag
times) plus every output, each output message stamped and bag-timed with its record
time.  Input topics that an estimator writes are not copied (they are replaced).
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.config_fields import Config
from ..core.errors import BagError
from ..core.streams.feed import EstimatorSpec, run_batch
from ..io.bags import MessageTable, open_bag_writer
from ..io.registry import load_all
from ..io.sources import Source
from ..io.streams import output_cdr, stream, stream_of_topic
from ..io.telemetry_bag import SourceCopy, read_streams
from ..params.files import config_from_params_file, has_node_section

__all__ = ["ProcessResult", "check_inputs", "configs_from_params_files", "process_bag", "refuse_existing",
           "remove_path", "run_estimators"]


@dataclass(frozen=True)
class ProcessResult:
    """What :func:`process_bag` did: output counts per topic, outputs and counters per estimator."""

    counts: dict[str, int]
    outputs: dict[str, dict[str, Any]]
    counters: dict[str, dict[str, float]]


def configs_from_params_files(
    specs: Sequence[EstimatorSpec], files: Sequence[Path | str]
) -> dict[str, Config]:
    """Each estimator's config from the params files that have a section for its node.

    Files are applied in order (later files win, as several ``--params-file`` do); an
    estimator no file names keeps its defaults.
    """
    out: dict[str, Config] = {}
    for spec in specs:
        for f in files:
            if has_node_section(f, spec.name):
                out[spec.name] = config_from_params_file(spec.config, f, node=spec.name)
    return out


def run_estimators(
    source: Source, specs: Sequence[EstimatorSpec], configs: Mapping[str, Config] | None = None,
    *, seconds: dict[str, float] | None = None, copy: SourceCopy | None = None,
) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, float]]]:
    """Every estimator of ``specs`` over the opened ``source``: (outputs, counters) by estimator.

    Estimators run in order; one that reads another's output (the ground correction fed
    the regenerated AS sets) gets what the earlier one produced, as in the graph.
    ``seconds`` (when given) gets the wall time of reading the source (key ``"read"``)
    and of each estimator's run (bench/pipeline.py); ``copy`` (when given) every topic and
    message of the source (:class:`~sampex_att_ros.io.telemetry_bag.SourceCopy`).
    """
    t0 = time.perf_counter()
    times = {} if seconds is None else seconds
    configs = dict(configs or {})
    produced = {n for s in specs for n in s.outputs}
    streams = read_streams(source, sorted({n for s in specs for n in s.inputs} - produced), copy=copy)
    outputs: dict[str, dict[str, Any]] = {}
    counters: dict[str, dict[str, float]] = {}
    check_inputs(source.path, set(streams), specs, configs)
    times["read"] = time.perf_counter() - t0
    for spec in specs:
        t0 = time.perf_counter()
        config = configs.get(spec.name, spec.config())
        outputs[spec.name], counters[spec.name] = run_batch(spec, streams, config)
        times[spec.name] = time.perf_counter() - t0
        streams.update(outputs[spec.name])
    return outputs, counters


def check_inputs(
    path: Path | str, available: set[str], specs: Sequence[EstimatorSpec],
    configs: Mapping[str, Config] | None = None,
) -> None:
    """Refuse (BagError naming the source and the topics) when an estimator of ``specs``
    would get nothing: a required input stream absent, or none of the streams its
    configuration reads.  ``available``: stream names of the source; the outputs of
    the estimators before it in ``specs`` count as available (the graph's order)."""
    have = set(available)
    for spec in specs:
        config = (configs or {}).get(spec.name, spec.config())
        missing = [stream(n).topic for n in spec.required if n not in have]
        if missing or not any(n in have for n in spec.inputs_for(config)):
            wanted = ", ".join(missing or [stream(n).topic for n in spec.inputs])
            raise BagError(f"bag {path}: no {wanted} topic: nothing for {spec.name} to process")
        have.update(spec.outputs)


def refuse_existing(out_path: Path | str) -> None:
    """BagError when the bag to write, ``out_path``, exists (a caller checks before it opens its
    source, so a wrong output is refused before a long read)."""
    out_path = Path(out_path)
    if out_path.exists() or out_path.is_symlink():
        raise BagError(f"bag {out_path}: already exists, not overwriting")


def remove_path(path: Path) -> None:
    """Remove ``path`` (a directory tree, a file or a link) if it is there."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists() or path.is_symlink():
        path.unlink(missing_ok=True)


def process_bag(
    source: Source,
    out_path: Path | str,
    *,
    configs: Mapping[str, Config] | None = None,
    estimators: Sequence[EstimatorSpec] | None = None,
    storage: str = "mcap",
    seconds: dict[str, float] | None = None,
) -> ProcessResult:
    """Read the opened ``source`` (bag or MDF directory), run the ``estimators`` (default: every
    registered one), write ``out_path`` (refused if it exists; nothing is left behind when a
    step fails).  ``seconds``: as :func:`run_estimators`, plus ``"write"`` (serialising and
    writing the bag)."""
    out_path = Path(out_path)
    refuse_existing(out_path)
    specs = load_all() if estimators is None else list(estimators)
    times: dict[str, float] = {} if seconds is None else seconds
    copy = SourceCopy()
    outputs, counters = run_estimators(source, specs, configs, seconds=times, copy=copy)
    t0 = time.perf_counter()
    produced_topics = [stream(n).topic for s in specs for n in s.outputs]
    produced = [output_cdr(s, outputs[s.name]) for s in specs]
    partial = out_path.with_name(out_path.name + ".partial")
    remove_path(partial)
    try:
        counts = _write(partial, storage, copy, produced_topics, produced)
    except BaseException:
        remove_path(partial)
        raise
    partial.rename(out_path)
    times["write"] = time.perf_counter() - t0
    return ProcessResult(counts=counts, outputs=outputs, counters=counters)


def _write(out_path: Path, storage: str, source: SourceCopy, produced_topics: list[str],
           produced: list[MessageTable]) -> dict[str, int]:
    """The input's topics and messages (except the produced topics) merged with the produced
    ones (each estimator's in publish order, estimator after estimator): time order; equal
    times the inputs first (in their order), then the produced in theirs."""
    with open_bag_writer(out_path, storage=storage) as writer:
        copied = [t for t in source.types if t not in produced_topics]
        for topic in copied:
            writer.add_topic(topic, source.types[topic])
        for topic in produced_topics:
            writer.add_topic(topic, stream_of_topic(topic).msgtype)
        table = source.table
        kept = np.flatnonzero(np.isin(table.topic, [k for k, n in enumerate(table.names) if n in copied]))
        parts = [MessageTable(table.names, table.topic[kept], table.t_ns[kept],
                              [table.data[i] for i in kept.tolist()]), *produced]
        names = tuple(dict.fromkeys(n for p in parts for n in p.names))
        which = np.concatenate([np.array([names.index(n) for n in p.names], dtype=np.int64)[p.topic]
                                if len(p) else np.zeros(0, dtype=np.int64) for p in parts])
        t_ns = np.concatenate([p.t_ns for p in parts])
        data = [d for p in parts for d in p.data]
        rank = np.concatenate([np.full(len(kept), -1, dtype=np.int64), np.arange(len(data) - len(kept))])
        order = np.lexsort((rank, t_ns))  # stable: equal (time, -1) keep the input order
        writer.write_table(MessageTable(names, which[order], t_ns[order], [data[i] for i in order.tolist()]))
        return {t: info.count for t, info in writer.topics.items()}
