"""Speed of a full simulated day (sim.engine.simulate) and of its stages.

Times ``simulate(load_scenario(NAME))`` for a full day (median of ``--repeats``
runs, default 3) and, once, the stages: environment (orbit, sun, illumination,
IGRF truth every 10 s + cubic spline), truth dynamics, and the rest (sensors,
PS/RS sets, onboard ACS, faults, truth records).  Also measures the error of the
10 s IGRF + spline truth field against IGRF at every 1 s point of the day.

Run: python bench/sim_speed.py [--scenario orr_nominal] [--repeats 3]
Writes bench/results/sim_speed.json and bench/results/sim_speed.md.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.geomag import igrf_gei
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.environment import build_environment, truth_field
from sampex_att_ros.sim.pointing import PointingMode
from sampex_att_ros.sim.scenarios import load_scenario
from sampex_att_ros.sim.truth import ModeSegment, simulate_truth

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="orr_nominal")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    sc = load_scenario(args.scenario)
    runs = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        simulate(sc)
        runs.append(time.perf_counter() - start)
    t = sc.start_t_s + np.arange(0.0, sc.duration_s + sc.dt_s, sc.dt_s)
    start = time.perf_counter()
    env = build_environment(sc, t)
    t_env = time.perf_counter() - start
    modes = [
        ModeSegment(start_s=sc.start_t_s + m.start_s, mode=PointingMode(m.mode_index), **m.params)
        for m in sc.modes
    ]
    start = time.perf_counter()
    simulate_truth(
        env, params=sc.spacecraft, modes=modes, rng=np.random.default_rng(0),
        control=sc.control, **sc.initial,
    )
    t_truth = time.perf_counter() - start
    r, _ = propagate(sc.orbit_tle(), t)
    err_nT = np.linalg.norm(truth_field(r, t) - igrf_gei(r, t), axis=1) * 1e9
    result = {
        "scenario": sc.name,
        "duration_s": sc.duration_s,
        "dt_s": sc.dt_s,
        "repeats": args.repeats,
        "simulate_median_s": statistics.median(runs),
        "simulate_runs_s": runs,
        "environment_s": t_env,
        "truth_dynamics_s": t_truth,
        "rest_s": statistics.median(runs) - t_env - t_truth,
        "igrf_spline_error_median_nT": float(np.median(err_nT)),
        "igrf_spline_error_max_nT": float(np.max(err_nT)),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "sim_speed.json").write_text(json.dumps(result, indent=2) + "\n")
    md = [
        f"# Simulator speed: scenario {sc.name}, {sc.duration_s:.0f} s at dt {sc.dt_s} s",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| simulate(), median of {args.repeats} | {result['simulate_median_s']:.2f} s |",
        f"| environment (orbit, sun, illumination, IGRF) | {t_env:.2f} s |",
        f"| truth dynamics | {t_truth:.2f} s |",
        f"| sensors, sets, onboard ACS, faults, truth records | {result['rest_s']:.2f} s |",
        f"| IGRF 10 s + cubic spline error, median | {result['igrf_spline_error_median_nT']:.2e} nT |",
        f"| IGRF 10 s + cubic spline error, max | {result['igrf_spline_error_max_nT']:.2e} nT |",
        "",
    ]
    (RESULTS / "sim_speed.md").write_text("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
