"""``sampex-att replay BAG --out DIR``: the node graph over a bag, recorded to DIR/bag.

Starts the player, the estimator nodes (table :data:`ESTIMATORS`; by default every
one whose module is installed) and the recorder as separate processes, each in its
own session, with an isolated DDS set-up: a ROS_DOMAIN_ID of its own unless the
user set one, and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set. The player
flow-controls against the recorder and every estimator (their acks), so a replay at
``--rate 0`` loses nothing. The recorder records the bag's topics and the
estimators' outputs. Node logs go to DIR/logs/<node>.log. The command ends when the
recorder has closed the bag, prints the messages per topic, and exits nonzero (with
the node's last output) if any node fails. Ctrl-C stops every node cleanly.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..io.bags import STORAGES, bag_summary
from ..io.errors import BagError
from .node_process import NodeProcess

__all__ = ["ESTIMATORS", "Estimator", "add_parser", "run"]


@dataclass(frozen=True)
class Estimator:
    """A node the replay can run between player and recorder.

    ``outputs`` are recorded; ``consumer`` is the name its AckReporter uses in
    /replay/ack (the player waits for it; None = it does not ack); ``use_sim_time``
    makes it follow the player's /clock.
    """

    name: str
    outputs: tuple[str, ...]
    consumer: str | None
    use_sim_time: bool = True
    extra_args: tuple[str, ...] = ()

    @property
    def module(self) -> str:
        return f"sampex_att_ros.nodes.{self.name}"

    def available(self) -> bool:
        try:
            return importlib.util.find_spec(self.module) is not None
        except ModuleNotFoundError:
            return False


#: Estimator nodes, in start order. Add a row when a node is written.
ESTIMATORS: dict[str, Estimator] = {
    e.name: e
    for e in (Estimator("acs_triad", outputs=("/acs/attitude", "/acs/status"), consumer="acs_triad"),)
}


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "replay",
        help="run the node graph over a bag and record it",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("bag", type=Path, help="input bag (rosbag2 directory, .mcap or .db3)")
    p.add_argument("--out", type=Path, required=True, help="output directory (gets bag/ and logs/)")
    p.add_argument(
        "--nodes",
        default=None,
        help="comma-separated nodes to run (default: player, every available estimator, recorder)",
    )
    p.add_argument("--rate", type=float, default=0.0, help="player rate (0 = as fast as possible, default)")
    p.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="storage of the recorded bag")
    p.add_argument("--window", type=int, default=2000, help="player flow-control window (messages)")
    p.add_argument("--timeout", type=float, default=0.0, help="give up after this many seconds (0 = never)")
    p.set_defaults(run=run)


def _isolated_env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 100 + 1))
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _select(nodes: str | None) -> list[str]:
    if nodes is None:
        return ["player", *[n for n, e in ESTIMATORS.items() if e.available()], "recorder"]
    names = [n.strip() for n in nodes.split(",") if n.strip()]
    known = {"player", "recorder", *ESTIMATORS}
    bad = [n for n in names if n not in known]
    if bad:
        raise ValueError(f"--nodes: unknown node {', '.join(bad)} (known: {', '.join(sorted(known))})")
    for n in names:
        if n in ESTIMATORS and not ESTIMATORS[n].available():
            raise ValueError(f"--nodes: node {n} is not installed")
    if "player" not in names:
        raise ValueError("--nodes: the player is needed")
    return names


def _ros_list(items: list[str]) -> str:
    return "[" + ",".join(items) + "]"


def _start(name: str, ros_args: list[str], env: dict[str, str], log_dir: Path) -> NodeProcess:
    child = NodeProcess(name, ros_args, env=env, log_path=log_dir / f"{name}.log")
    child.start()
    return child


def run(args: argparse.Namespace) -> int:
    names = _select(args.nodes)
    in_summary = bag_summary(args.bag)  # fails early on a missing or corrupt bag
    in_topics = sorted(in_summary)
    out: Path = args.out
    bag_out = out / "bag"
    if bag_out.exists():
        raise BagError(f"bag {bag_out}: already exists, not overwriting")
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    env = _isolated_env()
    estimators = [ESTIMATORS[n] for n in names if n in ESTIMATORS]
    wait_for = [e.consumer for e in estimators if e.consumer]
    if "recorder" in names:
        wait_for.append("recorder")
    record = sorted(set(in_topics) | {t for e in estimators for t in e.outputs})

    plan: list[tuple[str, list[str]]] = []
    if "recorder" in names:
        plan.append(
            (
                "recorder",
                [
                    "-p",
                    f"output:={bag_out}",
                    "-p",
                    f"storage:={args.storage}",
                    "-p",
                    f"topics:={_ros_list(record)}",
                    "-p",
                    "use_sim_time:=true",
                    # Telemetry stamps are sample times: keep them as bag times.
                    "-p",
                    "bag_time:=header",
                ],
            )
        )
    for e in estimators:
        plan.append((e.name, [*(["-p", "use_sim_time:=true"] if e.use_sim_time else []), *e.extra_args]))
    player_args = [
        "-p",
        f"bag:={args.bag}",
        "-p",
        f"rate:={float(args.rate)}",
        "-p",
        f"window:={args.window}",
    ]
    if wait_for:
        player_args += ["-p", f"wait_for:={_ros_list(wait_for)}"]
    plan.append(("player", player_args))

    print(
        f"replay: {args.bag} -> {bag_out} (ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}; nodes {', '.join(names)})",
        flush=True,
    )
    children: list[NodeProcess] = []
    t0 = time.monotonic()
    try:
        for name, ros_args in plan:
            children.append(_start(name, ros_args, env, logs))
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
            print(
                f"replay: error: node {c.node} exited with code {code}; its last output ({c.log_path}):\n"
                f"{c.tail()}",
                file=sys.stderr,
            )
        return 1
    elapsed = time.monotonic() - t0
    if "recorder" not in names:
        print(f"replay: done in {elapsed:.1f} s (nothing recorded)")
        return 0
    summary = bag_summary(bag_out)
    total = sum(i.count for i in summary.values())
    print(f"replay: {total} messages recorded in {elapsed:.1f} s")
    width = max((len(t) for t in summary), default=5)
    print(f"  {'topic':<{width}}  {'recorded':>8}  {'in bag':>8}  type")
    lost = []
    for t, info in summary.items():
        src = in_summary.get(t)
        if src is not None and info.count != src.count:
            lost.append(f"{t} ({info.count} of {src.count})")
        shown = f"{src.count:>8}" if src is not None else f"{'-':>8}"
        print(f"  {t:<{width}}  {info.count:>8}  {shown}  {info.msgtype}")
    missing = [t for t in in_topics if t not in summary]
    if lost or missing:
        differ = ", ".join(lost + missing)
        print(f"replay: error: recorded counts differ from the input: {differ}", file=sys.stderr)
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
