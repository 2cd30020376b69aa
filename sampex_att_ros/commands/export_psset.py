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
import time
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "run"]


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
    from ..io.psset import PsSetError
    from ..io.telemetry_bag import read_streams
    from ..product.export import export_psset

    streams = read_streams(args.source, ["ps", "ground_attitude"])
    ps = streams.get("ps")
    if ps is None or len(ps) == 0:
        raise PsSetError(f"{args.source}: no PS sets (/sampex/ephemeris): nothing to export")
    attitude = streams.get("ground_attitude")
    how = f"/ground/attitude of {args.source.name}"
    if attitude is None:
        from ..estimators import load_estimator
        from ..pipeline.process import configs_from_params_files, run_estimators

        ground = load_estimator("ground_correction")
        configs = configs_from_params_files([ground], args.params)
        outputs, _ = run_estimators(args.source, [ground], configs)
        attitude = outputs[ground.name]["ground_attitude"]
        how = f"ground correction (sampex_att_ros {ground.name}) run on {args.source.name}"
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    path, res = export_psset(
        args.out,
        ps,
        attitude,
        first_orbit=args.first_orbit,
        source=args.source.name,
        attitude_source=how,
        overwrite=args.overwrite,
        workers=args.workers,
    )
    parts = ", ".join(f"{k} {v:.2f} s" for k, v in res.seconds.items())
    print(f"wrote {path} ({len(ps)} records) in {time.perf_counter() - t0:.2f} s ({parts})")
    if len(attitude):
        print(f"attitude columns: {how} ({len(attitude)} records)")
    else:
        print(f"attitude columns: fill (the {how} gave no record)")
    return 0
