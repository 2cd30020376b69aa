"""Physics table of every shipped scenario (seed 000 sections 1, 3, 5-7, Appendix A).

Per scenario (full duration unless ``--hours``): PS sets per UTC day (seed 000 section 3:
14,400 on a full day), the ram angle of the boresight (minimum, and the fraction of time
within 90 deg of ram: the ORR/MORR ram constraint of section 1), the sun angle off body
+Y (median and p95), the Table 1 flags the scenario can produce (from the truth labels of
sim.flag_labels), bad quaternions, AS-only gaps, early spin AS sets, Table A1 spin
transitions, coast fraction, the RS-set jitter count (truth stream), the MDF attitude
error in the PS sets (angle between the MDF quaternion and the truth at the PS time,
median and p95: what the ground correction replaces) and the simulation time.

Run: python bench/scenario_table.py [--hours H] [names...]
Writes bench/results/scenario_table.json and bench/results/scenario_table.md.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from sampex_att_ros.core.astro.timescale import SECONDS_PER_DAY
from sampex_att_ros.core.streams.truth import (
    KIND_AS_EARLY,
    KIND_AS_GAP,
    KIND_BAD_QUATERNION,
    KIND_SPIN_TRANSITION,
)
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.pointing_laws import body_axis_gei
from sampex_att_ros.sim.scenarios import load_scenario, scenario_names

RESULTS = Path(__file__).resolve().parent / "results"


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    c = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.asarray(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=None)
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    for name in args.names or scenario_names():
        sc = load_scenario(name)
        start = time.perf_counter()
        day = simulate(sc, hours=args.hours)
        elapsed = time.perf_counter() - start
        tr = day.truth
        days = np.floor(day.ps.t_s / SECONDS_PER_DAY)
        full_days = [d for d in np.unique(days)
                     if day.t_start_s <= d * SECONDS_PER_DAY and (d + 1) * SECONDS_PER_DAY <= day.t_end_s]
        ps_per_full_day = [int(np.sum(days == d)) for d in full_days]
        # truth velocity at the truth times from the PS ephemeris (6 s, interpolated)
        v = np.stack([np.interp(tr.t_s, day.ps.t_s, day.ps.v_gei_mps[:, k]) for k in range(3)], axis=1)
        ram = _angle_deg(body_axis_gei(tr.q_gei_body, 2), v)
        sun = np.stack([np.interp(tr.t_s, day.ps.t_s, day.ps.sun_gei[:, k]) for k in range(3)], axis=1)
        sun_off_y = _angle_deg(body_axis_gei(tr.q_gei_body, 1), sun)
        kinds = [e.kind for e in day.events]
        ok = np.all(np.isfinite(day.ps.q_mdf_gei_body), axis=1)
        slerp = Slerp(tr.t_s, Rotation.from_quat(tr.q_gei_body))
        inside = ok & (day.ps.t_s >= tr.t_s[0]) & (day.ps.t_s <= tr.t_s[-1])
        mdf_err = np.rad2deg(
            (Rotation.from_quat(day.ps.q_mdf_gei_body[inside]).inv() * slerp(day.ps.t_s[inside])).magnitude()
        )
        flags = sorted(int(f) for f in np.unique(day.flag_labels))
        rows.append(
            {
                "scenario": name,
                "hours": (day.t_end_s - day.t_start_s) / 3600.0,
                "ps_per_full_day": ps_per_full_day,
                "ram_angle_min_deg": float(ram.min()),
                "ram_within_90_fraction": float(np.mean(ram < 90.0)),
                "sun_off_y_median_deg": float(np.median(sun_off_y)),
                "sun_off_y_p95_deg": float(np.percentile(sun_off_y, 95)),
                "flags": flags,
                "bad_quaternions": kinds.count(KIND_BAD_QUATERNION),
                "as_only_gaps": kinds.count(KIND_AS_GAP),
                "early_spin_as_sets": kinds.count(KIND_AS_EARLY),
                "spin_transitions": kinds.count(KIND_SPIN_TRANSITION),
                "coast_fraction": float(np.mean(day.acs.coast)),
                "rs_jittered": int(np.sum(day.rs_truth.jitter_s != 0)) if day.rs_truth is not None else 0,
                "mdf_error_median_deg": float(np.median(mdf_err)) if mdf_err.size else float("nan"),
                "mdf_error_p95_deg": float(np.percentile(mdf_err, 95)) if mdf_err.size else float("nan"),
                "simulate_s": elapsed,
            }
        )
        print(f"{name}: {elapsed:.1f} s", flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "scenario_table.json").write_text(json.dumps(rows, indent=2) + "\n")
    md = [
        "| scenario | hours | PS / full day | ram min deg | ram < 90 deg | sun off +Y median deg "
        "| p95 deg | Table 1 flags (truth labels) | bad q | AS-only gaps | early spin AS "
        "| spin transitions | coast | RS jitter | MDF att err median deg | p95 deg | sim s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(
            f"| {r['scenario']} | {r['hours']:.1f} | {','.join(map(str, r['ps_per_full_day'])) or '-'} "
            f"| {r['ram_angle_min_deg']:.1f} | {r['ram_within_90_fraction']:.3f} "
            f"| {r['sun_off_y_median_deg']:.2f} | {r['sun_off_y_p95_deg']:.2f} "
            f"| {' '.join(map(str, r['flags']))} | {r['bad_quaternions']} | {r['as_only_gaps']} "
            f"| {r['early_spin_as_sets']} | {r['spin_transitions']} | {r['coast_fraction']:.3f} "
            f"| {r['rs_jittered']} | {r['mdf_error_median_deg']:.2f} | {r['mdf_error_p95_deg']:.1f} "
            f"| {r['simulate_s']:.1f} |"
        )
    text = "\n".join(md) + "\n"
    (RESULTS / "scenario_table.md").write_text(
        "# Scenario physics table (ram angle: boresight +Z from the velocity; sun off +Y: "
        "truth; flags: the Table 1 flags the truth labels give; MDF att err: MDF PS-set "
        "attitude vs truth)\n\n" + text
    )
    print(text)


if __name__ == "__main__":
    main()
