"""Appendix B time offset recovered over a sequence of re-entry-year days (seed 000 Figure B4).

Each day is made by the test day maker (``test/offset_days.py``: SYNTHETIC ~400 km
orbit, PS ephemeris ahead of the true orbit by a known offset, magnetometer = IGRF
of date at the true position + 100 nT noise and 150 nT bias per axis, seeded).
The injected offsets follow an ASSUMED growth shaped like Figure B4 (no values are
tabulated in the seed): 2 s + 0.5 s exp((doy - 250) / 15), with the matching
within-day drift.  For each day the estimate, its bootstrap sigma, the error
against the day-mean injected offset and the drift statement are listed.

Run: python bench/time_offset.py [--hours H]
Writes bench/results/time_offset.json and .md (and time_offset_b4.png).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from offset_days import offset_day  # type: ignore[import-not-found]

from sampex_att_ros.core.ground.time_offset import estimate_time_offset

DAYS = (120, 200, 240, 255, 265, 275, 285, 295)


def injected(doy: float) -> float:
    return 2.0 + 0.5 * float(np.exp((doy - 250.0) / 15.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=24.0)
    args = ap.parse_args()
    rows = []
    for k, doy in enumerate(DAYS):
        off0 = injected(doy)
        drift = injected(doy + 1) - off0
        streams, _ = offset_day(
            2012, doy, hours=args.hours, offset_s=off0, drift_s_per_day=drift, seed=100 + k
        )
        t0 = time.perf_counter()
        res = estimate_time_offset(streams.tam, streams.ps)
        dt = time.perf_counter() - t0
        mean_true = off0 + drift * 0.5 * args.hours / 24.0
        rows.append(
            {
                "doy": doy,
                "injected_mean_s": mean_true,
                "drift_injected_s_per_day": drift,
                "valid": res.valid,
                "offset_s": res.offset_s,
                "sigma_s": res.sigma_s,
                "error_s": res.offset_s - mean_true,
                "drift_s_per_day": res.drift_s_per_day,
                "drift_statement": res.drift_statement,
                "seconds": dt,
            }
        )
    head = (
        "| 2012 day | injected mean (s) | estimate (s) | sigma (s) | error (s) "
        "| drift injected / found (s/day) | time (s) |"
    )
    lines = [head, "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['doy']} | {r['injected_mean_s']:.2f} | {r['offset_s']:.2f} | {r['sigma_s']:.2f} | "
            f"{r['error_s']:+.2f} | {r['drift_injected_s_per_day']:.2f} / {r['drift_s_per_day']:.2f} | "
            f"{r['seconds']:.1f} |"
        )
    err = np.array([abs(r["error_s"]) for r in rows])
    summary = f"max |error| {np.nanmax(err):.2f} s over {len(rows)} days (requirement 1 s)"
    print("\n".join(lines))
    print(summary)
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    (out / "time_offset.json").write_text(json.dumps({"hours": args.hours, "days": rows}, indent=2) + "\n")
    (out / "time_offset.md").write_text(
        "# Appendix B time offset over 2012 (simulated, Figure B4)\n\n"
        + "\n".join(lines)
        + f"\n\n{summary}\n"
    )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    yr = [2012 + (r["doy"] - 0.5) / 366 for r in rows]
    ax.plot(yr, [r["injected_mean_s"] for r in rows], "k-", label="injected (day mean)")
    ax.errorbar(
        yr, [r["offset_s"] for r in rows], yerr=[r["sigma_s"] for r in rows], fmt="o", label="estimated"
    )
    ax.set_xlabel("decimal year")
    ax.set_ylabel("time offset (s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "time_offset_b4.png", dpi=100)


if __name__ == "__main__":
    main()
