"""Appendix B time offset recovered over a sequence of re-entry-year days (seed 000 Figure B4).

Two kinds of simulated 2012 days, each with a known injected offset (the PS
ephemeris lagging the true orbit by offset(t) = a + r tau, tau = fraction of day: the
convention of core/ground/time_offset.py and of the simulator):

- ``maker``: the test day maker (``test/offset_days.py``; SYNTHETIC ~400 km orbit,
  magnetometer = IGRF at the true position + 100 nT noise, 150 nT bias per axis and
  a 3000 nT rms torque-rod field carried by the MTA stream), fast;
- ``sim``: the full simulator on the reentry scenario (spin, rods, ACS, sensor
  errors), its ephemeris-offset fault replaced by the day's a and r (PS ephemeris
  computed at t - offset).

The offsets follow an ASSUMED growth shaped like Figure B4 (no values are
tabulated in the seed): 2 s + 60 s exp((doy - 318) / 20) (re-entry on day 318),
the within-day rate its derivative.  Per day: the constant estimate and its
bootstrap sigma against the day-mean injected offset, and the RMS over the day of
``offset_at(t)`` (drift line when supported) against the injected offset(t).

Run: python bench/time_offset.py [--hours H] [--sim-days N]
Writes bench/results/time_offset.json, .md and time_offset_b4.png.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
offset_day = importlib.import_module("offset_days").offset_day

from targets import TARGETS  # noqa: E402

from sampex_att_ros.core.astro.timescale import utc_from_ydoy  # noqa: E402
from sampex_att_ros.core.ground.time_offset import estimate_time_offset  # noqa: E402

#: The target of a day's estimate (bench/targets.py): |estimate - injected day mean| below it.
TARGET = TARGETS["time_offset"]

MAKER_DAYS = (120, 200, 240, 260, 275, 290, 300, 310)
SIM_DAYS = (250, 280, 300, 312)


def injected(doy: float) -> float:
    return 2.0 + 60.0 * float(np.exp((doy - 318.0) / 20.0))


def _row(kind: str, doy: int, streams: Any, t_day0: float, a: float, r: float) -> dict[str, Any]:
    t0 = time.perf_counter()
    res = estimate_time_offset(streams.tam, streams.ps, mta=streams.mta)
    dt = time.perf_counter() - t0
    tau = (res.t_used_s - t_day0) / 86400.0
    truth_t = a + r * tau
    mean_true = float(np.mean(truth_t)) if tau.size else float("nan")
    rms_t = (
        float(np.sqrt(np.mean((res.offset_at(res.t_used_s) - truth_t) ** 2))) if res.valid else float("nan")
    )
    return {
        "kind": kind,
        "doy": doy,
        "injected_mean_s": mean_true,
        "rate_injected_s_per_day": r,
        "valid": res.valid,
        "reason": res.reason,
        "offset_s": res.offset_s,
        "sigma_s": res.sigma_s,
        "error_s": res.offset_s - mean_true,
        "drift_supported": res.drift_supported,
        "drift_s_per_day": res.drift_s_per_day,
        "rms_offset_t_error_s": rms_t,
        "drift_statement": res.drift_statement,
        "rms_min_nT": res.rms_min_nT,
        "seconds": dt,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--sim-days", type=int, default=len(SIM_DAYS))
    args = ap.parse_args()
    rows = []
    for k, doy in enumerate(MAKER_DAYS):
        a, r = injected(doy), injected(doy + 1) - injected(doy)
        streams, t_day0 = offset_day(
            2012, doy, hours=args.hours, offset_s=a, drift_s_per_day=r, rod_field_rms_nT=3000.0, seed=100 + k
        )
        rows.append(_row("maker", doy, streams, t_day0, a, r))
        print(rows[-1]["kind"], doy, f"{rows[-1]['error_s']:+.2f}", flush=True)
    if args.sim_days:
        from sampex_att_ros.io.telemetry_streams import TelemetryStreams
        from sampex_att_ros.sim.engine import simulate
        from sampex_att_ros.sim.faults import EphemerisOffset
        from sampex_att_ros.sim.scenarios import load_scenario

        base = load_scenario("reentry")
        for doy in SIM_DAYS[: args.sim_days]:
            a, r = injected(doy), injected(doy + 1) - injected(doy)
            t_day0 = float(utc_from_ydoy(2012, doy, 0.0)[0])
            faults = tuple(f for f in base.faults if not isinstance(f, EphemerisOffset))
            sc = dataclasses.replace(base, start_t_s=t_day0, faults=(*faults, EphemerisOffset(a, r, 0.0)))
            day = simulate(sc, hours=args.hours)
            rows.append(_row("sim", doy, TelemetryStreams.from_sim_day(day), t_day0, a, r))
            print(rows[-1]["kind"], doy, f"{rows[-1]['error_s']:+.2f}", flush=True)
    head = (
        "| source | 2012 day | injected mean (s) | estimate (s) | sigma (s) | error (s) | rate injected / "
        "found (s/day) | RMS offset(t) error (s) | RMS resid. (nT) | time (s) |"
    )
    lines = [head, "|---|---|---|---|---|---|---|---|---|---|"]
    for x in rows:
        lines.append(
            f"| {x['kind']} | {x['doy']} | {x['injected_mean_s']:.2f} | {x['offset_s']:.2f} | "
            f"{x['sigma_s']:.2f} | "
            f"{x['error_s']:+.2f} | {x['rate_injected_s_per_day']:.2f} / {x['drift_s_per_day']:.2f} | "
            f"{x['rms_offset_t_error_s']:.2f} | {x['rms_min_nT']:.0f} | {x['seconds']:.1f} |"
        )
    summary = []
    for kind in ("maker", "sim"):
        err = np.array([abs(x["error_s"]) for x in rows if x["kind"] == kind])
        if err.size:
            summary.append(
                f"{kind}: max |constant error| {np.nanmax(err):.2f} s over {err.size} days "
                f"(target {TARGET.text}, {TARGET.source}); {sum(TARGET.met(float(e)) for e in err)} of "
                f"{err.size} within it"
            )
    text = "\n".join(lines) + "\n\n" + "\n".join(summary)
    print(text)
    out = Path(__file__).resolve().parent / "results"
    out.mkdir(exist_ok=True)
    (out / "time_offset.json").write_text(json.dumps({"hours": args.hours, "days": rows}, indent=2) + "\n")
    (out / "time_offset.md").write_text(
        "# Appendix B time offset over 2012 (simulated, seed 000 Figure B4)\n\n"
        "Injected growth ASSUMED (2 s + 60 s exp((doy - 318) / 20)); see bench/time_offset.py.\n\n"
        + text
        + "\n"
    )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    doys = np.arange(100, 319)
    ax.plot(2012 + (doys + 0.5) / 366, [injected(d + 0.5) for d in doys], "k-", lw=0.8, label="injected")
    for kind, mk in (("maker", "o"), ("sim", "s")):
        sel = [x for x in rows if x["kind"] == kind]
        ax.errorbar(
            [2012 + (x["doy"] + 0.5) / 366 for x in sel],
            [x["offset_s"] for x in sel],
            yerr=[x["sigma_s"] for x in sel],
            fmt=mk,
            label=f"estimated ({kind})",
        )
    ax.set_xlabel("decimal year")
    ax.set_ylabel("time offset (s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "time_offset_b4.png", dpi=100)


if __name__ == "__main__":
    main()
