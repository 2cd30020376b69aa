"""CPU per input message of every node of the graph, end to end, over a simulated span.

Simulates ``--hours`` of a scenario (default a full day of ``orr_nominal``) into a bag,
replays it with ``sampex-att replay`` (player -> every registered estimator -> recorder,
separate processes, rate 0, lossless) ``--runs`` times, and reads from each node's log the
process CPU time it reports at exit (user + system, every thread, DDS included) and from
DIR/counts.yaml the messages.  Per node: CPU seconds, input messages (the player: messages
it published; an estimator: messages on its input topics; the recorder: messages it
recorded), microseconds of CPU per input message, and the graph's wall time.  Medians over
the runs; the machine is shared and noisy.  For an estimator node also the thread CPU of
its own callbacks (receive, convert, estimate, publish, ack), which it logs at exit.
Target: under 100 us of CPU per input message in an estimator node.

Run: python bench/node_cpu.py [--scenario orr_nominal] [--hours 24] [--runs 3]
Writes bench/results/node_cpu.json and bench/results/node_cpu.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO)]

from sampex_att_ros.estimators import load_all  # noqa: E402
from sampex_att_ros.io.streams import stream  # noqa: E402
from sampex_att_ros.nodes.common import CPU_LOG_PREFIX  # noqa: E402
from sampex_att_ros.nodes.estimator import WORK_CPU_LOG_PREFIX  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"
CPU = re.compile(r"\]: " + re.escape(CPU_LOG_PREFIX) + r"([0-9.]+) s")
WORK = re.compile(re.escape(WORK_CPU_LOG_PREFIX) + r"([0-9.]+) s")
TARGET_US = 100.0


def _cpu(log: Path, pattern: re.Pattern[str] = CPU) -> float:
    found = pattern.findall(log.read_text(errors="replace"))
    if not found:
        raise RuntimeError(f"{log}: no '{pattern.pattern}' line")
    return float(found[-1])


def run_once(bag: Path, work: Path) -> dict[str, dict[str, float]]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(60 + os.getpid() % 30),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    out = work / f"replay-{time.monotonic_ns()}"
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "sampex_att_ros.cli", "replay", str(bag), "--out", str(out)],
                          env=env, cwd=str(REPO), capture_output=True, text=True, check=False)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"replay failed:\n{proc.stdout}\n{proc.stderr}")
    counts = yaml.safe_load((out / "counts.yaml").read_text())["topics"]
    published = {t: int(c["published"]) for t, c in counts.items() if c["publisher"] == "player"}
    rows: dict[str, dict[str, float]] = {}
    rows["player"] = {"cpu_s": _cpu(out / "logs/player.log"), "messages": sum(published.values())}
    for spec in load_all():
        n = sum(published.get(stream(i).topic, 0) for i in spec.inputs)
        log = out / f"logs/{spec.name}.log"
        rows[spec.name] = {"cpu_s": _cpu(log), "work_cpu_s": _cpu(log, WORK), "messages": n}
    rows["recorder"] = {"cpu_s": _cpu(out / "logs/recorder.log"),
                        "messages": sum(int(c["recorded"]) for c in counts.values())}
    for r in rows.values():
        r["us_per_message"] = 1e6 * r["cpu_s"] / max(1.0, r["messages"])
        if "work_cpu_s" in r:
            r["work_us_per_message"] = 1e6 * r["work_cpu_s"] / max(1.0, r["messages"])
        r["wall_s"] = wall
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="orr_nominal")
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="node_cpu-") as tmp:
        work = Path(tmp)
        bag = work / "in"
        subprocess.run([sys.executable, "-m", "sampex_att_ros.cli", "simulate", "--scenario", args.scenario,
                        "--hours", str(args.hours), "--out", str(bag)], cwd=str(REPO), check=True,
                       capture_output=True)
        runs = [run_once(bag, work) for _ in range(args.runs)]
    nodes = list(runs[0])
    table = []
    for n in nodes:
        table.append({
            "node": n, "messages": int(runs[0][n]["messages"]),
            "cpu_s_median": statistics.median(r[n]["cpu_s"] for r in runs),
            "cpu_s_runs": [round(r[n]["cpu_s"], 3) for r in runs],
            "us_per_message_median": statistics.median(r[n]["us_per_message"] for r in runs),
            "work_us_per_message_median": (statistics.median(r[n]["work_us_per_message"] for r in runs)
                                           if "work_us_per_message" in runs[0][n] else None),
        })
    wall = statistics.median(r[nodes[0]]["wall_s"] for r in runs)
    meta = {"scenario": args.scenario, "hours": args.hours, "runs": args.runs,
            "python": platform.python_version(), "machine": platform.machine(), "wall_s_median": wall,
            "target_us_per_message_estimator": TARGET_US}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "node_cpu.json").write_text(json.dumps({"meta": meta, "rows": table}, indent=2) + "\n")
    md = [f"Replay of {args.hours:g} h of `{args.scenario}` at rate 0, median of {args.runs} runs; "
          f"graph wall time {wall:.1f} s.", "",
          "| node | input messages | process CPU s (median; runs) | process CPU per input message (us) "
          "| node's own work per input message (us) |",
          "|---|---|---|---|---|"]
    md += [f"| {r['node']} | {r['messages']} | {r['cpu_s_median']:.2f} "
           f"({', '.join(map(str, r['cpu_s_runs']))}) | {r['us_per_message_median']:.0f} | "
           + ("" if r["work_us_per_message_median"] is None else f"{r['work_us_per_message_median']:.0f}")
           + " |" for r in table]
    md += ["", "Process CPU is the node's whole process at exit (every thread: start-up imports, the "
           "executor, the DDS threads); own work is the thread CPU of its callbacks: receive, convert, "
           "estimate, publish, ack."]
    (RESULTS / "node_cpu.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
