"""Speed of the environment models for one day of points, and the size of time effects.

Times propagate (SGP4), igrf_gei (ppigrf truth), OnboardFieldModel.field_gei,
sun_direction_gei + sun_distance_m and illumination for a day at 6 s (14,400
points) and at 1 s (86,400 points); quotes the median of several runs.  Also
reports how much the IGRF field changes at fixed points when the date moves by
60 s and by 12 h (what a "one date per chunk" shortcut would cost; igrf_gei
itself interpolates exactly per point).

Run: python bench/env_speed.py [--repeats N]
Writes bench/results/env_speed.json and bench/results/env_speed.md.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np

from sampex_att_ros.core.astro.eclipse import illumination
from sampex_att_ros.core.astro.ephemeris import gei_to_geo, geo_to_gei, propagate, synthetic_sampex_tle
from sampex_att_ros.core.astro.geomag import OnboardFieldModel, igrf_gei
from sampex_att_ros.core.astro.sun import sun_direction_gei, sun_distance_m
from sampex_att_ros.core.astro.timescale import utc_from_ydoy

RESULTS = Path(__file__).resolve().parent / "results"


def _median_s(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _sun(t: np.ndarray) -> object:
    return sun_direction_gei(t), sun_distance_m(t)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    t0 = float(utc_from_ydoy(1992, 185, 0.0)[0])
    tle = synthetic_sampex_tle(t0)
    onboard = OnboardFieldModel()
    rows = []
    for step in (6.0, 1.0):
        t = t0 + np.arange(0.0, 86400.0, step)
        r, _ = propagate(tle, t)
        sun = sun_direction_gei(t)
        dist = sun_distance_m(t)
        row: dict[str, float] = {
            "points": int(t.size),
            "step_s": step,
            "propagate_s": _median_s(partial(propagate, tle, t), args.repeats),
            "igrf_gei_s": _median_s(partial(igrf_gei, r, t), args.repeats),
            "onboard_field_s": _median_s(partial(onboard.field_gei, r, t), args.repeats),
            "sun_s": _median_s(partial(_sun, t), args.repeats),
            "illumination_s": _median_s(partial(illumination, r, sun, dist), args.repeats),
        }
        row["total_s"] = sum(v for k, v in row.items() if k.endswith("_s") and k != "step_s")
        rows.append(row)
        print(row)

    t = t0 + np.arange(0.0, 86400.0, 6.0)
    r, _ = propagate(tle, t)
    b = igrf_gei(r, t)
    r_geo = gei_to_geo(r, t)  # hold the Earth-fixed points, move only the date

    def at(t_new: np.ndarray) -> np.ndarray:
        moved = igrf_gei(geo_to_gei(r_geo, t_new), t_new)
        return gei_to_geo(moved, t_new) - gei_to_geo(b, t)

    drift_60 = np.linalg.norm(at(t + 60.0), axis=1) * 1e9
    drift_day = np.linalg.norm(at(np.full_like(t, t0 + 43200.0)), axis=1) * 1e9
    effects = {
        "igrf_change_60s_max_nT": float(drift_60.max()),
        "igrf_one_date_per_day_max_nT": float(drift_day.max()),
    }
    print(effects)
    out = {
        "machine": platform.platform(),
        "python": platform.python_version(),
        "repeats": args.repeats,
        "rows": rows,
        "effects": effects,
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "env_speed.json").write_text(json.dumps(out, indent=2) + "\n")
    lines = [
        f"# Environment model speed (median of {args.repeats} runs, one day of points)",
        "",
        "| points | step s | propagate s | igrf_gei s | onboard field s | sun s | illumination s | total s |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in rows:
        lines.append(
            f"| {row['points']} | {row['step_s']:g} | {row['propagate_s']:.4f} | {row['igrf_gei_s']:.3f} "
            f"| {row['onboard_field_s']:.3f} | {row['sun_s']:.4f} | {row['illumination_s']:.4f} "
            f"| {row['total_s']:.3f} |"
        )
    lines += [
        "",
        f"IGRF change at fixed points over 60 s of date: max {effects['igrf_change_60s_max_nT']:.4f} nT; "
        f"using one date (noon) for the whole day: max {effects['igrf_one_date_per_day_max_nT']:.3f} nT "
        "(igrf_gei interpolates each point's own date exactly).",
        "",
    ]
    (RESULTS / "env_speed.md").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
