"""The README's two commands, timed: `make test` in this checkout and `make demo` on a fresh clone.

* ``make test``: ``tools/test.sh`` (the whole suite, one worker per core) in this checkout,
  whose set-up is done (the set-up's own time is the demo's first phase below); wall time,
  the tests passed and failed (a failed test is listed: the time is of that run) and the
  slowest tests (pytest's ``--durations``).
* ``make demo`` on a fresh clone: ``git clone`` of this checkout's HEAD into a temporary
  directory, then ``make demo`` there (set-up from nothing: the venv, every pinned package
  from the registries, the interface package, the package, the kit's compilation; then
  the replay of the shipped bag, the PS-set export and the report); wall time of the
  whole and of each phase, read from the lines the set-up and the demo print.

One run each (a run of the suite is minutes long; the machine reference is printed before
and after).  Targets: bench/targets.py (make_test, make_demo).

Run: python bench/make_targets.py [--skip-test] [--skip-demo]
Writes bench/results/make_targets.json and bench/results/make_targets.md.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO)]

from machine import reference_ns_per_iteration  # noqa: E402
from targets import column  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"


def _timed_lines(cmd: list[str], cwd: Path, env: dict[str, str]
                 ) -> tuple[float, int, list[tuple[float, str]]]:
    """Run ``cmd``; its wall time, exit code and every output line with the time it appeared."""
    t0 = time.monotonic()
    lines: list[tuple[float, str]] = []
    with subprocess.Popen(cmd, cwd=str(cwd), env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, bufsize=1) as proc:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append((time.monotonic() - t0, line.rstrip("\n")))
        rc = proc.wait()
    return time.monotonic() - t0, rc, lines


def make_test() -> dict[str, Any]:
    env = dict(os.environ)
    cmd = ["bash", "tools/test.sh", "-q", "-p", "no:cacheprovider", "--durations=15"]
    wall, rc, lines = _timed_lines(cmd, REPO, env)
    text = "\n".join(t for _, t in lines)
    passed = re.findall(r"(\d+) passed", text)
    failed = re.findall(r"^FAILED (\S+)", text, re.M)
    if rc != 0 and not failed:
        raise RuntimeError(f"make test did not run (exit {rc}):\n{text[-3000:]}")
    slow = re.findall(r"^([0-9.]+)s (call|setup|teardown)\s+(\S+)$", text, re.M)
    return {"wall_s": wall, "passed": int(passed[-1]) if passed else None, "failed": failed,
            "slowest": [{"seconds": float(s), "phase": p, "test": n} for s, p, n in slow]}


#: Phases of `make demo` from a fresh clone: (name, a regex of the line that ends it).
_PHASES = (
    ("venv and pinned requirements", r"\[setup\] (building msg_defs|sampex_att_msgs up to date)"),
    ("interface package (cmake)", r"\[setup\] installing sampex_att_ros"),
    ("package install", r"\[setup\] compiling the attitude kit"),
    ("the kit's compilation", r"\[setup\] ready"),
    ("replay, PS-set export and report", r"\[demo\] done"),
)


def make_demo_fresh() -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="fresh-clone-") as tmp:
        clone = Path(tmp) / "sampex_att_ros"
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
        env["ROS_DOMAIN_ID"] = str(40 + os.getpid() % 40)
        wall, rc, lines = _timed_lines(["make", "demo"], clone, env)
    text = "\n".join(t for _, t in lines)
    if rc != 0:
        raise RuntimeError(f"make demo on a fresh clone failed (exit {rc}):\n{text[-3000:]}")
    phases: list[dict[str, Any]] = []
    start = 0.0
    for name, pattern in _PHASES:
        end = next((t for t, line in lines if re.search(pattern, line)), None)
        if end is None:
            continue
        phases.append({"phase": name, "seconds": end - start})
        start = end
    return {"wall_s": wall, "phases": phases}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-test", action="store_true")
    ap.add_argument("--skip-demo", action="store_true")
    args = ap.parse_args()
    out_path = RESULTS / "make_targets.json"
    old = json.loads(out_path.read_text()) if out_path.exists() else {}
    ref_before = reference_ns_per_iteration()
    result: dict[str, Any] = {
        "make_test": old.get("make_test") if args.skip_test else make_test(),
        "make_demo_fresh_clone": old.get("make_demo_fresh_clone") if args.skip_demo else make_demo_fresh(),
    }
    ref_after = reference_ns_per_iteration()
    result["meta"] = {"cores": os.cpu_count(), "load_1min_at_end": round(os.getloadavg()[0], 2),
                      "machine_reference_ns": [round(ref_before, 1), round(ref_after, 1)]}
    RESULTS.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(result, indent=2) + "\n")
    md = [f"# The README's two commands, timed ({os.cpu_count()} cores; machine reference, bench/machine.py: "
          f"{ref_before:.0f} ns before, {ref_after:.0f} ns after; one run each)", "",
          "| command | wall time s | target |", "|---|---|---|"]
    t, d = result["make_test"], result["make_demo_fresh_clone"]
    if t:
        failed = f", {len(t['failed'])} failed: {', '.join(t['failed'])}" if t["failed"] else ""
        md.append(f"| `make test` ({t['passed']} passed{failed}; set-up done) | {t['wall_s']:.0f} "
                  f"| {column('make_test')} |")
    if d:
        md.append(f"| `make demo` on a fresh clone, set-up included | {d['wall_s']:.0f} "
                  f"| {column('make_demo')} |")
    if d:
        md += ["", "| `make demo` phase (fresh clone) | seconds |", "|---|---|"]
        md += [f"| {p['phase']} | {p['seconds']:.0f} |" for p in d["phases"]]
    if t:
        md += ["", "| slowest tests | seconds |", "|---|---|"]
        md += [f"| {s['test']} ({s['phase']}) | {s['seconds']:.1f} |" for s in t["slowest"]]
    (RESULTS / "make_targets.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
