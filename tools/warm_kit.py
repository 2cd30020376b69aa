"""Every registered estimator over the first minutes of a bag, in this process.

Run by tools/setup.sh so that the attitude kit's compiled loops (sampex_att_ros/core/kit,
numba with ``cache=True``) are compiled once at set-up and cached beside the package: the
first ``make demo`` or ``make test`` then loads machine code instead of compiling it.
Also the harness of test/test_kit_compiled.py (``--save``: every numeric output array to
an .npz, to compare a compiled run with a ``NUMBA_DISABLE_JIT=1`` run).

Run: python tools/warm_kit.py [--bag bags/default.mcap] [--minutes 20] [--save OUT.npz]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from sampex_att_ros.core.kit import ekf
from sampex_att_ros.core.streams.feed import run_batch
from sampex_att_ros.io.registry import load_all
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.telemetry_bag import read_streams

REPO = Path(__file__).resolve().parents[1]


def run(bag: Path, minutes: float) -> dict[str, np.ndarray]:
    """Every estimator of the registry over the first ``minutes`` of ``bag`` (in the graph's
    order, each fed the outputs of those before it): ``{estimator.stream.field: array}``."""
    specs = load_all()
    produced = {n for s in specs for n in s.outputs}
    with open_source(bag) as source:
        streams = read_streams(source, sorted({n for s in specs for n in s.inputs} - produced))
    t0 = min(float(r.t_s[0]) for r in streams.values() if len(r))
    streams = {k: r.select(r.t_s < t0 + 60.0 * minutes) for k, r in streams.items()}
    arrays: dict[str, np.ndarray] = {}
    for spec in specs:
        outputs, _ = run_batch(spec, streams, spec.config())
        streams.update(outputs)
        for name, rec in outputs.items():
            for f in dataclasses.fields(rec):
                value = getattr(rec, f.name)
                if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
                    arrays[f"{spec.name}.{name}.{f.name}"] = value
    return arrays


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bag", type=Path, default=REPO / "bags" / "default.mcap")
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--save", type=Path, default=None, help="write every numeric output array to this .npz")
    args = ap.parse_args()
    t0 = time.perf_counter()
    arrays = run(args.bag, args.minutes)
    if args.save is not None:
        np.savez(args.save, **arrays)  # type: ignore[arg-type]
    kind = type(ekf.joseph_update).__name__  # CPUDispatcher compiled, function as plain Python
    print(f"{kind} {len(arrays)} arrays in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
