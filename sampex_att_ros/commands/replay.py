"""``sampex-att replay SOURCE --out DIR``: the node graph over a bag or MDF directory, recorded.

Starts the player, every estimator of the registry (:mod:`sampex_att_ros.estimators`;
``--nodes`` selects) and the recorder as separate processes, each in its own session,
with an isolated DDS set-up: a ROS_DOMAIN_ID of its own unless the user set one, and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set.  The player flow-controls against
the recorder and every estimator (their acks), so a replay at ``--rate 0`` loses
nothing; its ``wait_for`` names exactly the nodes started (a ``--nodes`` subset waits for
no absent node; the player alone waits for none).  The recorder waits for every
estimator's published totals.  Node logs go to
DIR/logs/<node>.log.  Every node gets its shipped ``config/<node>.yaml`` (and the
``--params`` files) as ``ros2 launch`` gives them, then the command's own settings.
The recorder writes DIR/bag.partial; the command ends when it has closed it, prints
published against recorded messages for every topic (inputs and outputs), and only
when every node ended well and nothing was lost renames it DIR/bag (with
DIR/counts.yaml).  Otherwise it exits 1 naming the failed node (with its last output)
or the topics that differ, and the incomplete recording stays DIR/bag.partial.  An
estimator with nothing to read in SOURCE is refused before anything starts.  Ctrl-C
stops every node cleanly (exit 130, the recording kept as DIR/bag.partial).  A
progress display (``--progress``) shows bag time replayed, messages per second and
each node's backlog.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..io.errors import BagError
from ..io.sources import open_source
from ..io.streams import stream, stream_of_topic, topic_types
from ..params.node_configs import PlayerConfig, RecorderConfig
from ..pipeline.process import check_inputs
from ..resources import config_path
from .node_process import NodeProcess, estimator_process
from .progress import PROGRESS_CHOICES, ProgressMonitor, ReplayProgress, progress_wanted

__all__ = ["add_parser", "compare_counts", "run"]


def add_parser(sub: Any) -> None:
    from ..estimators import estimator_names

    p = sub.add_parser(
        "replay",
        help="run the node graph over a bag or MDF directory and record it",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("bag", metavar="SOURCE", type=Path, help="input bag (rosbag2 directory, .mcap or .db3) "
                   "or MDF set-table directory")
    p.add_argument("--out", type=Path, required=True, help="output directory (gets bag/, counts.yaml, logs/)")
    p.add_argument(
        "--nodes",
        default=None,
        help="comma-separated nodes to run (default: player, every registered estimator "
             f"({', '.join(estimator_names())}), recorder)",
    )
    p.add_argument("--rate", type=float, default=0.0, help="player rate (0 = as fast as possible, default)")
    p.add_argument("--storage", choices=RecorderConfig.spec("storage").choices, default=None,
                   help=f"storage of the recorded bag (default {RecorderConfig.spec('storage').default})")
    p.add_argument("--window", type=int, default=None,
                   help="player flow-control window, messages "
                        f"(default {PlayerConfig.spec('window').default})")
    p.add_argument("--timeout", type=float, default=0.0, help="give up after this many seconds (0 = never)")
    p.add_argument("--params", metavar="FILE", type=Path, action="append", default=[],
                   help="more ROS params files, given to every node after its own config/<node>.yaml "
                        "(a node takes its own section and /**; repeatable)")
    p.add_argument("--no-psset", action="store_true",
                   help="do not write the PS-set export DIR/psset/ (written by default when the recording "
                        "has PS sets and the ground correction's output)")
    p.add_argument("--no-report", action="store_true", help="do not write the report DIR/report/")
    p.add_argument("--progress", choices=PROGRESS_CHOICES, default="auto",
                   help="progress display on stderr (bag time replayed, messages per second, each node's "
                        "backlog): auto = when stderr is a terminal (default), on, off")
    p.add_argument("--namespace", default="", help="run the whole graph under this namespace (its topics "
                   "and /clock move with it; the recorded bag keeps the topics' own names)")
    p.set_defaults(run=run)


def _isolated_env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 100 + 1))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _select(nodes: str | None) -> list[str]:
    from ..estimators import estimator_names, load_estimator

    registered = estimator_names()
    if nodes is None:
        names = ["player", *registered, "recorder"]
    else:
        names = [n.strip() for n in nodes.split(",") if n.strip()]
        known = {"player", "recorder", *registered}
        bad = [n for n in names if n not in known]
        if bad:
            raise ValueError(f"--nodes: unknown node {', '.join(bad)} (known: {', '.join(sorted(known))})")
        if "player" not in names:
            raise ValueError("--nodes: the player is needed")
    for n in names:
        if n in registered:
            load_estimator(n)  # a missing or broken estimator module is an error here, not later
    return names


def _ros_list(items: list[str]) -> str:
    return "[" + ",".join(items) + "]"


def compare_counts(counts_file: Path) -> tuple[list[tuple[str, Any, int, str]], list[str]]:
    """(rows (topic, published, recorded, publisher), problems) of the recorder's counts file."""
    doc = yaml.safe_load(counts_file.read_text()) or {}
    rows, problems = [], []
    for topic, c in (doc.get("topics") or {}).items():
        pub, rec, who = c.get("published"), int(c.get("recorded", 0)), c.get("publisher") or "-"
        rows.append((topic, pub, rec, who))
        if pub is not None and int(pub) != rec:
            problems.append(f"{topic} ({rec} of {pub} from {who})")
    for name, p in (doc.get("producers") or {}).items():
        if not p.get("finished"):
            problems.append(f"{name} did not finish")
    return rows, problems


def run(args: argparse.Namespace) -> int:
    from ..estimators import load_estimator

    names = _select(args.nodes)
    with open_source(args.bag) as src:  # fails early on a missing or corrupt source
        in_summary, start_ns, end_ns = src.topics, src.start_ns, src.end_ns
    in_topics = sorted(in_summary)
    estimators = [load_estimator(n) for n in names if n not in ("player", "recorder")]
    # the batch rule: an estimator with nothing to read is an error before anything starts
    check_inputs(args.bag, {stream_of_topic(t).name for t, info in in_summary.items()
                            if info.count and t in topic_types()}, estimators)
    out: Path = args.out
    bag_out = out / "bag"
    if bag_out.exists():
        raise BagError(f"bag {bag_out}: already exists, not overwriting")
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    (out / "counts.yaml").unlink(missing_ok=True)
    # recorded under .partial names, renamed only when the replay is complete
    bag_partial, counts_file = out / "bag.partial", out / "counts.partial.yaml"
    if bag_partial.exists():
        shutil.rmtree(bag_partial)
    counts_file.unlink(missing_ok=True)
    env = _isolated_env()
    ns = args.namespace.strip("/")
    if ns and not all(part.isidentifier() for part in ns.split("/")):
        raise ValueError(f"--namespace {args.namespace!r}: not a ROS namespace")
    # every node in the namespace, /clock (which use_sim_time reads by its absolute name) with it
    ns_args = ["-r", f"__ns:=/{ns}", "-r", f"/clock:=/{ns}/clock"] if ns else []
    wait_for = [e.name for e in estimators]
    if "recorder" in names:
        wait_for.append("recorder")
    record = sorted(set(in_topics) | {stream(o).topic for e in estimators for o in e.outputs})

    for f in args.params:
        if not Path(f).is_file():
            raise ValueError(f"--params {f}: no such file")

    def params_files(node: str) -> list[str]:
        """``--params-file`` of the node's shipped config/<node>.yaml, then the user's, as a launch
        file gives them; the command's own ``-p`` settings come after and win."""
        own = config_path(f"{node}.yaml")
        files = ([own] if own.exists() else []) + [Path(f).resolve() for f in args.params]
        return [a for f in files for a in ("--params-file", str(f))]

    plan: list[NodeProcess] = []
    if "recorder" in names:
        plan.append(NodeProcess("recorder", [
            *params_files("recorder"), "-p", f"output:={bag_partial}",
            *(["-p", f"storage:={args.storage}"] if args.storage is not None else []),
            "-p", f"topics:={_ros_list(record)}", "-p", "use_sim_time:=true",
            # Telemetry stamps are sample times: keep them as bag times.
            "-p", "bag_time:=header", "-p", f"counts_file:={counts_file}", *ns_args,
        ], env=env, log_path=logs / "recorder.log"))
    for e in estimators:
        plan.append(estimator_process(e.name, [*params_files(e.name), "-p", "use_sim_time:=true",
                                               "-p", "exit_on_finished:=true", *ns_args],
                                      env=env, log_path=logs / f"{e.name}.log"))
    player_args = [*params_files("player"), "-p", f"bag:={args.bag}", "-p", f"rate:={float(args.rate)}",
                   *(["-p", f"window:={args.window}"] if args.window is not None else [])]
    # exactly the consumers of this run (a --nodes subset waits for none that is absent)
    player_args += ["-p", f"wait_for:={_ros_list(wait_for)}"]
    if not wait_for:  # the player alone: nobody to wait for at rate 0 either
        player_args += ["-p", "min_consumers:=0", "-p", "discovery_wait_s:=0.0"]
    player_args += ns_args
    plan.append(NodeProcess("player", player_args, env=env, log_path=logs / "player.log"))

    where = f"ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}" + (f", namespace /{ns}" if ns else "")
    print(f"replay: {args.bag} -> {bag_out} ({where}; nodes {', '.join(names)})", flush=True)
    children: list[NodeProcess] = []
    t0 = time.monotonic()

    def on_term(signum: int, frame: object) -> None:  # SIGTERM stops the nodes as Ctrl-C does
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_term)
    monitor = (ProgressMonitor(ReplayProgress(start_ns, end_ns), env=env, namespace=ns)
               if progress_wanted(args.progress) else contextlib.nullcontext())
    try:
        with monitor:
            for child in plan:
                child.start()
                children.append(child)
            failed = _supervise(children, timeout=args.timeout, t0=t0)
    except KeyboardInterrupt:
        print("replay: interrupted; stopping the nodes", file=sys.stderr, flush=True)
        for c in reversed(children):
            c.stop()
        _keep_partial(bag_partial, counts_file)
        return 130
    finally:
        for c in children:
            c.stop()
    code = _outcome(failed, names, counts_file, record, in_summary, time.monotonic() - t0)
    if code == 0 and "recorder" in names:
        bag_partial.rename(bag_out)
        counts_file.rename(out / "counts.yaml")
        code = _products(args, out)
    elif code:
        _keep_partial(bag_partial, counts_file)
    return code


def _products(args: argparse.Namespace, out: Path) -> int:
    """After a complete replay: the PS-set export of the recording (DIR/psset/, from the
    recorded /ground/attitude, as ``export-psset DIR/bag``) and the report (DIR/report/, as
    ``report DIR``), unless switched off or the recording lacks their inputs.  Exit code: 1
    and one line naming the step when one fails (the recording itself is complete)."""
    from . import export_psset, report

    bag = out / "bag"
    with open_source(bag) as src:
        have = {t for t, info in src.topics.items() if info.count}
    steps: list[tuple[str, Callable[[], object]]] = []
    needed = {stream("ps").topic, stream("ground_attitude").topic}
    if not args.no_psset and needed <= have:
        steps.append(("PS-set export", lambda: export_psset.run(argparse.Namespace(
            source=bag, out=out / "psset", first_orbit=None, workers=export_psset.DEFAULT_WORKERS,
            params=list(args.params), overwrite=True))))
    elif not args.no_psset:
        print(f"replay: no PS-set export: the recording has no {' and '.join(sorted(needed - have))}",
              flush=True)
    if not args.no_report:
        steps.append(("report", lambda: report.run(argparse.Namespace(dir=out, json=False))))
    for what, step in steps:
        print(f"replay: {what} of the recording:", flush=True)
        try:
            step()
        except Exception as exc:  # say which step, keep the (complete) recording
            print(f"replay: error: {what} of {bag} failed ({exc.__class__.__name__}: {exc}); the "
                  "recording itself is complete", file=sys.stderr)
            return 1
    return 0


def _keep_partial(bag_partial: Path, counts_file: Path) -> None:
    """Say where an incomplete recording is (never under the complete names)."""
    if bag_partial.exists():
        print(f"replay: the incomplete recording is kept as {bag_partial}"
              + (f" (counts in {counts_file})" if counts_file.exists() else ""), file=sys.stderr)


def _outcome(failed: list[tuple[NodeProcess, int]], names: list[str], counts_file: Path, record: list[str],
             in_summary: dict[str, Any], elapsed: float) -> int:
    """Print the result of a replay; its exit code (0: every node ended well, nothing lost)."""
    if failed:
        for c, code in failed:
            print(f"replay: error: node {c.node} exited with code {code}; its last output ({c.log_path}):\n"
                  f"{c.tail()}", file=sys.stderr)
        return 1
    if "recorder" not in names:
        print(f"replay: done in {elapsed:.1f} s (nothing recorded)")
        return 0
    if not counts_file.exists():
        print(f"replay: error: the recorder left no counts file {counts_file}", file=sys.stderr)
        return 1
    rows, problems = compare_counts(counts_file)
    total = sum(r[2] for r in rows)
    print(f"replay: {total} messages recorded in {elapsed:.1f} s")
    width = max((len(r[0]) for r in rows), default=5)
    print(f"  {'topic':<{width}}  {'published':>9}  {'recorded':>8}  publisher")
    for topic, pub, rec, who in rows:
        print(f"  {topic:<{width}}  {'-' if pub is None else pub:>9}  {rec:>8}  {who}")
    recorded = {r[0] for r in rows}
    missing = [t for t in record if t not in recorded and (t in in_summary and in_summary[t].count)]
    problems += [f"{t} (not recorded)" for t in missing]
    if problems:
        print(f"replay: error: published and recorded counts differ: {', '.join(problems)}", file=sys.stderr)
        return 1
    return 0


def _supervise(children: list[NodeProcess], *, timeout: float, t0: float) -> list[tuple[NodeProcess, int]]:
    """Wait until player and recorder end; returns the children that failed."""
    by_name = {c.node: c for c in children}
    ends = [by_name[n] for n in ("player", "recorder") if n in by_name]
    while True:
        failed = [(c, code) for c in children if (code := c.poll()) is not None and code != 0]
        if failed:
            return failed
        if all(c.poll() is not None for c in ends):
            return []
        if timeout > 0 and time.monotonic() - t0 > timeout:
            running = [c for c in children if c.poll() is None]
            for c in running:
                c.stop()
            return [(c, -1) for c in running]
        time.sleep(0.1)
