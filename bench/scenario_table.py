"""Summary of every shipped scenario: coast, eclipse, AS sets, gaps, field-model error.

For each scenario (full duration unless ``--hours``): coast fraction of the
onboard-ACS samples, eclipse fraction of the truth samples, number of AS sets,
number of injected telemetry/MF gaps and bad quaternions, the longest interval
between AS sets (s; telemetry gaps > 1800 s non-spin / > 1100 s spin give the
seed 000 flags 2 / 103), the raw MF-set |B| minus the true |B| (rms, nT: the
calibration errors plus the torque-rod contamination, seed 000 Appendix B), and
the onboard-model (PS-set) field minus the IGRF truth at the PS times, nT
(median and max).

Run: python bench/scenario_table.py [--hours H] [names...]
Writes bench/results/scenario_table.json and bench/results/scenario_table.md.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.geomag import igrf_gei
from sampex_att_ros.core.streams.truth import KIND_BAD_QUATERNION, KIND_MF_GAP, KIND_TELEMETRY_GAP
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.scenarios import load_scenario, scenario_names

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=None)
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()
    rows = []
    for name in args.names or scenario_names():
        sc = load_scenario(name)
        start = time.perf_counter()
        day = simulate(sc, hours=args.hours)
        elapsed = time.perf_counter() - start
        # model vs truth at the true position (the field-model error alone) and at the
        # PS position (including any ephemeris offset)
        r_true, _ = propagate(sc.orbit_tle(), day.ps.t_s)
        b_truth = igrf_gei(r_true, day.ps.t_s)
        err = np.linalg.norm(day.ps.b_model_gei_T - b_truth, axis=1) * 1e9
        kinds = [e.kind for e in day.events]
        j = np.searchsorted(day.truth.t_s, day.tam.t_s)
        mf_res = (
            np.linalg.norm(day.tam.b_body_T, axis=1) - np.linalg.norm(day.truth.b_true_gei_T[j], axis=1)
        ) * 1e9
        rows.append(
            {
                "scenario": name,
                "hours": (day.t_end_s - day.t_start_s) / 3600.0,
                "coast_fraction": float(np.mean(day.acs.coast)),
                "eclipse_fraction": float(np.mean(day.truth.in_eclipse)),
                "as_sets": len(day.as_sets),
                "telemetry_gaps": kinds.count(KIND_TELEMETRY_GAP),
                "mf_gaps": kinds.count(KIND_MF_GAP),
                "bad_quaternions": kinds.count(KIND_BAD_QUATERNION),
                "max_as_interval_s": float(np.max(np.diff(day.as_sets.t_s))),
                "mf_b_residual_rms_nT": float(np.sqrt(np.mean(mf_res**2))),
                "field_error_median_nT": float(np.median(err)),
                "field_error_max_nT": float(np.max(err)),
                "simulate_s": elapsed,
            }
        )
        print(f"{name}: {elapsed:.1f} s", flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "scenario_table.json").write_text(json.dumps(rows, indent=2) + "\n")
    md = [
        "| scenario | hours | coast | eclipse | AS sets | tm gaps | MF gaps | bad q "
        "| max AS interval s | MF-truth abs B rms nT "
        "| model-truth B err median nT | max nT | sim s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(
            f"| {r['scenario']} | {r['hours']:.1f} | {r['coast_fraction']:.3f} "
            f"| {r['eclipse_fraction']:.3f} | {r['as_sets']} | {r['telemetry_gaps']} "
            f"| {r['mf_gaps']} | {r['bad_quaternions']} | {r['max_as_interval_s']:.0f} "
            f"| {r['mf_b_residual_rms_nT']:.0f} | {r['field_error_median_nT']:.0f} "
            f"| {r['field_error_max_nT']:.0f} | {r['simulate_s']:.1f} |"
        )
    text = "\n".join(md) + "\n"
    (RESULTS / "scenario_table.md").write_text(
        "# Scenario summary (field error: PS onboard-model field minus IGRF truth at the true "
        "position, vector, nT; includes the ephemeris time offset where one is injected; "
        "MF-truth: raw TAM |B| minus true |B|, incl. torque-rod contamination)\n\n" + text
    )
    print(text)


if __name__ == "__main__":
    main()
