"""Streaming pairing of FSS, TAM and PS sets for the onboard ACS.

Each TAM sample is paired with

- the latest FSS sample at or before its time, if not older than
  ``fss_max_age_s`` (older, or none: the sunline is not measured; a sample
  flagged sun-present whose vector is non-finite or zero counts as absent), and
- the modelled sun and field interpolated between the two PS sets that bracket
  it (:func:`~sampex_att_ros.core.streams.ps_interp.interpolate_model`; outside PS
  coverage: no model, reason NO_EPHEMERIS),

and then run through :class:`~sampex_att_ros.core.acs.processor.AcsProcessor`.

The same object serves the batch path (:func:`~sampex_att_ros.core.acs.processor.acs_from_streams`
adds whole streams and flushes) and the ``acs_triad`` node (adds messages as
they arrive).  A TAM sample is processed as soon as the pairing can no longer
change: when some PS set at or after its time and some FSS sample at or after
its time have arrived.  :meth:`AcsStream.flush` processes the rest with what has
arrived, which is the batch rule.  Every stream arrives in stamp order, so the
pairing of a sample is final once both streams have reached its time: streaming
and batch give identical outputs whatever the interleaving of the topics.  For a
live graph whose FSS or PS stream may fall silent, ``max_wait_s > 0`` also
releases a sample once the TAM stream's latest accepted stamp is more than
``max_wait_s`` beyond it, with whatever has arrived; that trades the equality
for bounded latency.  (The wait is judged on the TAM stream, not on whichever
stream is ahead: a subscriber that drains one topic's backlog faster than
another's must not release samples early.)

Each input stream is read in arrival order and checked with
:class:`~sampex_att_ros.core.streams.stamps.StampFilter`: a sample whose stamp is not
later than the latest accepted one of its stream (duplicate or out of order),
not finite, or an unconfirmed jump of more than ``max_time_jump_s`` ahead, is
dropped and counted (a TAM sample keeps its output row, marked dropped); PS
sets with non-finite or zero sun or field vectors are dropped and counted.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sampex_att_ros.core.acs.processor import AcsConfig, AcsOutput, AcsProcessor
from sampex_att_ros.core.streams.ps_interp import interpolate_model
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples
from sampex_att_ros.core.streams.stamps import DUPLICATE, KEEP, OUT_OF_ORDER, PENDING, TIME_JUMP, StampFilter

__all__ = ["AcsStream", "run_streams"]

_EMPTY_PS: tuple[NDArray[np.float64], ...] = (
    np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
_EMPTY_FSS: tuple[NDArray[np.float64], ...] = (np.zeros(0), np.zeros(0), np.zeros((0, 3)))
_EMPTY_TAM: tuple[NDArray[np.float64], ...] = (np.zeros(0), np.zeros((0, 3)))


class _Buffer:
    """Append-only columns with amortised growth and front pruning."""

    def __init__(self, widths: dict[str, tuple[int, ...]], dtypes: dict[str, type]) -> None:
        self._widths = widths
        self._dtypes = dtypes
        self._cap = 64
        self._start = 0
        self._end = 0
        self._cols: dict[str, NDArray[np.generic]] = {
            k: np.zeros((self._cap, *w), dtype=dtypes.get(k, np.float64)) for k, w in widths.items()
        }

    def __len__(self) -> int:
        return self._end - self._start

    def col(self, name: str) -> NDArray[np.generic]:
        return self._cols[name][self._start:self._end]

    def extend(self, **cols: NDArray[np.generic]) -> None:
        m = next(iter(cols.values())).shape[0]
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
        for k, v in cols.items():
            self._cols[k][self._end:self._end + m] = v
        self._end += m

    def drop_front(self, count: int) -> None:
        self._start += max(0, min(count, len(self)))


class AcsStream:
    """Incremental pairing + ACS; every ``add_*`` returns the newly processed samples."""

    def __init__(self, config: AcsConfig | None = None) -> None:
        self.config = config if config is not None else AcsConfig()
        self.processor = AcsProcessor(self.config)
        jump = self.config.max_time_jump_s
        self._ps = _Buffer({"t": (), "sun": (3,), "b": (3,), "ecl": ()}, {"ecl": np.bool_})
        self._fss = _Buffer({"t": (), "present": (), "sun": (3,)}, {"present": np.bool_})
        self._tam = _Buffer({"t": (), "b": (3,), "jump": ()}, {"jump": np.bool_})
        self._ps_filter = StampFilter(max_jump_s=jump)
        self._fss_filter = StampFilter(max_jump_s=jump)
        self._tam_filter = StampFilter(max_jump_s=jump)
        # rows whose stamp is a time-jump candidate not yet confirmed (:mod:`.stamps`)
        self._ps_hold: tuple[NDArray[np.float64], ...] = _EMPTY_PS
        self._fss_hold: tuple[NDArray[np.generic], ...] = _EMPTY_FSS
        self._tam_hold: tuple[NDArray[np.float64], ...] = _EMPTY_TAM
        self._ps_first = np.inf
        self._counts = {
            "ps_received": 0, "ps_dropped_duplicate": 0, "ps_dropped_out_of_order": 0,
            "ps_dropped_bad": 0, "ps_dropped_time_jump": 0, "fss_received": 0,
            "fss_dropped_duplicate": 0, "fss_dropped_out_of_order": 0, "fss_dropped_bad_stamp": 0,
            "fss_dropped_time_jump": 0, "fss_bad_vector": 0, "tam_received": 0,
        }

    @property
    def _ps_last(self) -> float:
        return self._ps_filter.last

    @property
    def _fss_last(self) -> float:
        return self._fss_filter.last

    # ----------------------------------------------------------------- inputs
    def add_ps(
        self,
        ps: PsSets | None = None,
        *,
        t_s: ArrayLike | None = None,
        sun_gei: ArrayLike | None = None,
        b_model_gei_T: ArrayLike | None = None,
        in_eclipse: ArrayLike | None = None,
    ) -> AcsOutput:
        """Add PS sets (a record, or the arrays t_s (N,), sun_gei (N, 3), b_model_gei_T (N, 3) T,
        in_eclipse (N,))."""
        if ps is not None:
            t, sun, b, ecl = ps.t_s, ps.sun_gei, ps.b_model_gei_T, ps.in_eclipse
        else:
            t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
            sun = np.asarray(sun_gei, dtype=np.float64).reshape(-1, 3)
            b = np.asarray(b_model_gei_T, dtype=np.float64).reshape(-1, 3)
            ecl = np.atleast_1d(np.asarray(in_eclipse, dtype=bool))
        good = (np.all(np.isfinite(sun), axis=1) & np.any(sun != 0.0, axis=1)
                & np.all(np.isfinite(b), axis=1) & np.any(b != 0.0, axis=1) & np.isfinite(t))
        c = self._counts
        c["ps_received"] += int(t.shape[0])
        c["ps_dropped_bad"] += int(np.count_nonzero(~good))
        self._add_ps_rows(final=False, rows=(t[good], sun[good], b[good], ecl[good].astype(np.float64)))
        return self._advance(final=False)

    def _add_ps_rows(self, *, final: bool, rows: tuple[NDArray[np.float64], ...]) -> None:
        t, sun, b, ecl = (np.concatenate([h, r]) for h, r in zip(self._ps_hold, rows, strict=True))
        codes = self._ps_filter.classify(t, final=final)
        self._ps_hold = tuple(a[codes == PENDING] for a in (t, sun, b, ecl))
        c = self._counts
        c["ps_dropped_duplicate"] += int(np.count_nonzero(codes == DUPLICATE))
        c["ps_dropped_out_of_order"] += int(np.count_nonzero(codes == OUT_OF_ORDER))
        c["ps_dropped_time_jump"] += int(np.count_nonzero(codes == TIME_JUMP))
        keep = codes == KEEP
        if np.any(keep):
            self._ps.extend(t=t[keep], sun=sun[keep], b=b[keep], ecl=ecl[keep] != 0.0)
            self._ps_first = min(self._ps_first, float(t[keep][0]))

    def add_fss(
        self,
        fss: FssSamples | None = None,
        *,
        t_s: ArrayLike | None = None,
        sun_present: ArrayLike | None = None,
        sun_body: ArrayLike | None = None,
    ) -> AcsOutput:
        """Add FSS samples (a record, or t_s (N,), sun_present (N,), sun_body (N, 3) unit body)."""
        if fss is not None:
            t, present, sun = fss.t_s, fss.sun_present, fss.sun_body
        else:
            t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
            present = np.atleast_1d(np.asarray(sun_present, dtype=bool))
            sun = np.asarray(sun_body, dtype=np.float64).reshape(-1, 3)
        finite = np.isfinite(t)
        ok_vec = np.all(np.isfinite(sun), axis=1) & np.any(sun != 0.0, axis=1)
        c = self._counts
        c["fss_received"] += int(t.shape[0])
        c["fss_dropped_bad_stamp"] += int(np.count_nonzero(~finite))
        flag = (present & ok_vec).astype(np.float64) + 2.0 * (present & ~ok_vec)
        self._add_fss_rows(final=False, rows=(t[finite], flag[finite], sun[finite]))
        return self._advance(final=False)

    def _add_fss_rows(self, *, final: bool, rows: tuple[NDArray[np.generic], ...]) -> None:
        t, flag, sun = (np.concatenate([h, r]) for h, r in zip(self._fss_hold, rows, strict=True))
        codes = self._fss_filter.classify(t, final=final)
        self._fss_hold = tuple(a[codes == PENDING] for a in (t, flag, sun))
        c = self._counts
        c["fss_dropped_duplicate"] += int(np.count_nonzero(codes == DUPLICATE))
        c["fss_dropped_out_of_order"] += int(np.count_nonzero(codes == OUT_OF_ORDER))
        c["fss_dropped_time_jump"] += int(np.count_nonzero(codes == TIME_JUMP))
        keep = codes == KEEP
        c["fss_bad_vector"] += int(np.count_nonzero(keep & (flag == 2.0)))
        if np.any(keep):
            self._fss.extend(t=t[keep], present=flag[keep] == 1.0, sun=sun[keep])

    def add_tam(
        self, tam: TamSamples | None = None, *, t_s: ArrayLike | None = None,
        b_body_T: ArrayLike | None = None,
    ) -> AcsOutput:
        """Add TAM samples (a record, or t_s (N,), b_body_T (N, 3) T body)."""
        if tam is not None:
            t, b = tam.t_s, tam.b_body_T
        else:
            t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
            b = np.asarray(b_body_T, dtype=np.float64).reshape(-1, 3)
        self._counts["tam_received"] += int(t.shape[0])
        self._add_tam_rows(final=False, rows=(t, b))
        return self._advance(final=False)

    def _add_tam_rows(self, *, final: bool, rows: tuple[NDArray[np.float64], ...]) -> None:
        t, b = (np.concatenate([h, r]) for h, r in zip(self._tam_hold, rows, strict=True))
        codes = self._tam_filter.classify(t, final=final)
        pending = codes == PENDING
        self._tam_hold = (t[pending], b[pending])
        done = ~pending
        self._tam.extend(t=t[done], b=b[done], jump=codes[done] == TIME_JUMP)

    def flush(self) -> AcsOutput:
        """Process every pending TAM sample with the data received so far (end of replay).

        Unconfirmed time-jump candidates (:mod:`.stamps`) are dropped first.
        """
        self._add_ps_rows(final=True, rows=_EMPTY_PS)
        self._add_fss_rows(final=True, rows=_EMPTY_FSS)
        self._add_tam_rows(final=True, rows=_EMPTY_TAM)
        return self._advance(final=True)

    # ----------------------------------------------------------------- state
    @property
    def pending(self) -> int:
        """TAM samples waiting for FSS or PS data at or after their time (or for a stamp check)."""
        return len(self._tam) + int(self._tam_hold[0].shape[0])

    @property
    def counters(self) -> dict[str, float]:
        """Input-side counts merged with :attr:`AcsProcessor.counters`."""
        out: dict[str, float] = dict(self._counts)
        out.update(self.processor.counters)
        return out

    # ----------------------------------------------------------------- core
    def _advance(self, *, final: bool) -> AcsOutput:
        n = len(self._tam)
        if n == 0:
            return AcsOutput.empty()
        t = np.asarray(self._tam.col("t"), dtype=np.float64)
        jump = np.asarray(self._tam.col("jump"), dtype=bool)
        if final:
            ready = n
        else:
            # A sample is ready once both streams have reached its time, or once the TAM
            # stream has advanced max_wait_s beyond it (a silent FSS or PS stream must not
            # hold the ACS back for ever); samples are processed in arrival order, so take
            # the longest ready prefix.
            with np.errstate(invalid="ignore"):
                ok = ~np.isfinite(t) | jump | ((t <= self._ps_last) & (t <= self._fss_last))
                if self.config.max_wait_s > 0.0:
                    ok |= self._tam_filter.last - t > self.config.max_wait_s
            ready = n if bool(np.all(ok)) else int(np.argmin(ok))
        if ready == 0:
            return AcsOutput.empty()
        t = t[:ready].copy()
        jump = jump[:ready].copy()
        b = np.asarray(self._tam.col("b"), dtype=np.float64)[:ready].copy()
        self._tam.drop_front(ready)
        cfg = self.config

        ps_t = np.asarray(self._ps.col("t"), dtype=np.float64)
        sun_m, b_m, ecl, valid = interpolate_model(
            ps_t, np.asarray(self._ps.col("sun"), dtype=np.float64),
            np.asarray(self._ps.col("b"), dtype=np.float64),
            np.asarray(self._ps.col("ecl"), dtype=bool), t, max_gap_s=cfg.ps_max_gap_s,
        )
        fss_t = np.asarray(self._fss.col("t"), dtype=np.float64)
        j = np.searchsorted(fss_t, t, side="right") - 1
        jc = np.clip(j, 0, max(len(fss_t) - 1, 0))
        if len(fss_t):
            fresh = (j >= 0) & (t - fss_t[jc] <= cfg.fss_max_age_s)
            present = fresh & np.asarray(self._fss.col("present"), dtype=bool)[jc]
            sun_b = np.asarray(self._fss.col("sun"), dtype=np.float64)[jc]
        else:
            present = np.zeros(ready, dtype=bool)
            sun_b = np.zeros((ready, 3))
        with np.errstate(invalid="ignore"):
            started = t >= self._ps_first
        out = self.processor.process(
            t_s=t, sun_body=sun_b, sun_present=present, b_body_T=b, sun_model_gei=sun_m,
            b_model_gei_T=b_m, in_eclipse=ecl, model_valid=valid, ephemeris_started=started,
            time_jump=jump,
        )
        self._prune()
        return out

    def _prune(self) -> None:
        """Forget FSS and PS entries that no future (later-stamped) TAM sample can use."""
        last = self.processor.last_t_s
        if not np.isfinite(last):
            return
        for buf in (self._fss, self._ps):
            if len(buf) > 256:
                bt = np.asarray(buf.col("t"), dtype=np.float64)
                k = int(np.searchsorted(bt, last, side="right")) - 1  # last entry <= last
                buf.drop_front(k)


def run_streams(
    fss: FssSamples | None, tam: TamSamples, ps: PsSets | None, config: AcsConfig | None = None
) -> tuple[AcsOutput, dict[str, float]]:
    """Whole streams through one :class:`AcsStream` (PS, then FSS, then TAM, then flush).

    The batch path; returns the output rows (one per TAM sample) and the counters.
    A missing FSS or PS stream (None) is treated as empty.
    """
    stream = AcsStream(config)
    parts = []
    if ps is not None:
        parts.append(stream.add_ps(ps))
    if fss is not None:
        parts.append(stream.add_fss(fss))
    parts += [stream.add_tam(tam), stream.flush()]
    return AcsOutput.concat(parts), stream.counters
