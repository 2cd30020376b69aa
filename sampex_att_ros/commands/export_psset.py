"""``sampex-att export-psset``: the Data Center PS-set text file of a bag or MDF directory.

    sampex-att export-psset BAG_OR_DIR --out DIR [--first-orbit N] [--overwrite]

Writes ``DIR/PSSet_6sec_<YYYYDDD>_<YYYYDDD>.txt`` (one file for the span of the
input; :mod:`sampex_att_ros.io.psset`): ephemeris, field-line (IRBEM) and dipole
columns from the PS sets, and the attitude columns (direction cosines, pitch,
zenith, azimuth, Att_Flag) from the ground correction: the input's own
/ground/attitude when it has one (a ``replay`` or ``process`` output), else the
ground correction run on the input here (``--params`` as for ``process``).  The
header says which.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..pipeline.export_psset import PsSetExport

__all__ = ["DEFAULT_WORKERS", "add_parser", "print_export", "run"]


#: IRBEM traces dominate the export (bench/psset_export.py): one process per CPU, at most 4.
DEFAULT_WORKERS = max(1, min(4, os.cpu_count() or 1))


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
        default=DEFAULT_WORKERS,
        help=f"processes for the IRBEM field-line columns (default {DEFAULT_WORKERS}: this machine's "
             "CPUs, at most 4; the output does not depend on it)",
    )
    p.add_argument("--params", metavar="FILE", type=Path, action="append", default=[],
                   help="params file of the ground_correction node (when the correction is run here)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing file of the same name")
    p.set_defaults(run=run)
    return p


def run(args: argparse.Namespace) -> int:
    from ..io.sources import open_source
    from ..pipeline.export_psset import export_source

    with open_source(args.source) as src:
        res = export_source(src, args.out, first_orbit=args.first_orbit, workers=args.workers,
                            params=args.params, overwrite=args.overwrite)
    print_export(res)
    return 0


def print_export(res: PsSetExport) -> None:
    """The lines ``export-psset`` prints of an export (``replay`` prints them too)."""
    parts = ", ".join(f"{k} {v:.2f} s" for k, v in res.seconds.items())
    print(f"wrote {res.path} ({res.records} records) in {res.elapsed_s:.2f} s ({parts})")
    if res.attitude_records:
        print(f"attitude columns: {res.attitude_source} ({res.attitude_records} records)")
    else:
        print(f"attitude columns: fill (the {res.attitude_source} gave no record)")
