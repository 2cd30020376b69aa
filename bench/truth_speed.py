"""Speed of the truth simulator: one day at a 1 s step (median of 3 runs).

Perfect knowledge: the control laws use the truth (no ``onboard`` inputs), so this times
the dynamics and the laws alone; the closed loop with the onboard ACS estimate is in
bench/sim_speed.py.  Environment: the analytic test environment (circular 600 km, 82 deg orbit, fixed sun,
tilted dipole) so that only ``simulate_truth`` is timed.  The day mixes the laws:
ORR, MORR_RAM, MORR_NORAM (6 h each), then spin-up and spin (6 h).  Also (not timed) 6 h
of the wheel-less spin (wheel failed, rods alone: the ``reentry`` scenario's control).
Writes bench/results/truth_speed.json and bench/results/truth_speed.md.

Run: ``.venv/bin/python bench/truth_speed.py``
"""

from __future__ import annotations

import json
import math
import platform
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sampex_att_ros.sim.analytic_env import analytic_environment
from sampex_att_ros.sim.control import ControlParams
from sampex_att_ros.sim.pointing_laws import (
    SPIN_RATE_RPS,
    PointingMode,
    boresight_angle_to_rad,
    sun_angle_rad,
)
from sampex_att_ros.sim.spacecraft import DEFAULT_SPACECRAFT
from sampex_att_ros.sim.true_motion import ModeSegment, simulate_truth

RESULTS = Path(__file__).resolve().parent / "results"
H = 3600.0


def main() -> None:
    env = analytic_environment(duration_s=86400.0, dt_s=1.0, sun_gei=(0.6, -0.8, 0.1))
    t0 = float(env.t_s[0])
    modes = [
        ModeSegment(t0, PointingMode.ORR),
        ModeSegment(t0 + 6 * H, PointingMode.MORR_RAM),
        ModeSegment(t0 + 12 * H, PointingMode.MORR_NORAM),
        ModeSegment(t0 + 18 * H, PointingMode.SPIN_UP),
        ModeSegment(t0 + 20 * H, PointingMode.SPIN),
    ]
    times = []
    truth = None
    for run in range(3):
        start = time.perf_counter()
        truth = simulate_truth(env, params=DEFAULT_SPACECRAFT, modes=modes, rng=np.random.default_rng(run))
        times.append(time.perf_counter() - start)
    assert truth is not None
    n = env.t_s.size
    med = statistics.median(times)

    sun = np.degrees(sun_angle_rad(truth.q_gei_body, env.sun_gei))
    ram = np.degrees(boresight_angle_to_rad(truth.q_gei_body, env.v_gei_mps))
    t = env.t_s - t0
    settled = (t % (6 * H)) > 1800.0  # skip the first 30 min of each segment
    per_mode = {}
    for mode in (PointingMode.ORR, PointingMode.MORR_RAM, PointingMode.MORR_NORAM, PointingMode.SPIN):
        sel = (truth.mode == mode) & settled
        per_mode[mode.name] = {
            "max_sun_angle_deg": round(float(np.max(sun[sel])), 3),
            "median_sun_angle_deg": round(float(np.median(sun[sel])), 3),
        }
    for mode in (PointingMode.ORR, PointingMode.MORR_RAM, PointingMode.MORR_NORAM):
        sel = (truth.mode == mode) & settled
        wy_deg = np.degrees(truth.omega_body_rps[sel, 1])
        per_mode[mode.name]["max_abs_wy_deg_s"] = round(float(np.max(np.abs(wy_deg))), 4)
    morr_ram = truth.mode == PointingMode.MORR_RAM
    per_mode["MORR_RAM"]["min_ram_angle_deg"] = round(float(np.min(ram[morr_ram])), 3)
    per_mode["MORR_RAM"]["min_ram_angle_settled_deg"] = round(float(np.min(ram[morr_ram & settled])), 3)
    spin = (truth.mode == PointingMode.SPIN) & settled
    per_mode["SPIN"]["mean_rate_error_pct"] = round(
        100.0 * float(np.mean(truth.omega_body_rps[spin, 1]) / SPIN_RATE_RPS - 1.0), 3
    )
    # the wheel-less spin (wheel failed 2007/229): rods alone, 6 h, not timed
    env6 = analytic_environment(duration_s=6 * H, dt_s=1.0, sun_gei=(0.6, -0.8, 0.1))
    nowheel = simulate_truth(
        env6,
        params=replace(DEFAULT_SPACECRAFT, wheel_speed_nominal_rps=0.0),
        modes=[ModeSegment(float(env6.t_s[0]), PointingMode.SPIN)],
        rng=np.random.default_rng(7),
        control=ControlParams(wheel_enabled=False),
        wheel_speed0_rps=0.0,
    )
    sun6 = np.degrees(sun_angle_rad(nowheel.q_gei_body, env6.sun_gei))
    err6 = nowheel.omega_body_rps[:, 1] / SPIN_RATE_RPS - 1.0
    per_mode["SPIN_NO_WHEEL"] = {
        "max_sun_angle_deg": round(float(np.max(sun6)), 3),
        "median_sun_angle_deg": round(float(np.median(sun6)), 3),
        "mean_rate_error_pct": round(100.0 * float(np.mean(err6)), 3),
        "max_abs_rate_error_pct": round(100.0 * float(np.max(np.abs(err6))), 3),
    }
    result = {
        "what": "simulate_truth, perfect knowledge, one day, 1 s step, ORR/MORR_RAM/MORR_NORAM/SPIN_UP/SPIN",
        "steps": n,
        "runs_s": [round(x, 3) for x in times],
        "median_s": round(med, 3),
        "us_per_step": round(1e6 * med / n, 2),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "per_mode": per_mode,
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "truth_speed.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [
        "# truth_speed: simulate_truth, one day at 1 s",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| steps | {n} |",
        f"| runs (s) | {', '.join(f'{x:.2f}' for x in times)} |",
        f"| median (s) | {med:.2f} |",
        f"| per step (us) | {1e6 * med / n:.1f} |",
    ]
    for name, figures in per_mode.items():
        for key, value in figures.items():
            lines.append(f"| {name} {key} | {value} |")
    (RESULTS / "truth_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not math.isfinite(med):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
