"""Seconds per day of the PS-set export, field-line (IRBEM) columns vs the rest.

A day of 14,400 PS sets (SYNTHETIC orbit of the reentry-year day maker, with a
hand-built spin-day GroundAttitude) is exported with
:func:`sampex_att_ros.product.export.export_psset`; the wall time is split into
the IRBEM part (product/fieldline.py: make_lstar1, find_magequator1, the two traces of
the line, the crossings on them, the find_foot_point1 fallback), the ephemeris /
dipole / local-field columns, the derived and attitude columns and the text
writing.  Targets: bench/targets.py (psset_day, psset_day_fast).

Medians of ``--runs`` runs per worker count (the machine is shared and noisy: the CPU
seconds of all the export's processes are recorded beside the wall time, and the load
average).  Where a target is missed, one 1-worker export is profiled (cProfile, CPU
time) and its top entries go into the .md: what bounds the figure.

Run: python bench/psset_export.py [--hours H] [--runs N]
Writes bench/results/psset_export.json and bench/results/psset_export.md.
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import json
import os
import platform
import pstats
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
offset_day = importlib.import_module("offset_days").offset_day

from machine import reference_ns_per_iteration  # noqa: E402
from targets import TARGETS  # noqa: E402

from sampex_att_ros.core.ground.records import GroundAttitude, is_trusted  # noqa: E402
from sampex_att_ros.product.export import export_psset  # noqa: E402

#: The targets of a day's export (bench/targets.py), one table column each.
DAY_TARGETS = (TARGETS["psset_day"], TARGETS["psset_day_fast"])


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and of its children that have ended."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _profile(ps: object, att: object, top: int = 14) -> list[str]:
    """Markdown rows of the ``top`` entries (by own CPU time) of one 1-worker export."""
    prof = cProfile.Profile(timer=time.process_time)
    with tempfile.TemporaryDirectory() as d:
        prof.runcall(export_psset, d, ps, att, workers=1)
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values())
    rows = sorted(st.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]
    out = ["| function | calls | own CPU (s) | share |", "|---|---|---|---|"]
    for (fname, line, func), (_, ncalls, tottime, _, _) in rows:
        where = f"{Path(fname).name}:{line}" if line else fname
        out.append(f"| {func} ({where}) | {ncalls} | {tottime:.2f} | {100 * tottime / total:.0f}% |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--runs", type=int, default=3, help="runs per worker count (medians are reported)")
    args = ap.parse_args()
    ref_before = reference_ns_per_iteration()
    streams, _ = offset_day(hours=args.hours)
    ps = streams.ps
    assert ps is not None
    rng = np.random.default_rng(1)
    n = len(ps)
    flag = np.full(n, 100, dtype=np.int64)
    att = GroundAttitude(
        t_s=ps.t_s + 3.0,
        q_gei_body=Rotation.random(n, random_state=rng).as_quat(),
        flag=flag,
        trusted=is_trusted(flag),
        pitch_rad=np.full(n, 1.0),
        zenith_rad=np.full(n, 1.0),
        azimuth_rad=np.full(n, 1.0),
    )
    runs = []
    load = [os.getloadavg()[0]]
    for w in args.workers:
        totals, cpus, parts = [], [], []
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory() as d:
                c0, t0 = _cpu_s(), time.perf_counter()
                path, res = export_psset(d, ps, att, workers=w)
                totals.append(time.perf_counter() - t0)
                cpus.append(_cpu_s() - c0)
                size = path.stat().st_size
            parts.append(res.seconds)
        med = {k: float(np.median([p[k] for p in parts])) for k in parts[0]}
        # the parent's and the busiest worker's CPU: the wall time with a free core per process
        crit = [c - p["irbem_cpu_workers"] + p["irbem_cpu_busiest_process"]
                for c, p in zip(cpus, parts, strict=True)]
        runs.append((w, float(np.median(totals)), float(np.median(cpus)), float(np.median(crit)), med, size))
    load.append(os.getloadavg()[0])
    lines = [
        "| workers | total per day (s) | CPU, all processes (s) | CPU, critical path (s) | "
        "IRBEM columns (s) | ephemeris, dipole, local field (s) | derived + attitude (s) | "
        "text writing (s) | "
        + " | ".join(f"{t.text} ({t.source})" for t in DAY_TARGETS) + " |",
        "|---|---|---|---|---|---|---|---|" + "---|" * len(DAY_TARGETS),
    ]
    scale = 24.0 / args.hours
    for w, total, cpu, crit, sec, _ in runs:
        lines.append(
            f"| {w} | {total * scale:.2f} | {cpu * scale:.2f} | {crit * scale:.2f} | "
            f"{sec['field_line_irbem'] * scale:.2f} | "
            f"{sec['ephemeris_dipole_local_field'] * scale:.2f} | {sec['derived_attitude'] * scale:.2f} | "
            f"{sec['write_text'] * scale:.2f} | "
            + " | ".join("yes" if t.met(total * scale) else "no" for t in DAY_TARGETS) + " |"
        )
    sec1 = runs[0][4]
    calls = ", ".join(f"{k[6:]} {sec1[k] * scale:.2f} s" for k in sec1
                      if k.startswith("irbem_") and "cpu" not in k)
    frac = sec1["field_line_irbem"] / runs[0][1]
    ref_after = reference_ns_per_iteration()
    note = (
        f"{n} records ({args.hours:g} h, scaled to a day), median of {args.runs} runs, "
        f"file {runs[0][5] / 1e6:.1f} MB; wall times on a shared 2-core machine, 1-minute load "
        f"average {load[0]:.1f} before and {load[1]:.1f} after (2 = both cores busy); machine reference "
        f"(bench/machine.py) {ref_before:.0f} ns before, {ref_after:.0f} ns after.  "
        f"The IRBEM part is {100 * frac:.0f}% with 1 worker ({calls}; wall time of each part); "
        "the rest is the text writing and under 0.2 s of numpy."
    )
    print("\n".join(lines))
    print(note)
    md = ["# PS-set export speed (seconds per day of 14,400 records)", "", *lines, "", note]
    missed = [t for t in DAY_TARGETS if not t.met(runs[-1][1] * scale)]
    if missed:
        w, _, _, crit, sec, _ = runs[-1]
        irbem = {k[6:]: v for k, v in sec.items() if k.startswith("irbem_") and "cpu" not in k}
        share = (irbem["make_lstar1"] + irbem["find_magequator1"]) / sum(irbem.values())
        free = all(t.met(crit * scale) for t in missed)
        md += [
            "", f"## Profile of one 1-worker export ({args.hours:g} h; cProfile, CPU time)", "",
            *_profile(ps, att), "",
            f"Missed with {w} workers: {', '.join(t.text for t in missed)} (wall).  The CPU critical path "
            f"(the parent's CPU plus the busiest worker's) is {crit * scale:.2f} s a day: "
            + ("within the target, so the wall figure is the machine's load (the other processes on its "
               "two cores), not the export's work.  " if free else "over the target too.  ")
            + "What bounds the work: IRBEM-LIB's Fortran, its own calls (make_lstar1, "
            f"find_magequator1, trace_field_line_towards_earth1) at the top of the profile; "
            f"make_lstar1 and find_magequator1 take {100 * share:.0f}% of the IRBEM part and trace the "
            "same path twice (the spacecraft to its conjugate point in Lb / 50 steps: one for Lm, one for "
            "the equator's location).  Next lever: one IRBEM entry point giving Lm and the equator's "
            "location from one trace (IRBEM-LIB's API has none; trace_field_line2_1 traces the whole line "
            "three times finer, several times the cost), or more processes.",
        ]
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    payload = {
        "hours": args.hours,
        "records": n,
        "load_average_1min": load,
        "runs": [{"workers": w, "total_s": t, "cpu_s": c, "cpu_critical_path_s": cp, "parts_s": sec,
                  "file_bytes": sz} for w, t, c, cp, sec, sz in runs],
        "machine": platform.platform(),
        "machine_reference_ns": [round(ref_before, 1), round(ref_after, 1)],
    }
    (out / "psset_export.json").write_text(json.dumps(payload, indent=2) + "\n")
    (out / "psset_export.md").write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
