"""The node graph over a source, supervised and recorded (``sampex-att replay``).

:func:`plan_replay` lays the run out as node processes
(:class:`~sampex_att_ros.pipeline.node_process.NodeProcess`), :class:`GraphRun` starts and
supervises them, :func:`replay_outcome` compares what was published with what was recorded
and :func:`keep_recording` keeps a complete recording.  Nothing here prints: the command
says what happened.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..core.streams.feed import EstimatorSpec
from ..io.bags import TopicInfo
from ..io.resources import config_path
from ..io.sources import Source
from ..io.streams import stream, stream_of_topic, topic_types
from .node_process import NodeProcess
from .process import check_inputs, refuse_existing, remove_path

__all__ = ["REPLAY_RATE", "GraphRun", "ReplayOutcome", "ReplayPlan", "keep_recording", "plan_replay",
           "replay_outcome"]

#: The nodes of a graph that are not estimators.
PLAYER, RECORDER = "player", "recorder"

#: The player's rate in a replay: as fast as flow control allows (the player node's own
#: default, for a graph started by hand or by the launch file, is real time).
REPLAY_RATE = 0.0


def _ros_list(items: Sequence[str]) -> str:
    return "[" + ",".join(items) + "]"


@dataclass(frozen=True)
class ReplayPlan:
    """One replay laid out: the source (topic table, bag-time span in ns), the output
    directory and its recording paths, the nodes (in start order: recorder, estimators,
    player), the topics recorded, the environment and namespace of the graph."""

    in_topics: dict[str, TopicInfo]
    start_ns: int
    end_ns: int
    out: Path
    names: list[str]
    record: list[str]
    env: dict[str, str]
    namespace: str
    processes: list[NodeProcess] = field(default_factory=list)

    @property
    def bag_out(self) -> Path:
        """The complete recording (only after :func:`keep_recording`)."""
        return self.out / "bag"

    @property
    def bag_partial(self) -> Path:
        """What the recorder writes."""
        return self.out / "bag.partial"

    @property
    def counts_file(self) -> Path:
        """The recorder's published/recorded counts of this run."""
        return self.out / "counts.partial.yaml"

    @property
    def records(self) -> bool:
        return RECORDER in self.names


def plan_replay(
    source: Source,
    out: Path,
    names: Sequence[str],
    estimators: Sequence[EstimatorSpec],
    *,
    rate: float = REPLAY_RATE,
    storage: str | None = None,
    window: int | None = None,
    params: Sequence[Path] = (),
    namespace: str = "",
) -> ReplayPlan:
    """Lay out the replay of the opened ``source`` into directory ``out``: the player, the
    estimators and the recorder as node processes, each with its shipped ``config/<node>.yaml``
    and the ``params`` files as ``ros2 launch`` gives them, then the run's own settings.

    ``names``: the nodes to run (the player, estimators, the recorder); ``estimators``:
    the specs of the estimator nodes among them, in start order.  ``rate``: the player's
    rate (0 = as fast as possible); ``storage``: of the recording; ``window``: the player's
    flow-control window (messages) (None: the nodes' declared defaults); ``namespace``: of
    the whole graph (leading and trailing slashes ignored; its topics and /clock move with
    it).  The processes get a ROS_DOMAIN_ID of their own unless the user set one,
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set, unbuffered Python output.

    BagError when an estimator would have nothing to read in the source (the batch rule,
    :func:`~sampex_att_ros.pipeline.process.check_inputs`) or ``out``/bag exists; ValueError
    for a namespace that is not one or a missing params file.  Creates ``out``/logs and
    clears what an earlier, incomplete run left; the recorder writes ``out``/bag.partial.
    """
    in_summary = source.topics
    known = topic_types()
    check_inputs(source.path, {stream_of_topic(t).name for t, info in in_summary.items()
                               if info.count and t in known}, estimators)
    ns = namespace.strip("/")
    if ns and not all(part.isidentifier() for part in ns.split("/")):
        raise ValueError(f"--namespace {namespace!r}: not a ROS namespace")
    for f in params:
        if not Path(f).is_file():
            raise ValueError(f"--params {f}: no such file")
    refuse_existing(out / "bag")
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    (out / "counts.yaml").unlink(missing_ok=True)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    env.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 100 + 1))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    plan = ReplayPlan(
        in_topics=in_summary, start_ns=source.start_ns, end_ns=source.end_ns,
        out=out, names=list(names), env=env, namespace=ns,
        record=sorted(set(in_summary) | {stream(o).topic for e in estimators for o in e.outputs}),
    )
    # recorded under .partial names, renamed only when the replay is complete
    remove_path(plan.bag_partial)
    plan.counts_file.unlink(missing_ok=True)
    # every node in the namespace, /clock (which use_sim_time reads by its absolute name) with it
    ns_args = ["-r", f"__ns:=/{ns}", "-r", f"/clock:=/{ns}/clock"] if ns else []
    wait_for = [e.name for e in estimators]
    if plan.records:
        wait_for.append(RECORDER)

    def params_files(node: str) -> list[str]:  # the run's own ``-p`` settings come after and win
        own = config_path(f"{node}.yaml")
        files = ([own] if own.exists() else []) + [Path(f).resolve() for f in params]
        return [a for f in files for a in ("--params-file", str(f))]

    procs = plan.processes
    if plan.records:
        procs.append(NodeProcess(RECORDER, [
            *params_files(RECORDER), "-p", f"output:={plan.bag_partial}",
            *(["-p", f"storage:={storage}"] if storage is not None else []),
            "-p", f"topics:={_ros_list(plan.record)}", "-p", "use_sim_time:=true",
            # Telemetry stamps are sample times: keep them as bag times.
            "-p", "bag_time:=header", "-p", f"counts_file:={plan.counts_file}", *ns_args,
        ], env=env, log_path=logs / f"{RECORDER}.log"))
    for e in estimators:  # the generic estimator node running registered estimator e
        procs.append(NodeProcess(e.name, [*params_files(e.name), "-p", "use_sim_time:=true",
                                          "-p", "exit_on_finished:=true", *ns_args],
                                 env=env, log_path=logs / f"{e.name}.log"))
    player_args = [*params_files(PLAYER), "-p", f"bag:={source.path}", "-p", f"rate:={float(rate)}",
                   *(["-p", f"window:={window}"] if window is not None else [])]
    # exactly the consumers of this run (a subset of the nodes waits for none that is absent)
    player_args += ["-p", f"wait_for:={_ros_list(wait_for)}"]
    if not wait_for:  # the player alone: nobody to wait for at rate 0 either
        player_args += ["-p", "min_consumers:=0", "-p", "discovery_wait_s:=0.0"]
    player_args += ns_args
    procs.append(NodeProcess(PLAYER, player_args, env=env, log_path=logs / f"{PLAYER}.log"))
    return plan


class GraphRun:
    """The processes of a :class:`ReplayPlan`, started and supervised.

    ``t0_s`` (monotonic) is taken when the run is made; :attr:`started` are the processes
    started so far (what :meth:`stop` stops).
    """

    def __init__(self, plan: ReplayPlan) -> None:
        self.plan = plan
        self.started: list[NodeProcess] = []
        self.t0_s = time.monotonic()

    @property
    def elapsed_s(self) -> float:
        return time.monotonic() - self.t0_s

    def run(self, *, timeout_s: float = 0.0) -> list[tuple[NodeProcess, int]]:
        """Start every process, wait until the player and the recorder end; the processes that
        failed, with their exit codes (-1: still running at ``timeout_s``, 0 = never, and
        stopped)."""
        for child in self.plan.processes:
            child.start()
            self.started.append(child)
        children = self.started
        by_name = {c.node: c for c in children}
        ends = [by_name[n] for n in (PLAYER, RECORDER) if n in by_name]
        while True:
            failed = [(c, code) for c in children if (code := c.poll()) is not None and code != 0]
            if failed:
                return failed
            if all(c.poll() is not None for c in ends):
                return []
            if timeout_s > 0 and self.elapsed_s > timeout_s:
                running = [c for c in children if c.poll() is None]
                for c in running:
                    c.stop()
                return [(c, -1) for c in running]
            time.sleep(0.1)

    def stop(self, *, reverse: bool = False) -> None:
        """Stop every started process (SIGINT to its group), in start order or ``reverse``."""
        for c in reversed(self.started) if reverse else list(self.started):
            c.stop()


@dataclass(frozen=True)
class ReplayOutcome:
    """How a replay ended: the failed processes (with exit codes), whether the recorder left
    its counts file, the counts rows (topic, published, recorded, publisher) and the
    problems (topics whose counts differ or were not recorded, producers that did not
    finish)."""

    failed: list[tuple[NodeProcess, int]]
    counts_missing: bool = False
    rows: list[tuple[str, Any, int, str]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    @property
    def code(self) -> int:
        """0: every node ended well and nothing was lost; else 1."""
        return 1 if self.failed or self.counts_missing or self.problems else 0


def replay_outcome(plan: ReplayPlan, failed: list[tuple[NodeProcess, int]]) -> ReplayOutcome:
    """The :class:`ReplayOutcome` of a run of ``plan`` whose failed processes are ``failed``."""
    if failed or not plan.records:
        return ReplayOutcome(failed=failed)
    if not plan.counts_file.exists():
        return ReplayOutcome(failed=[], counts_missing=True)
    doc = yaml.safe_load(plan.counts_file.read_text()) or {}
    rows, problems = [], []
    for topic, c in (doc.get("topics") or {}).items():
        pub, rec, who = c.get("published"), int(c.get("recorded", 0)), c.get("publisher") or "-"
        rows.append((topic, pub, rec, who))
        if pub is not None and int(pub) != rec:
            problems.append(f"{topic} ({rec} of {pub} from {who})")
    problems += [f"{name} did not finish" for name, p in (doc.get("producers") or {}).items()
                 if not p.get("finished")]
    recorded = {r[0] for r in rows}
    problems += [f"{t} (not recorded)" for t in plan.record
                 if t not in recorded and (t in plan.in_topics and plan.in_topics[t].count)]
    return ReplayOutcome(failed=[], rows=rows, problems=problems)


def keep_recording(plan: ReplayPlan) -> Path:
    """Rename a complete recording to ``DIR/bag`` (and its counts to ``DIR/counts.yaml``); the
    bag's path."""
    plan.bag_partial.rename(plan.bag_out)
    plan.counts_file.rename(plan.out / "counts.yaml")
    return plan.bag_out
