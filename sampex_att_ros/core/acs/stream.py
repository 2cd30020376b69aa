"""Streaming pairing of FSS, TAM and PS sets for the onboard ACS.

Each TAM sample is paired with

- the latest FSS sample at or before its time, if not older than
  ``fss_max_age_s`` (older, or none: the sunline is not measured; a sample
  flagged sun-present whose vector is non-finite or zero counts as absent), and
- the modelled sun and field interpolated between the two PS sets that bracket
  it (:func:`~sampex_att_ros.core.streams.ps_interp.interpolate_model`; outside PS
  coverage: no model, reason NO_EPHEMERIS),

and then run through :class:`~sampex_att_ros.core.acs.processor.AcsProcessor`.

The same object serves the batch path (:func:`acs_from_streams` adds whole streams and
flushes) and the ``acs_triad`` node (adds messages as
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
from numpy.typing import ArrayLike

from sampex_att_ros.core.acs.config import AcsConfig
from sampex_att_ros.core.acs.processor import AcsOutput, AcsProcessor
from sampex_att_ros.core.streams.ps_interp import interpolate_model
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples
from sampex_att_ros.core.streams.stamps import KEEP, TIME_JUMP
from sampex_att_ros.core.streams.sync import Synchroniser

__all__ = ["AcsStream", "acs_from_streams", "run_streams"]

#: Stream columns held by the synchroniser (besides the stamps "t").
_COLUMNS: dict[str, dict[str, tuple[int, ...]]] = {
    "ps": {"sun": (3,), "b": (3,), "ecl": ()},
    "fss": {"present": (), "sun": (3,), "bad": ()},
    "tam": {"b": (3,)},
}
_DTYPES: dict[str, dict[str, type]] = {"ps": {"ecl": np.bool_}, "fss": {"present": np.bool_, "bad": np.bool_}}


class AcsStream:
    """Incremental pairing + ACS; every ``add_*`` returns the newly processed samples."""

    def __init__(self, config: AcsConfig | None = None) -> None:
        self.config = config if config is not None else AcsConfig()
        self.processor = AcsProcessor(self.config)
        # The horizon waits for PS and FSS; TAM rows are kept whatever their stamp code
        # (the processor reports every TAM sample, dropped ones marked); max_wait_s is
        # judged on the TAM stream.
        self.sync = Synchroniser(_COLUMNS, dtypes=_DTYPES, required=("ps", "fss"),
                                 max_time_jump_s=self.config.max_time_jump_s,
                                 max_wait_s=self.config.max_wait_s, wait_on="tam", keep_rejected=("tam",))
        self._ps_first = np.inf
        self._counts = {"ps_dropped_bad": 0, "fss_bad_vector": 0}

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
        n_bad = int(np.count_nonzero(~good))
        if n_bad:
            t, sun, b, ecl = t[good], sun[good], b[good], ecl[good]
            self._counts["ps_dropped_bad"] += n_bad
            self.sync.counters["ps_received"] += n_bad  # received, though not passed on
        self.sync.add("ps", {"t": t, "sun": sun, "b": b, "ecl": ecl})
        buf = self.sync.buffer("ps")
        if len(buf):
            self._ps_first = min(self._ps_first, float(buf.t()[0]))
        return self._advance()

    def add_fss(
        self,
        fss: FssSamples | None = None,
        *,
        t_s: ArrayLike | None = None,
        sun_present: ArrayLike | None = None,
        sun_body: ArrayLike | None = None,
    ) -> AcsOutput:
        """Add FSS samples (a record, or t_s (N,), sun_present (N,), sun_body (N, 3) unit body).

        A sample flagged sun-present whose vector is non-finite or zero counts as absent
        (``fss_bad_vector``, counted once its stamp is accepted).
        """
        if fss is not None:
            t, present, sun = fss.t_s, fss.sun_present, fss.sun_body
        else:
            t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
            present = np.atleast_1d(np.asarray(sun_present, dtype=bool))
            sun = np.asarray(sun_body, dtype=np.float64).reshape(-1, 3)
        ok_vec = np.all(np.isfinite(sun), axis=1) & np.any(sun != 0.0, axis=1)
        buf = self.sync.buffer("fss")
        before = len(buf)
        self.sync.add("fss", {"t": t, "present": present & ok_vec, "sun": sun, "bad": present & ~ok_vec})
        self._counts["fss_bad_vector"] += int(np.count_nonzero(buf.col("bad")[before:]))
        return self._advance()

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
        self.sync.add("tam", {"t": t, "b": b})
        return self._advance()

    def flush(self) -> AcsOutput:
        """Process every pending TAM sample with the data received so far (end of replay).

        Unconfirmed time-jump candidates (:mod:`~sampex_att_ros.core.streams.stamps`) are dropped first.
        """
        self.sync.flush()
        return self._advance()

    # ----------------------------------------------------------------- state
    @property
    def pending(self) -> int:
        """TAM samples waiting for FSS or PS data at or after their time (or for a stamp check)."""
        return len(self.sync.buffer("tam")) + self.sync.pending("tam")

    @property
    def counters(self) -> dict[str, float]:
        """Input-side counts merged with :attr:`AcsProcessor.counters` (TAM stamp faults are the
        processor's ``dropped_*``)."""
        out: dict[str, float] = {k: v for k, v in self.sync.counters.items()
                                 if not (k.startswith("tam_") and k != "tam_received")
                                 and k not in ("ps_dropped_bad_stamp",)}
        out.update(self._counts)
        out.update(self.processor.counters)
        return out

    # ----------------------------------------------------------------- core
    def _advance(self) -> AcsOutput:
        tam = self.sync.buffer("tam")
        n = len(tam)
        if n == 0:
            return AcsOutput.empty()
        t = tam.t()
        code = tam.col("code")
        if self.sync.final:
            ready = n
        else:
            # A sample is ready once both streams have reached its time (the synchroniser's
            # horizon, which with max_wait_s > 0 also moves once the TAM stream is that far
            # past it); rejected stamps are ready at once.  Samples are processed in arrival
            # order, so take the longest ready prefix.
            with np.errstate(invalid="ignore"):
                ok = (code != KEEP) | (t <= self.sync.horizon())
            ready = n if bool(np.all(ok)) else int(np.argmin(ok))
        if ready == 0:
            return AcsOutput.empty()
        rows = tam.take_front(ready)
        t = np.asarray(rows["t"], dtype=np.float64)
        jump = np.asarray(rows["code"] == TIME_JUMP)
        b = np.asarray(rows["b"], dtype=np.float64)
        cfg = self.config

        psb = self.sync.buffer("ps")
        ps_t = psb.t()
        sun_m, b_m, ecl, valid = interpolate_model(
            ps_t, np.asarray(psb.col("sun"), dtype=np.float64), np.asarray(psb.col("b"), dtype=np.float64),
            np.asarray(psb.col("ecl"), dtype=bool), t, max_gap_s=cfg.ps_max_gap_s,
        )
        fb = self.sync.buffer("fss")
        fss_t = fb.t()
        j = np.searchsorted(fss_t, t, side="right") - 1
        jc = np.clip(j, 0, max(len(fss_t) - 1, 0))
        if len(fss_t):
            fresh = (j >= 0) & (t - fss_t[jc] <= cfg.fss_max_age_s)
            present = fresh & np.asarray(fb.col("present"), dtype=bool)[jc]
            sun_b = np.asarray(fb.col("sun"), dtype=np.float64)[jc]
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
        for name in ("fss", "ps"):
            if len(self.sync.buffer(name)) > 256:
                self.sync.keep_from(name, last)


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


def acs_from_streams(
    fss: FssSamples, tam: TamSamples, ps: PsSets, config: AcsConfig | None = None
) -> AcsOutput:
    """THE batch path: pair each TAM sample with the latest FSS sample (not older
    than ``fss_max_age_s``) and the PS model interpolated at its time, then run the
    ACS (:func:`run_streams` without the counters; one :class:`AcsStream`, as the node).
    """
    return run_streams(fss, tam, ps, config)[0]
