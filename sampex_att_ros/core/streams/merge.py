"""Time-ordered merge of several record streams, the order in which estimators see samples.

Estimators that run sample by sample (the RTSF, the ground correction) take their
inputs in nondecreasing stamp order across streams; samples with equal stamps come
in the order of the estimator's input list (e.g. ``("ps", "fss", "tam")``: the
ephemeris first, then the sunline, then the field), then in sample order.  The batch
path and the node both deliver in this order, so their outputs are equal.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from typing import Any, TypeVar

import numpy as np

__all__ = ["take", "time_ordered"]

R = TypeVar("R")


def time_ordered(streams: Mapping[str, Any], order: Sequence[str]) -> Iterator[tuple[str, int]]:
    """``(stream name, sample index)`` of every sample of ``streams`` in delivery order.

    ``streams`` maps names to records (anything with a ``t_s`` (N,) array; None or a
    missing name: no samples); ``order`` ranks the names for equal stamps.  Samples
    with non-finite stamps are skipped (the stamp filters count them).
    """
    names, idx, ts, ranks = [], [], [], []
    for name in order:
        rec = streams.get(name)
        if rec is None:
            continue
        t = np.asarray(rec.t_s, dtype=np.float64)
        keep = np.flatnonzero(np.isfinite(t))
        names.append(name)
        idx.append(keep)
        ts.append(t[keep])
        ranks.append(np.full(keep.shape[0], len(names) - 1))
    if not names:
        return
    t_all = np.concatenate(ts)
    stream_all = np.concatenate(ranks)
    i_all = np.concatenate(idx)
    for k in np.lexsort((i_all, stream_all, t_all)):
        yield names[int(stream_all[k])], int(i_all[k])


def take(record: R, i: int) -> R:
    """The one-sample record of sample ``i`` (same type, arrays of first axis 1)."""
    return record.select(slice(i, i + 1))  # type: ignore[attr-defined, no-any-return]
