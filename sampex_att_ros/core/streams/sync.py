"""The multi-stream synchroniser: stamp checks per stream, then release in time order.

Every estimator reads several streams (FSS, TAM, PS sets, ...) that arrive
independently: a whole day at once in batch, message by message and topic by topic,
in any interleaving, in a node.  The synchroniser makes both the same:

1. Each stream is read in arrival order through its own
   :class:`~sampex_att_ros.core.streams.stamps.StampFilter`: non-finite stamps,
   duplicates, out-of-order stamps and unconfirmed jumps of more than
   ``max_time_jump_s`` are dropped and counted (``<stream>_dropped_<reason>``); a
   candidate jump waits (``pending``) for the stream's next stamp.
2. Accepted rows are buffered per stream, as columns (:class:`ColumnBuffer`).
3. Time t is *released* once every required stream has reached t: the release
   horizon is the smallest latest-accepted stamp over the required streams
   (:meth:`Synchroniser.horizon`).  Every stream arrives in stamp order, so nothing
   at or before the horizon can still arrive: what is released is final, whatever
   the interleaving.  For a live graph whose required stream may fall silent,
   ``max_wait_s > 0`` also releases time t once some stream is more than
   ``max_wait_s`` past it, trading the equality for bounded latency.  At the end of
   the data (:meth:`Synchroniser.flush`) everything is released.
4. Clients either take released rows stream by stream (:meth:`Synchroniser.pop`,
   the onboard ACS, which pairs vectorised) or in time order across streams
   (:meth:`Synchroniser.pop_merged`: the RTSF and the ground correction), and
   keep in the buffers only what they still need: a bounded look-behind
   (:meth:`Synchroniser.keep_from`) and the look-ahead the horizon implies.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .merge import merged_order
from .stamps import (
    BAD_STAMP,
    DEFAULT_MAX_TIME_JUMP_S,
    DUPLICATE,
    KEEP,
    OUT_OF_ORDER,
    PENDING,
    TIME_JUMP,
    StampFilter,
)

__all__ = ["ColumnBuffer", "Synchroniser"]

_REASONS = {DUPLICATE: "duplicate", OUT_OF_ORDER: "out_of_order", BAD_STAMP: "bad_stamp",
            TIME_JUMP: "time_jump"}

Columns = dict[str, NDArray[np.generic]]


class ColumnBuffer:
    """Append-only columns (first axis = rows) with amortised growth and front pruning.

    Column ``"t"`` holds the stamps (float64, s); the others their per-row values.
    """

    def __init__(
        self, widths: Mapping[str, tuple[int, ...]] | None, dtypes: Mapping[str, type] | None = None
    ) -> None:
        self._cap = 64
        self._start = 0
        self._end = 0
        self._widths: dict[str, tuple[int, ...]] = {}
        self._cols: Columns = {}
        if widths is not None:
            self._allocate({"t": (), **dict(widths)}, dict(dtypes or {}))

    def _allocate(self, widths: dict[str, tuple[int, ...]], dtypes: Mapping[str, Any]) -> None:
        self._widths = widths
        self._cols = {k: np.zeros((self._cap, *w), dtype=dtypes.get(k, np.float64))
                      for k, w in widths.items()}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._cols)

    def columns(self) -> Columns:
        """Views of every column over the buffered rows."""
        return {k: v[self._start:self._end] for k, v in self._cols.items()}

    def __len__(self) -> int:
        return self._end - self._start

    def col(self, name: str) -> NDArray[np.generic]:
        """A view of column ``name`` over the buffered rows."""
        return self._cols[name][self._start:self._end]

    def t(self) -> NDArray[np.float64]:
        if not self._cols:
            return np.zeros(0)
        return self._cols["t"][self._start:self._end]  # type: ignore[return-value]

    def extend(self, cols: Mapping[str, NDArray[np.generic]]) -> None:
        """Append rows (every column of the buffer; the first call fixes them when widths were None)."""
        if not self._cols:  # widths and dtypes from the first rows given
            self._allocate({k: tuple(v.shape[1:]) for k, v in cols.items()},
                           {k: v.dtype for k, v in cols.items()})
        m = cols["t"].shape[0]
        if m == 0:
            return
        if self._end + m > self._cap:
            live = self._end - self._start
            cap = max(64, 2 * (live + m))
            for k, arr in self._cols.items():
                new = np.zeros((cap, *self._widths[k]), dtype=arr.dtype)
                new[:live] = arr[self._start:self._end]
                self._cols[k] = new
            self._cap, self._start, self._end = cap, 0, live
        for k in self._cols:
            self._cols[k][self._end:self._end + m] = cols[k]
        self._end += m

    def drop_front(self, count: int) -> None:
        self._start += max(0, min(int(count), len(self)))

    def take_front(self, count: int) -> Columns:
        """Copies of the first ``count`` rows, removed from the buffer."""
        count = max(0, min(int(count), len(self)))
        if not self._cols:
            return {"t": np.zeros(0)}
        out = {k: self._cols[k][self._start:self._start + count].copy() for k in self._cols}
        self._start += count
        return out


class _Stream:
    """One input stream: its stamp filter, the rows held for a pending jump, the buffer.

    With ``keep_rejected`` every decided row is buffered, in arrival order, with its
    stamp code in column ``"code"`` (for a client that reports every input row).
    """

    def __init__(self, widths: Mapping[str, tuple[int, ...]] | None, dtypes: Mapping[str, type],
                 max_jump_s: float, keep_rejected: bool) -> None:
        self.filter = StampFilter(max_jump_s=max_jump_s)
        self.keep_rejected = keep_rejected
        if keep_rejected and widths is not None:
            widths = {**widths, "code": ()}
            dtypes = {**dtypes, "code": np.int8}
        self.buffer = ColumnBuffer(widths, dtypes)
        self.hold: Columns = {}
        self.received = 0
        self.released_upto = -math.inf  # rows at or before this were handed out


class Synchroniser:
    """Stamp-checked, time-released buffering of named streams (see the module doc).

    ``streams`` maps each name to its column widths (``{"b": (3,)}``; ``"t"`` is
    implicit; None: taken from the first rows added) and ``dtypes`` optionally to
    column dtypes; ``required`` names the
    streams the release horizon waits for (default: all); the order of ``streams``
    ranks the names for equal stamps in :meth:`pop_merged`.  ``max_wait_s`` is
    judged on the progress of stream ``wait_on`` (default: the newest of all): a
    client driven by one stream (the ACS by its TAM samples) must not release early
    because another topic's backlog drained faster.  Streams in ``keep_rejected``
    buffer their rejected rows too (column ``"code"``, see :class:`_Stream`).
    """

    def __init__(
        self,
        streams: Mapping[str, Mapping[str, tuple[int, ...]] | None],
        *,
        dtypes: Mapping[str, Mapping[str, type]] | None = None,
        required: Sequence[str] | None = None,
        max_time_jump_s: float = DEFAULT_MAX_TIME_JUMP_S,
        max_wait_s: float = 0.0,
        wait_on: str | None = None,
        keep_rejected: Sequence[str] = (),
    ) -> None:
        dtypes = dtypes or {}
        self._streams = {n: _Stream(w, dtypes.get(n, {}), max_time_jump_s, n in keep_rejected)
                         for n, w in streams.items()}
        self.wait_on = wait_on
        self.order = tuple(streams)
        self.required = tuple(self.order if required is None else required)
        unknown = [r for r in self.required if r not in self._streams]
        if unknown:
            raise ValueError(f"required streams {unknown} are not among {list(self._streams)}")
        self.max_wait_s = float(max_wait_s)
        self.final = False
        self.counters: dict[str, float] = {}
        for n in self.order:
            self.counters[f"{n}_received"] = 0
            for reason in _REASONS.values():
                self.counters[f"{n}_dropped_{reason}"] = 0

    # -- input ------------------------------------------------------------------------------
    def add(self, name: str, cols: Mapping[str, NDArray[np.generic]]) -> None:
        """Add rows of stream ``name`` in arrival order (``cols["t"]`` (N,) stamps, s)."""
        st = self._streams[name]
        n = int(cols["t"].shape[0])
        self.counters[f"{name}_received"] += n
        st.received += n
        self._filter(name, st, cols)

    def _filter(self, name: str, st: _Stream, cols: Mapping[str, NDArray[np.generic]]) -> None:
        if st.hold and st.hold["t"].shape[0]:
            cols = {k: np.concatenate([st.hold[k], cols[k]]) for k in st.hold}
        codes = st.filter.classify(cols["t"], final=self.final)
        pending = codes == PENDING
        st.hold = {k: v[pending] for k, v in cols.items()}
        for code, reason in _REASONS.items():
            k = int(np.count_nonzero(codes == code))
            if k:
                self.counters[f"{name}_dropped_{reason}"] += k
        if st.keep_rejected:
            done = ~pending
            st.buffer.extend({**{k: v[done] for k, v in cols.items()}, "code": codes[done]})
            return
        keep = codes == KEEP
        if bool(keep.all()):
            st.buffer.extend(cols)
        elif bool(keep.any()):
            st.buffer.extend({k: v[keep] for k, v in cols.items()})

    def flush(self) -> None:
        """End of the data: decide pending jumps (unconfirmed ones are dropped), release all."""
        self.final = True
        for name, st in self._streams.items():
            if st.hold and st.hold["t"].shape[0]:
                self._filter(name, st, {k: v[:0] for k, v in st.hold.items()})

    # -- state ------------------------------------------------------------------------------
    def last(self, name: str) -> float:
        """Latest accepted stamp of stream ``name`` (-inf before the first)."""
        return self._streams[name].filter.last

    def horizon(self) -> float:
        """Everything at or before this time is final (inf after :meth:`flush`)."""
        if self.final:
            return math.inf
        h = min((self.last(n) for n in self.required), default=math.inf)
        if self.max_wait_s > 0.0:
            newest = self.last(self.wait_on) if self.wait_on else max(self.last(n) for n in self.order)
            h = max(h, newest - self.max_wait_s)
        return h

    def buffer(self, name: str) -> ColumnBuffer:
        """The accepted rows of stream ``name`` still held (released or not)."""
        return self._streams[name].buffer

    def pending(self, name: str) -> int:
        """Rows of ``name`` held for a stamp decision."""
        hold = self._streams[name].hold
        return int(hold["t"].shape[0]) if hold else 0

    # -- output -----------------------------------------------------------------------------
    def pop(self, name: str, upto_t_s: float | None = None) -> Columns:
        """Remove and return the rows of ``name`` stamped at or before ``upto_t_s`` (default: horizon)."""
        buf = self._streams[name].buffer
        upto = self.horizon() if upto_t_s is None else upto_t_s
        k = int(np.searchsorted(buf.t(), upto, side="right"))
        return buf.take_front(k)

    def pop_merged(
        self, names: Iterable[str] | None = None
    ) -> tuple[list[str], list[Columns], NDArray[np.intp], NDArray[np.intp]]:
        """The released rows of ``names`` (default: all) and their delivery order.

        Returns ``(names, columns, pos, row)``: the rows of ``names[k]`` released now are
        ``columns[k]``; row ``row[i]`` of stream ``names[pos[i]]`` is the i-th in stamp
        order, equal stamps in :attr:`order` (:func:`~.merge.merged_order`).
        """
        chosen = [n for n in self.order if names is None or n in names]
        upto = self.horizon()
        parts = [self.pop(n, upto) for n in chosen]
        pos, row = merged_order([np.asarray(p["t"], dtype=np.float64) for p in parts])
        return chosen, parts, pos, row

    def keep_from(self, name: str, t_s: float, *, at_least: int = 1) -> None:
        """Forget rows of ``name`` before the last one at or before ``t_s`` (bounded look-behind),
        keeping at least ``at_least`` rows at or before it."""
        buf = self._streams[name].buffer
        k = int(np.searchsorted(buf.t(), t_s, side="right")) - max(1, at_least)
        if k > 0:
            buf.drop_front(k)
