"""``sampex-att process``: every estimator over a telemetry bag, without ROS.

    sampex-att process BAG --out BAG2 [--acs-params FILE] [--no-gating] [--storage mcap|sqlite3]

Writes BAG2 with every message of BAG plus /acs/attitude and /acs/status
(the onboard ACS, identical to what the ``acs_triad`` node publishes on a
replay of BAG), then prints counts per topic and the ACS figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..io.bags import STORAGES

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p: argparse.ArgumentParser = sub.add_parser(
        "process",
        help="run the estimators over a bag without ROS and write a new bag",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("bag", metavar="BAG", type=Path, help="input telemetry bag")
    p.add_argument("--out", metavar="BAG2", type=Path, required=True, help="bag to create (must not exist)")
    p.add_argument("--acs-params", metavar="FILE", type=Path, default=None,
                   help="ROS params file with acs_triad parameters, e.g. config/acs_triad.yaml "
                        "(default: built-in defaults; unknown keys and wrong types are errors)")
    p.add_argument("--no-gating", action="store_true", help="ACS: solve TRIAD even near co-alignment")
    p.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="bag storage (default mcap)")
    p.set_defaults(run=run)
    return p


def run(args: argparse.Namespace) -> int:
    from ..core.acs.processor import AcsConfig
    from ..pipeline.process import acs_config_from_params_file, process_bag

    config = AcsConfig() if args.acs_params is None else acs_config_from_params_file(args.acs_params)
    if args.no_gating:
        config = dataclasses.replace(config, gating_enabled=False)
    t0 = time.perf_counter()
    res = process_bag(args.bag, args.out, acs_config=config, storage=args.storage)
    elapsed = time.perf_counter() - t0
    for topic, n in sorted(res.counts.items()):
        print(f"{topic:24s} {n}")
    acs = res.acs
    live = ~acs.dropped
    coast = float(np.mean(acs.coast[live])) if live.any() else float("nan")
    coast_sun_b = float(np.mean(acs.coast_sun_b[live])) if live.any() else float("nan")
    rejected = {k: int(v) for k, v in res.acs_counters.items()
                if ("dropped" in k or "rejected" in k or "bad" in k) and v}
    print(f"acs: {int(live.sum())} samples, {int(acs.emit.sum())} AS sets, no solution "
          f"{100 * coast:.1f}% (coast mode on sun-B {100 * coast_sun_b:.1f}%)"
          + (f", rejected {rejected}" if rejected else ""))
    print(f"wrote {args.out} in {elapsed:.2f} s")
    return 0
