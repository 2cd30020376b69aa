"""``sampex-att simulate``: a simulated telemetry day (with truth) to a bag and MDF tables.

    sampex-att simulate --scenario NAME --out BAG [--seed N] [--hours H]
                        [--mdf DIR] [--storage mcap|sqlite3]
    sampex-att simulate --list

Runs :func:`sampex_att_ros.pipeline.simulate.simulate_to_bag` (every stream of the contract
to BAG and, with ``--mdf``, the MDF-style set tables to DIR; an existing output is refused
before anything runs), then prints counts per topic, the coast fraction and the elapsed time.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..core.scoring import coast_fraction
from ..sim.scenarios import load_scenario, scenario_names
from .cli import add_command, add_storage

__all__ = ["add_parser", "run"]


def _known_scenarios() -> list[str]:
    try:
        return scenario_names()
    except Exception:  # the help text must not fail
        return []


def add_parser(sub: Any) -> None:
    names = ", ".join(_known_scenarios()) or "none found"
    p = add_command(sub, "simulate", __doc__, run=run,
                    help="simulate a telemetry span with truth and write it to a bag")
    p.add_argument("--scenario", metavar="NAME", help=f"scenario name or YAML file (known: {names})")
    p.add_argument("--out", metavar="BAG", type=Path, help="bag to create (must not exist)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    p.add_argument("--hours", type=float, default=None, help="simulate only the first H hours")
    p.add_argument("--mdf", metavar="DIR", type=Path, default=None,
                   help="also write MDF-style set tables to DIR")
    add_storage(p)
    p.add_argument("--list", action="store_true", help="list the known scenarios and exit")


def run(args: argparse.Namespace) -> int:
    if args.list:
        for name in _known_scenarios():
            print(f"{name:24s} {load_scenario(name).description}")
        return 0
    if not args.scenario or args.out is None:
        raise ValueError("--scenario and --out are required (or --list)")
    from ..pipeline.simulate import simulate_to_bag

    res = simulate_to_bag(args.scenario, args.out, seed=args.seed, hours=args.hours, mdf=args.mdf,
                          storage=args.storage)
    day = res.day
    span_h = (day.t_end_s - day.t_start_s) / 3600.0
    print(f"scenario {res.scenario.name} seed {day.seed}: {span_h:.3f} h from t = {day.t_start_s:.3f} s UTC")
    print(f"bag {args.out} ({args.storage}):")
    for topic, n in res.counts.items():
        print(f"  {topic:20s} {n:8d}")
    if args.mdf is not None:
        print(f"MDF tables: {len(res.mdf_files)} files in {args.mdf}")
    coast = day.acs.coast if len(day.acs.coast) else day.truth.acs_coast  # the onboard ACS's, else truth's
    print(f"events: {len(day.events)}; coast fraction: {coast_fraction(coast):.3f}")
    print(f"elapsed: {res.elapsed_s:.2f} s (simulation {res.simulation_s:.2f} s)")
    return 0
