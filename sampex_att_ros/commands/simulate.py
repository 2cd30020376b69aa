"""``sampex-att simulate``: a simulated telemetry day (with truth) to a bag and MDF tables.

    sampex-att simulate --scenario NAME --out BAG [--seed N] [--hours H]
                        [--mdf DIR] [--storage mcap|sqlite3]
    sampex-att simulate --list

Runs :func:`sampex_att_ros.sim.engine.simulate`, writes every stream of the
contract (FSS, TAM, wheel, MTA, PS, RS, AS sets, /truth/state, /truth/event) to
BAG and, with ``--mdf``, the MDF-style set tables to DIR, then prints counts per
topic, the coast fraction and the elapsed time.  An existing BAG, or an MDF
directory that is not a directory, is not empty or cannot be created, is
refused before anything runs (errors start with "bag ..." / "MDF directory
..."); if writing fails half way, the bag and the MDF directory this command
created are removed again.
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..io.bags import STORAGES
from ..io.errors import BagError, MdfError

__all__ = ["add_parser", "run"]


def _known_scenarios() -> list[str]:
    from ..sim.scenarios import scenario_names

    try:
        return scenario_names()
    except Exception:  # the help text must not fail
        return []


def add_parser(sub: Any) -> argparse.ArgumentParser:
    names = ", ".join(_known_scenarios()) or "none found"
    p: argparse.ArgumentParser = sub.add_parser(
        "simulate",
        help="simulate a telemetry span with truth and write it to a bag",
        description="Simulate a scenario (with truth) and write every telemetry stream to a bag, "
        "optionally also as MDF-style set tables.",
    )
    p.add_argument("--scenario", metavar="NAME", help=f"scenario name or YAML file (known: {names})")
    p.add_argument("--out", metavar="BAG", type=Path, help="bag to create (must not exist)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's)")
    p.add_argument("--hours", type=float, default=None, help="simulate only the first H hours")
    p.add_argument(
        "--mdf", metavar="DIR", type=Path, default=None, help="also write MDF-style set tables to DIR"
    )
    p.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="bag storage (default mcap)")
    p.add_argument("--list", action="store_true", help="list the known scenarios and exit")
    p.set_defaults(run=run)
    return p


def _coast_fraction(day: Any) -> float:
    coast = np.asarray(day.acs.coast, dtype=bool) if getattr(day, "acs", None) is not None else None
    if coast is None or coast.size == 0:
        coast = np.asarray(day.truth.acs_coast, dtype=bool)
    return float(coast.mean()) if coast.size else float("nan")


def _prepare_mdf_dir(mdf: Path) -> Path | None:
    """Check (and create) the MDF directory before anything runs.

    Returns the topmost directory created here (to remove on failure), or None.
    """
    if mdf.is_symlink() and not mdf.exists():
        raise MdfError(f"MDF directory {mdf}: is a dangling symbolic link")
    if mdf.exists():
        if not mdf.is_dir():
            raise MdfError(f"MDF directory {mdf}: exists and is not a directory")
        if any(mdf.iterdir()):
            raise MdfError(f"MDF directory {mdf}: already exists and is not empty, not overwriting")
        return None
    top = mdf
    while not top.parent.exists() and top.parent != top:
        top = top.parent
    try:
        mdf.mkdir(parents=True)
    except OSError as exc:
        raise MdfError(f"MDF directory {mdf}: cannot create it: {exc.strerror or exc}") from exc
    return top


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists() or path.is_symlink():
        path.unlink(missing_ok=True)


def run(args: argparse.Namespace) -> int:
    if args.list:
        from ..sim.scenarios import load_scenario

        for name in _known_scenarios():
            print(f"{name:24s} {load_scenario(name).description}")
        return 0
    if not args.scenario or args.out is None:
        raise ValueError("--scenario and --out are required (or --list)")
    if args.hours is not None and not args.hours > 0.0:
        raise ValueError(f"--hours: expected > 0, got {args.hours}")
    out: Path = args.out
    if out.exists() or out.is_symlink():
        raise BagError(f"bag {out}: already exists, not overwriting")

    from ..io.mdf import write_mdf
    from ..io.telemetry_bag import TelemetryStreams, write_telemetry_bag
    from ..sim.engine import simulate
    from ..sim.scenarios import load_scenario

    scenario = load_scenario(args.scenario)
    mdf: Path | None = args.mdf
    mdf_created = _prepare_mdf_dir(mdf) if mdf is not None else None
    try:
        t0 = time.perf_counter()
        day = simulate(scenario, seed=args.seed, hours=args.hours)
        t_sim = time.perf_counter() - t0
        streams = TelemetryStreams.from_sim_day(day)
        tam_noise = getattr(getattr(scenario.sensors, "tam", None), "noise_T", None)
        counts = write_telemetry_bag(out, streams, storage=args.storage, tam_noise_T=tam_noise)
        mdf_files: list[Path] = []
        if mdf is not None:
            try:
                mdf_files = write_mdf(mdf, streams)
            except OSError as exc:
                raise MdfError(f"MDF directory {mdf}: cannot write the tables: {exc}") from exc
        elapsed = time.perf_counter() - t0
    except BaseException:
        _remove(out)
        if mdf_created is not None:
            _remove(mdf_created)
        raise

    span_h = (day.t_end_s - day.t_start_s) / 3600.0
    print(f"scenario {scenario.name} seed {day.seed}: {span_h:.3f} h from t = {day.t_start_s:.3f} s UTC")
    print(f"bag {out} ({args.storage}):")
    for topic, n in counts.items():
        print(f"  {topic:20s} {n:8d}")
    if args.mdf is not None:
        print(f"MDF tables: {len(mdf_files)} files in {args.mdf}")
    print(f"events: {len(day.events)}; coast fraction: {_coast_fraction(day):.3f}")
    print(f"elapsed: {elapsed:.2f} s (simulation {t_sim:.2f} s)")
    return 0
