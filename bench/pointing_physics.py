"""Pointing physics of every shipped scenario under closed-loop control (full duration).

Per scenario (``sim.engine.simulate``, the control laws steering by the onboard ACS's own
estimate): the ram angle (boresight to velocity, seed 000 section 1) of the truth, of the
ACS's estimate and of the commanded target, minimum and percentage of time below 90 deg,
over the samples where the ram constraint applies; the sun off +Y (median, p95) outside
sun acquisition and the spin transitions; the ACS's estimation error (truth vs the
attitude the control used) with a TRIAD solution and in coast (median, p95); the coast
fraction.

Run: python bench/pointing_physics.py [--hours H] [--scenario NAME ...]
Writes bench/results/pointing_physics.json and bench/results/pointing_physics.md.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.frames import rotation_angle_rad
from sampex_att_ros.core.astro.sun import sun_direction_gei
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.pointing_laws import (
    PointingMode,
    attitude_from_phase,
    boresight_angle_to_rad,
    sun_angle_rad,
)
from sampex_att_ros.sim.scenarios import load_scenario, scenario_names

RESULTS = Path(__file__).resolve().parent / "results"


def _stats(x: np.ndarray) -> dict[str, float | None]:
    if x.size == 0:
        return {"median": None, "p95": None}
    return {"median": float(np.median(x)), "p95": float(np.percentile(x, 95))}


def _ram(x: np.ndarray) -> dict[str, float | None]:
    if x.size == 0:
        return {"min_deg": None, "pct_below_90": None}
    return {"min_deg": float(np.min(x)), "pct_below_90": float(100.0 * np.mean(x < 90.0))}


def measure(name: str, hours: float | None) -> dict[str, Any]:
    sc = load_scenario(name)
    start = time.perf_counter()
    day = simulate(sc, hours=hours)
    elapsed = time.perf_counter() - start
    tr = day.trajectory
    assert tr is not None
    sun_gei = sun_direction_gei(tr.t_s)
    _, v = propagate(sc.orbit_tle(), tr.t_s)
    con = tr.ram_constrained & np.isfinite(tr.phase_cmd_rad)
    ram_true = np.degrees(boresight_angle_to_rad(tr.q_gei_body[con], v[con]))
    ram_est = np.degrees(boresight_angle_to_rad(tr.q_est_gei_body[con], v[con]))
    target = attitude_from_phase(sun_gei[con], tr.phase_cmd_rad[con]) if con.any() else np.zeros((0, 4))
    ram_cmd = np.degrees(boresight_angle_to_rad(target, v[con])) if con.any() else np.zeros(0)
    steady = ~np.isin(tr.mode, (PointingMode.SUN_ACQUISITION, PointingMode.SPIN_UP, PointingMode.SPIN_DOWN))
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, sun_gei))[steady]
    err = np.degrees(rotation_angle_rad(tr.q_est_gei_body, tr.q_gei_body))
    return {
        "scenario": name,
        "hours": (tr.t_s[-1] - tr.t_s[0]) / 3600.0,
        "simulate_s": elapsed,
        "ram_constrained_pct": float(100.0 * np.mean(con)),
        "ram_truth": _ram(ram_true),
        "ram_estimate": _ram(ram_est),
        "ram_command": _ram(ram_cmd),
        "sun_off_y_deg": _stats(sun),
        "estimate_error_solution_deg": _stats(err[tr.acs_solution]),
        "estimate_error_coast_deg": _stats(err[~tr.acs_solution]),
        "coast_fraction": float(np.mean(day.acs.coast)),
    }


def _f(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=None)
    parser.add_argument("--scenario", nargs="*", default=None)
    args = parser.parse_args()
    rows = [measure(n, args.hours) for n in (args.scenario or scenario_names())]
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "pointing_physics.json").write_text(json.dumps(rows, indent=2) + "\n")
    md = [
        "# Pointing physics under closed-loop control (truth vs the ACS's own estimate)",
        "",
        "Ram angle = boresight to velocity over the samples where the ram constraint applies "
        "(min deg / % of time below 90 deg); sun off +Y outside acquisition and spin "
        "transitions; estimation error = truth vs the attitude the control used.",
        "",
        "| scenario | h | ram applies % | ram truth | ram estimate | ram command | sun off +Y med / p95 deg "
        "| est. error with TRIAD med / p95 | est. error in coast med / p95 | coast | sim s |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ram = [f"{_f(r[k]['min_deg'], '.1f')} / {_f(r[k]['pct_below_90'], '.2f')}%"
               for k in ("ram_truth", "ram_estimate", "ram_command")]
        s, e1, e2 = r["sun_off_y_deg"], r["estimate_error_solution_deg"], r["estimate_error_coast_deg"]
        md.append(
            f"| {r['scenario']} | {r['hours']:.1f} | {r['ram_constrained_pct']:.0f} | {' | '.join(ram)} "
            f"| {_f(s['median'], '.2f')} / {_f(s['p95'], '.2f')} "
            f"| {_f(e1['median'], '.2f')} / {_f(e1['p95'], '.2f')} "
            f"| {_f(e2['median'], '.2f')} / {_f(e2['p95'], '.2f')} "
            f"| {r['coast_fraction']:.3f} | {r['simulate_s']:.1f} |"
        )
    md.append("")
    (RESULTS / "pointing_physics.md").write_text("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
