"""``sampex-att replay SOURCE --out DIR``: the node graph over a bag or MDF directory, recorded.

Starts the player, every estimator of the registry (:mod:`sampex_att_ros.estimators`;
``--nodes`` selects) and the recorder as separate processes, each in its own session,
with an isolated DDS set-up: a ROS_DOMAIN_ID of its own unless the user set one, and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set.  The player flow-controls against
the recorder and every estimator (their acks), so a replay at ``--rate 0`` loses
nothing; its ``wait_for`` names exactly the nodes started (a ``--nodes`` subset waits for
no absent node; the player alone waits for none).  The recorder waits for every
estimator's published totals.  Node logs go to DIR/logs/<node>.log.  The command ends
when the recorder has closed DIR/bag, prints published against recorded messages for
every topic (inputs and outputs, from DIR/counts.yaml), and exits 1 when they differ or a
node fails (naming the node, with its last output).  Ctrl-C stops every node cleanly.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..io.bags import STORAGES
from ..io.errors import BagError
from ..io.sources import source_summary
from ..io.streams import stream
from .node_process import NodeProcess, estimator_process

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
    p.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="storage of the recorded bag")
    p.add_argument("--window", type=int, default=2000, help="player flow-control window (messages)")
    p.add_argument("--timeout", type=float, default=0.0, help="give up after this many seconds (0 = never)")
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
    in_summary = source_summary(args.bag)  # fails early on a missing or corrupt source
    in_topics = sorted(in_summary)
    out: Path = args.out
    bag_out = out / "bag"
    if bag_out.exists():
        raise BagError(f"bag {bag_out}: already exists, not overwriting")
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    counts_file = out / "counts.yaml"
    counts_file.unlink(missing_ok=True)
    env = _isolated_env()
    ns = args.namespace.strip("/")
    if ns and not all(part.isidentifier() for part in ns.split("/")):
        raise ValueError(f"--namespace {args.namespace!r}: not a ROS namespace")
    # every node in the namespace, /clock (which use_sim_time reads by its absolute name) with it
    ns_args = ["-r", f"__ns:=/{ns}", "-r", f"/clock:=/{ns}/clock"] if ns else []
    estimators = [load_estimator(n) for n in names if n not in ("player", "recorder")]
    wait_for = [e.name for e in estimators]
    if "recorder" in names:
        wait_for.append("recorder")
    record = sorted(set(in_topics) | {stream(o).topic for e in estimators for o in e.outputs})

    plan: list[NodeProcess] = []
    if "recorder" in names:
        plan.append(NodeProcess("recorder", [
            "-p", f"output:={bag_out}", "-p", f"storage:={args.storage}",
            "-p", f"topics:={_ros_list(record)}", "-p", "use_sim_time:=true",
            # Telemetry stamps are sample times: keep them as bag times.
            "-p", "bag_time:=header", "-p", f"counts_file:={counts_file}", *ns_args,
        ], env=env, log_path=logs / "recorder.log"))
    for e in estimators:
        plan.append(estimator_process(e.name, ["-p", "use_sim_time:=true", "-p", "exit_on_finished:=true",
                                               *ns_args], env=env, log_path=logs / f"{e.name}.log"))
    player_args = ["-p", f"bag:={args.bag}", "-p", f"rate:={float(args.rate)}",
                   "-p", f"window:={args.window}"]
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
    try:
        for child in plan:
            child.start()
            children.append(child)
        failed = _supervise(children, timeout=args.timeout, t0=t0)
    except KeyboardInterrupt:
        print("replay: interrupted; stopping the nodes", file=sys.stderr, flush=True)
        for c in reversed(children):
            c.stop()
        return 130
    finally:
        for c in children:
            c.stop()
    if failed:
        for c, code in failed:
            print(f"replay: error: node {c.node} exited with code {code}; its last output ({c.log_path}):\n"
                  f"{c.tail()}", file=sys.stderr)
        return 1
    elapsed = time.monotonic() - t0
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
