"""Stamp plausibility of one telemetry stream read in arrival order.

A stream (TAM, FSS or PS sets) is usable only in strictly increasing time
order.  Read in arrival order, a sample is classified against the latest
*accepted* stamp of its stream:

- non-finite stamp: ``BAD_STAMP``;
- equal to it: ``DUPLICATE``; earlier: ``OUT_OF_ORDER``;
- later by at most ``max_jump_s``: ``KEEP`` (it becomes the latest);
- later by more than ``max_jump_s``: a *candidate*.  One corrupted stamp far in
  the future must not move the reference (every later, correct sample would
  then look out of order), but a real telemetry gap (seed 000 section 6 speaks
  of gaps of more than 1100 s) must be accepted.  The candidate is therefore
  judged by the next finite stamp of the same stream: if that one continues
  from the candidate (later, by at most ``max_jump_s``) the jump was real and
  the candidate is ``KEEP``; otherwise it is ``TIME_JUMP`` (dropped, the
  reference does not move) and the next stamp is judged against the old
  reference.  A candidate with no following stamp is ``PENDING`` until more
  samples arrive; at the end of the stream (``final=True``) it is ``TIME_JUMP``.
- the first finite stamp of a stream has no reference: it is a candidate kept
  if the next finite stamp is later (by any amount: a real gap may follow the
  first sample) and dropped as ``TIME_JUMP`` otherwise; with no following
  stamp at the end of the stream it is ``KEEP`` (a one-sample stream is valid).

The rule uses only the stream's own samples in their arrival order, so feeding
a stream whole (batch) or message by message (the ``acs_triad`` node) gives the
same classification, whatever the interleaving with other streams.  Cost: a
glitched stamp costs that one sample; a real gap costs nothing (its first
sample waits for the second); two consecutive glitched stamps within
``max_jump_s`` of each other are taken as a real jump.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BAD_STAMP",
    "DEFAULT_MAX_TIME_JUMP_S",
    "DUPLICATE",
    "KEEP",
    "OUT_OF_ORDER",
    "PENDING",
    "TIME_JUMP",
    "StampFilter",
]

#: Default largest forward step (s) accepted without confirmation.  Nominal
#: cadences are 1-6 s (TAM, FSS, PS sets) and PS sets are interpolated across
#: at most 60 s (``ps_max_gap_s``); 30 s is well above any nominal spacing (so
#: nominal data never needs confirmation) and bounds what an unconfirmable
#: glitch of less than it can cost: the samples of at most 30 s of that stream
#: (dropped as out of order).  The price of a smaller value: the first sample
#: after every real gap longer than it waits for the second (latency, not loss).
DEFAULT_MAX_TIME_JUMP_S = 30.0

KEEP = 0
DUPLICATE = 1
OUT_OF_ORDER = 2
BAD_STAMP = 3
TIME_JUMP = 4
PENDING = 5


class StampFilter:
    """Classifies the stamps of one stream chunk by chunk (see the module docstring).

    :meth:`classify` returns one code per stamp; rows coded ``PENDING`` (a
    candidate at the end of the chunk and any rows after it) are not decided
    and must be passed again, first, with the next chunk.
    """

    def __init__(self, *, max_jump_s: float = DEFAULT_MAX_TIME_JUMP_S) -> None:
        if not max_jump_s > 0.0:
            raise ValueError(f"max_jump_s: expected > 0, got {max_jump_s!r}")
        self.max_jump_s = float(max_jump_s)
        self.last = -math.inf  #: latest accepted stamp

    def classify(self, t_s: ArrayLike, *, final: bool = False) -> NDArray[np.int8]:
        """Codes (N,) int8 of the stamps ``t_s`` (N,) s, in arrival order; updates :attr:`last`."""
        t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
        n = t.shape[0]
        codes = np.full(n, BAD_STAMP, dtype=np.int8)
        finite = np.isfinite(t)
        jump_s = self.max_jump_s
        last = self.last
        i = 0
        while i < n:
            seg = t[i:]
            fin = finite[i:]
            # the latest accepted stamp before each row, as long as no candidate intervenes
            prev = np.fmax.accumulate(np.concatenate([[last], np.where(fin, seg, np.nan)]))[:-1]
            later = fin & (seg > prev)
            jump = later & (seg - prev > jump_s)
            stop = int(np.argmax(jump)) if bool(jump.any()) else seg.shape[0]
            part = slice(0, stop)
            codes[i:i + stop] = np.where(
                later[part], KEEP,
                np.where(fin[part] & (seg[part] == prev[part]), DUPLICATE,
                         np.where(fin[part], OUT_OF_ORDER, BAD_STAMP)))
            if stop == seg.shape[0]:
                if stop:
                    last = float(np.fmax(prev[-1], seg[-1] if fin[-1] else -math.inf))
                break
            last = float(prev[stop])
            j = i + stop                       # the candidate
            after = np.flatnonzero(finite[j + 1:])
            if after.size == 0:
                if final:
                    if last == -math.inf:      # a one-sample stream: nothing contradicts it
                        codes[j] = KEEP
                        last = float(t[j])
                    else:
                        codes[j] = TIME_JUMP
                    i = n
                    continue
                codes[j:] = PENDING
                break
            x = float(t[j + 1 + int(after[0])])
            if t[j] < x and (x <= t[j] + jump_s or last == -math.inf):
                codes[j] = KEEP
                last = float(t[j])
            else:
                codes[j] = TIME_JUMP
            i = j + 1
        self.last = last
        return codes
