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
from numpy.typing import NDArray

__all__ = ["merged_order", "take", "time_ordered"]

R = TypeVar("R")


def merged_order(stamps: Sequence[NDArray[np.float64]]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """(stream position, row) of every row of the stamp arrays, in delivery order.

    Nondecreasing stamp; equal stamps by position in ``stamps`` (the input order), then
    by row.  The one ordering rule of the batch merge and of the synchroniser.
    """
    if not stamps:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    t_all = np.concatenate(stamps)
    pos = np.concatenate([np.full(t.shape[0], k, dtype=np.intp) for k, t in enumerate(stamps)])
    row = np.concatenate([np.arange(t.shape[0], dtype=np.intp) for t in stamps])
    perm = np.lexsort((row, pos, t_all))
    return pos[perm], row[perm]


def time_ordered(streams: Mapping[str, Any], order: Sequence[str]) -> Iterator[tuple[str, int]]:
    """``(stream name, sample index)`` of every sample of ``streams`` in delivery order.

    ``streams`` maps names to records (anything with a ``t_s`` (N,) array; None or a
    missing name: no samples); ``order`` ranks the names for equal stamps.  Samples
    with non-finite stamps are skipped (the stamp filters count them).
    """
    names = [n for n in order if streams.get(n) is not None]
    stamps = [np.asarray(streams[n].t_s, dtype=np.float64) for n in names]
    finite = [np.flatnonzero(np.isfinite(t)) for t in stamps]
    pos, row = merged_order([t[k] for t, k in zip(stamps, finite, strict=True)])
    for p, r in zip(pos.tolist(), row.tolist(), strict=True):
        yield names[p], int(finite[p][r])


def take(record: R, i: int) -> R:
    """The one-sample record of sample ``i`` (same type, arrays of first axis 1)."""
    return record.select(slice(i, i + 1))  # type: ignore[attr-defined, no-any-return]
