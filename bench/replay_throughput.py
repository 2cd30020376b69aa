"""Throughput of a lossless replay: player -> DDS -> recorder at rate 0, separate processes.

Generates a seeded bag (7 topics, standard and sampex_att_msgs types, 21,000 messages
by default), replays it with the player flow-controlled by the recorder's acks, and
reports the player's delivered rate (messages published *and acknowledged* over the
time from the first publish to the last ack) for each run, the median, and a
zero-loss check (recorded bag == input bag, per topic, in order, byte for byte up to
the DDS end padding). Both nodes' executors (parameter ``executor``) are compared in
interleaved runs (events, single_threaded, events, ...), with each node's spinning-thread
CPU per message (the executor and the callbacks it ran); the median is quoted for the
nodes' default. A sweep over flow-control windows (one run each, default executor) shows
the tuning.

Run: python bench/replay_throughput.py [--runs 3] [--per-topic 3000] [--windows 250,1000,4000,8000]
     [--executors events,single_threaded]
Writes bench/results/replay_throughput.json and bench/results/replay_throughput.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "test")]

from machine import reference_ns_per_iteration  # noqa: E402
from replay_bags import make_replay_bag  # noqa: E402
from ros_helpers import NodeProcess, ros_env  # noqa: E402

from sampex_att_ros.io.bags import open_bag_reader  # noqa: E402
from sampex_att_ros.nodes.common import CPU_LOG_PREFIX, SPIN_CPU_LOG_PREFIX  # noqa: E402
from sampex_att_ros.params.node_configs import EXECUTORS, PlayerConfig  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"
FINISHED = re.compile(r"FINISHED: (\d+) messages published and acknowledged by recorder in ([0-9.]+) s")


def _load(path: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {}
    with open_bag_reader(path) as bag:
        for m in bag.messages():
            out.setdefault(m.topic, []).append(m.data)
    return out


def _same(a: dict[str, list[bytes]], b: dict[str, list[bytes]]) -> bool:
    if a.keys() != b.keys():
        return False
    for t in a:
        if len(a[t]) != len(b[t]):
            return False
        for x, y in zip(a[t], b[t], strict=True):
            if y[: len(x)] != x or any(y[len(x) :]) or len(y) - len(x) >= 4:
                return False
    return True


def _logged(output: str, prefix: str) -> float | None:
    found = re.findall(r"\]: " + re.escape(prefix) + r"([0-9.]+)", output)
    return float(found[-1]) if found else None


def run_once(src: Path, work: Path, *, window: int, depth: int, storage: str,
             executor: str) -> dict[str, object]:
    out = work / f"out-{time.monotonic_ns()}"
    env = ros_env()
    rec = NodeProcess(
        "recorder",
        ["-p", f"output:={out}", "-p", f"storage:={storage}", "-p", f"qos_depth:={depth}",
         "-p", f"executor:={executor}"],
        env=env,
        log_path=work / "recorder.log",
    )
    play = NodeProcess(
        "player",
        [
            "-p",
            f"bag:={src}",
            "-p",
            "rate:=0.0",
            "-p",
            "wait_for:=[recorder]",
            "-p",
            f"window:={window}",
            "-p",
            f"qos_depth:={depth}",
            "-p",
            f"executor:={executor}",
        ],
        env=env,
        log_path=work / "player.log",
    )
    wall = time.perf_counter()
    with rec, play:
        code_p = play.wait(timeout=300)
        code_r = rec.wait(timeout=60)
    wall = time.perf_counter() - wall
    if code_p != 0 or code_r != 0:
        raise SystemExit(f"replay failed (player {code_p}, recorder {code_r}):\n{play.output}\n{rec.output}")
    m = FINISHED.search(play.output)
    if m is None:
        raise SystemExit(f"no FINISHED line in the player output:\n{play.output}")
    n, dt = int(m.group(1)), float(m.group(2))
    lossless = _same(_load(src), _load(out))
    row: dict[str, object] = {
        "executor": executor,
        "window": window,
        "qos_depth": depth,
        "messages": n,
        "replay_s": dt,
        "msgs_per_s": n / dt,
        "process_wall_s": wall,
        "lossless": lossless,
    }
    for name, proc in (("player", play), ("recorder", rec)):
        spin = _logged(proc.output, SPIN_CPU_LOG_PREFIX)
        row[f"{name}_cpu_s"] = _logged(proc.output, CPU_LOG_PREFIX)
        row[f"{name}_spin_us_per_msg"] = None if spin is None else spin / n * 1e6
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--per-topic", type=int, default=3000)
    parser.add_argument("--window", type=int, default=2000, help="window of the quoted runs (player default)")
    parser.add_argument("--depth", type=int, default=10000, help="KEEP_LAST depth on both ends")
    parser.add_argument("--windows", default="250,1000,4000,8000", help="sweep, one run each ('' = none)")
    parser.add_argument("--storage", default="mcap", choices=["mcap", "sqlite3"])
    parser.add_argument("--executors", default=",".join(EXECUTORS),
                        help="executors compared, interleaved (the first is the quoted one)")
    args = parser.parse_args()
    ref_before = reference_ns_per_iteration()
    executors = [e.strip() for e in args.executors.split(",") if e.strip()]
    default = PlayerConfig.spec("executor").default
    with tempfile.TemporaryDirectory(prefix="replay-bench-") as tmp:
        work = Path(tmp)
        src = work / "in"
        total = make_replay_bag(src, n_per_topic=args.per_topic, seed=42, storage=args.storage)
        runs = [
            run_once(src, work, window=args.window, depth=args.depth, storage=args.storage, executor=e)
            for _ in range(args.runs)
            for e in executors
        ]
        sweep = [
            run_once(src, work, window=int(w), depth=args.depth, storage=args.storage, executor=default)
            for w in args.windows.split(",")
            if w.strip()
        ]

    def median(executor: str, key: str) -> float:
        return statistics.median(float(r[key]) for r in runs if r["executor"] == executor)  # type: ignore[arg-type]

    med = median(executors[0], "msgs_per_s")
    lossless = all(bool(r["lossless"]) for r in runs + sweep)
    result = {
        "messages": total,
        "topics": 7,
        "storage": args.storage,
        "window": args.window,
        "qos_depth": args.depth,
        "executor": executors[0],
        "median_msgs_per_s": med,
        "by_executor": {e: {k: median(e, k) for k in ("msgs_per_s", "player_spin_us_per_msg",
                                                       "recorder_spin_us_per_msg")} for e in executors},
        "lossless": lossless,
        "runs": runs,
        "window_sweep": sweep,
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "rmw": "rmw_fastrtps_cpp",
        "machine_reference_ns": [round(ref_before, 1), round(reference_ns_per_iteration(), 1)],
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "replay_throughput.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        f"# Replay throughput, player -> recorder at rate 0 ({total} messages, 7 topics, {args.storage})",
        "",
        f"Median of {args.runs} runs at window {args.window}, depth {args.depth}, executor {executors[0]}: "
        f"**{med:.0f} msg/s**, lossless: {'yes' if lossless else 'NO'} ({os.cpu_count()} CPUs; machine "
        f"reference, bench/machine.py: {result['machine_reference_ns'][0]:.0f} ns before, "
        f"{result['machine_reference_ns'][1]:.0f} ns after).",
        "",
        "| executor (both nodes) | msg/s (median) | player spin CPU us/msg | recorder spin CPU us/msg |",
        "|---|---:|---:|---:|",
    ]
    for e in executors:
        lines.append(f"| {e} | {median(e, 'msgs_per_s'):.0f} | {median(e, 'player_spin_us_per_msg'):.1f} "
                     f"| {median(e, 'recorder_spin_us_per_msg'):.1f} |")
    lines += [
        "",
        "| run | executor | window | qos_depth | messages | replay s | msg/s | lossless |",
        "|---|---|---:|---:|---:|---:|---:|---|",
    ]
    for i, r in enumerate(runs + sweep):
        label = f"{i + 1}" if i < len(runs) else "sweep"
        lines.append(
            f"| {label} | {r['executor']} | {r['window']} | {r['qos_depth']} | {r['messages']} "
            f"| {float(r['replay_s']):.2f} | {float(r['msgs_per_s']):.0f} "
            f"| {'yes' if r['lossless'] else 'NO'} |"
        )
    lines += [
        "",
        "msg/s = messages published and acknowledged by the recorder / time from the first publish "
        "to the last ack (the player's FINISHED line); process start-up and discovery are not included. "
        "Spin CPU = CPU time of the node's spinning thread (executor and callbacks; the player's "
        "publishing worker thread not included) / messages. Runs of the two executors interleave.",
    ]
    (RESULTS / "replay_throughput.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
