"""``sampex-att export-psset``: the Data Center PS-set text file of a bag or MDF directory.

    sampex-att export-psset BAG_OR_DIR --out DIR [--first-orbit N] [--overwrite]

Writes ``DIR/PSSet_6sec_<YYYYDDD>_<YYYYDDD>.txt`` (one file for the span of the
input; :mod:`sampex_att_ros.io.psset`): ephemeris, field-line (IRBEM) and dipole
columns from the PS sets.  The ground-corrected attitude is not produced by this
command yet: the attitude columns are the fill value and the header says so
(:func:`sampex_att_ros.product.export.export_psset` takes a GroundAttitude when
one is available).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p: argparse.ArgumentParser = sub.add_parser(
        "export-psset",
        help="write the Data Center PS-set text file (72 columns) of a bag or MDF directory",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("source", metavar="BAG_OR_DIR", type=Path, help="telemetry bag or MDF set-table directory")
    p.add_argument(
        "--out", metavar="DIR", type=Path, required=True, help="output directory (created if missing)"
    )
    p.add_argument(
        "--first-orbit",
        metavar="N",
        type=int,
        default=None,
        help="orbit number of the first record (default: Orbit_Number is fill)",
    )
    p.add_argument(
        "--workers",
        metavar="N",
        type=int,
        default=1,
        help="processes for the IRBEM field-line columns (default 1)",
    )
    p.add_argument("--overwrite", action="store_true", help="replace an existing file of the same name")
    p.set_defaults(run=run)
    return p


def run(args: argparse.Namespace) -> int:
    from ..io.psset import PsSetError
    from ..product.export import export_psset
    from ._inputs import read_streams

    streams = read_streams(args.source, ["ps"])
    if streams.ps is None or len(streams.ps) == 0:
        raise PsSetError(f"{args.source}: no PS sets (/sampex/ephemeris): nothing to export")
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    path, res = export_psset(
        args.out,
        streams.ps,
        None,
        first_orbit=args.first_orbit,
        source=args.source.name,
        overwrite=args.overwrite,
        workers=args.workers,
    )
    parts = ", ".join(f"{k} {v:.2f} s" for k, v in res.seconds.items())
    print(f"wrote {path} ({len(streams.ps)} records) in {time.perf_counter() - t0:.2f} s ({parts})")
    print("attitude columns: fill (no ground-corrected attitude in this input)")
    return 0
