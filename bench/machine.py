"""The machine reference of the speed benches: how fast this machine runs plain Python now.

A shared machine's speed drifts (seen: from 100 to 400 ns per iteration of the loop below
within an hour).  The speed benches print this figure beside their own,
measured before and after their runs, so that figures from different runs or machines can
be compared: a figure scales with it.
"""

from __future__ import annotations

import statistics
import time


def reference_ns_per_iteration(repeats: int = 5, iterations: int = 1_000_000) -> float:
    """Median over ``repeats`` of the nanoseconds per iteration of ``acc += i * 0.5``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        acc = 0.0
        for i in range(iterations):
            acc += i * 0.5
        times.append((time.perf_counter() - t0) / iterations * 1e9)
    return statistics.median(times)
