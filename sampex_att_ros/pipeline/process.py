"""Batch processing of a telemetry bag without ROS (``sampex-att process``).

:func:`process_bag` reads the telemetry streams of a bag, runs the estimators
and writes a new bag holding every input message (raw CDR, unchanged bag
times) plus the estimator outputs.  Estimators so far:

- the onboard ACS (:func:`sampex_att_ros.core.acs.processor.acs_from_streams`, the same
  :class:`~sampex_att_ros.core.acs.stream.AcsStream` the ``acs_triad`` node
  runs): /acs/status for every TAM sample it accepts and /acs/attitude for every
  AS set it issues, stamped (and bag-timed) with the TAM sample time.

Input topics that an estimator writes are not copied (they are replaced).
"""

from __future__ import annotations

import heapq
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..core.acs.processor import AcsConfig, AcsOutput
from ..core.acs.stream import run_streams
from ..core.errors import CoreError
from ..io import convert as cv
from ..io.bags import open_bag_reader, open_bag_writer
from ..io.errors import BagError
from ..io.telemetry_bag import read_telemetry_bag
from ..io.typestore import project_typestore
from ..params_names import is_ros_standard

__all__ = [
    "ACS_TOPICS",
    "NODE_ONLY_PARAMS",
    "ProcessResult",
    "acs_config_from_params_file",
    "acs_messages",
    "acs_status_samples",
    "process_bag",
    "run_acs_on_bag",
]

ACS_TOPICS = ("/acs/attitude", "/acs/status")


@dataclass(frozen=True)
class ProcessResult:
    """What :func:`process_bag` did: output counts per topic and the ACS run."""

    counts: dict[str, int]
    acs: AcsOutput
    acs_counters: dict[str, float]


#: Parameters of the ``acs_triad`` node that are neither ACS parameters nor ROS-standard
#: (:mod:`sampex_att_ros.params_names`): flow control and QoS.
NODE_ONLY_PARAMS = ("qos_depth", "consumer_name")


def _flat(tree: dict[Any, Any], prefix: str = "") -> dict[str, Any]:
    """Nested params-file keys flattened with '.' (as rcl does: ``qos_overrides./t.depth``)."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out.update(_flat(value, name))
        else:
            out[name] = value
    return out


def acs_config_from_params_file(path: Path | str, *, node: str = "acs_triad") -> AcsConfig:
    """AcsConfig from a ROS params file, read as the node reads it.

    The sections that apply to node ``node`` in the root namespace are merged in
    rcl's precedence, later winning: ``/**`` (all nodes), then ``/<node>``, then
    ``<node>`` (each ``ros__parameters:``; at least one must exist).  Nested keys
    are flattened with '.'.  ROS-standard parameters (``use_sim_time``,
    ``start_type_description_service``, ``qos_overrides.*``) and the node-only
    keys (:data:`NODE_ONLY_PARAMS`) are skipped.  Any other key of a node
    section must be an :class:`AcsConfig` field of the right type; a ``/**``
    key that is not one is meant for other nodes and is ignored (the node only
    warns about it).  Errors are :class:`~sampex_att_ros.core.acs.processor.AcsConfigError`
    / ``CoreError`` with a one-line message naming the file (and the key, line
    or field).
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise CoreError(f"params file {path}: cannot read: {reason}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise CoreError(f"params file {path}: invalid YAML{where}: {problem}") from None
    merged: dict[str, Any] = {}
    own: set[str] = set()  # keys set by a section naming this node
    found = False
    for key in ("/**", f"/{node}", node):
        section = data.get(key) if isinstance(data, dict) else None
        if section is None:
            continue
        params = section.get("ros__parameters") if isinstance(section, dict) else None
        if not isinstance(params, dict):
            raise CoreError(f"params file {path}: '{key}' has no 'ros__parameters:' mapping")
        found = True
        flat = _flat(params)
        merged.update(flat)
        if key != "/**":
            own |= set(flat)
    if not found:
        raise CoreError(f"params file {path}: no '{node}: ros__parameters:' (or '/**') mapping")
    names = set(AcsConfig.names())
    values = {k: v for k, v in merged.items()
              if not is_ros_standard(k) and k not in NODE_ONLY_PARAMS and (k in names or k in own)}
    return AcsConfig.from_mapping(values, source=f"params file {path} ({node})")


def run_acs_on_bag(
    path: Path | str, *, config: AcsConfig | None = None
) -> tuple[AcsOutput, dict[str, float]]:
    """The ACS over the FSS, TAM and PS streams of a bag (a missing FSS or PS topic: empty)."""
    streams = read_telemetry_bag(path, topics=["/sampex/fss", "/sampex/tam", "/sampex/ephemeris"])
    if streams.tam is None:
        raise BagError(f"bag {path}: no /sampex/tam topic, nothing for the ACS to process")
    return run_streams(streams.fss, streams.tam, streams.ps, config)


def acs_status_samples(out: AcsOutput) -> cv.AcsStatusSamples:
    """The /acs/status rows of an ACS output (dropped rows skipped), as the node publishes them."""
    live = ~out.dropped
    return cv.AcsStatusSamples(
        t_s=out.t_s[live], coast=out.coast[live], reason=out.reason[live],
        sun_b_angle_rad=out.sun_b_angle_rad[live], in_eclipse=out.in_eclipse[live],
        sun_measured=out.sun_measured[live],
    )


def acs_messages(out: AcsOutput, *, types: Any = None) -> Iterator[tuple[str, int, Any]]:
    """(topic, t_ns, message) of the ACS outputs, as the node publishes them (dropped rows skipped)."""
    status = acs_status_samples(out)
    for msg in cv.as_sets_to_messages(out.as_sets(), types=types):
        yield ACS_TOPICS[0], cv.stamp_ns(msg.header.stamp), msg
    for msg in cv.acs_status_to_messages(status, types=types):
        yield ACS_TOPICS[1], cv.stamp_ns(msg.header.stamp), msg


def process_bag(
    in_path: Path | str,
    out_path: Path | str,
    *,
    acs_config: AcsConfig | None = None,
    storage: str = "mcap",
) -> ProcessResult:
    """Read ``in_path``, run the estimators, write ``out_path`` (refused if it exists)."""
    in_path, out_path = Path(in_path), Path(out_path)
    if out_path.exists() or out_path.is_symlink():
        raise BagError(f"bag {out_path}: already exists, not overwriting")
    acs, counters = run_acs_on_bag(in_path, config=acs_config)
    store = project_typestore()
    produced = sorted(
        ((t_ns, rank, topic, bytes(store.serialize_cdr(msg, cv.TOPIC_TYPES[topic])))
         for rank, (topic, t_ns, msg) in enumerate(acs_messages(acs))),
    )
    with open_bag_reader(in_path) as reader, open_bag_writer(out_path, storage=storage) as writer:
        copied = [t for t in reader.topics if t not in ACS_TOPICS]
        for topic in copied:
            writer.add_topic(topic, reader.topics[topic].msgtype)
        for topic in ACS_TOPICS:
            writer.add_topic(topic, cv.TOPIC_TYPES[topic])
        inputs = ((m.t_ns, -1, m.topic, m.data) for m in reader.messages(topics=copied or None)
                  if m.topic in copied)
        for t_ns, _, topic, data in heapq.merge(inputs, iter(produced), key=lambda it: (it[0], it[1])):
            writer.write(topic, t_ns, data)
        counts = {t: info.count for t, info in writer.topics.items()}
    return ProcessResult(counts=counts, acs=acs, acs_counters=counters)
