"""The neutral measurement every time-ordered estimator is handed (the input stage's output).

After robot_localization's ``Measurement`` (a filter core sees a time, a vector, its
uncertainty, where it came from, and nothing of the message it was read from): the
:class:`~sampex_att_ros.core.streams.feed.Feed` stamp-checks every input stream once,
puts the samples of all its inputs in time order and hands each one to the estimator
as a :class:`Measurement`.

The vector of a stream is the concatenation of the record fields of its
:data:`LAYOUTS` entry, in that order (SI units and frames as the record fields name
them, booleans as 0.0 / 1.0):

| record | vector | valid when |
|---|---|---|
| FssSamples | alpha_rad, beta_rad, sun_body (3): 5 | sun present, finite, sun non-zero |
| TamSamples | b_body_T (3) | finite, non-zero |
| WheelSamples | speed_rps: 1 | finite |
| MtaSamples | dipole_body_Am2 (3) | finite |
| PsSets | sun_gei, b_model_gei_T, r_gei_m (3 each), in_eclipse: 10 | finite; sun, field, position non-zero |
| AsSets | q_gei_body (4) | finite, non-zero |
| RsSets | (the stamp only): 0 | always |

A sample whose stream says it is there (no presence field, or the presence field
true) but whose vector fails the rule is invalid and counted as ``<stream>_bad_vector``
(:func:`measurement_columns`); an absent sun (FSS ``sun_present`` false) is invalid
without being counted.  Invalid measurements are still delivered: their time is a
sample time of the stream (an FSS epoch without a sun is still an epoch).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from sampex_att_ros.core.arrays import BoolArray, FloatArray
from sampex_att_ros.core.streams import records as rec

__all__ = ["LAYOUTS", "Layout", "Measurement", "measurement_columns"]


class Measurement(NamedTuple):
    """One sample of one input stream, as an estimator core takes it.

    ``t_s``: sample time (UTC s, finite; the input stage delivers nondecreasing times
    across streams, strictly increasing within a stream); ``vector`` (k,) float64: the
    fields of the source's :class:`Layout`; ``uncertainty``: one standard deviation per
    component in the vector's units, NaN where the source gives none (then the
    estimator's configured sensor noise applies; no SAMPEX record carries one);
    ``source``: the input stream name; ``valid``: the vector passes its layout's rule.
    """

    t_s: float
    vector: FloatArray
    uncertainty: float
    source: str
    valid: bool


@dataclass(frozen=True)
class Layout:
    """Which record fields make a stream's measurement vector and when it is valid.

    ``fields``: record field names, concatenated in order (each (N,) or (N, k));
    ``present``: a boolean field that says the sample holds a measurement at all
    (None: always); ``nonzero``: fields that must not be all zero (directions, fields).
    """

    fields: tuple[str, ...]
    present: str | None = None
    nonzero: tuple[str, ...] = ()


#: The measurement layout of every input record type (module doc).
LAYOUTS: Mapping[type, Layout] = {
    rec.FssSamples: Layout(("alpha_rad", "beta_rad", "sun_body"), present="sun_present",
                           nonzero=("sun_body",)),
    rec.TamSamples: Layout(("b_body_T",), nonzero=("b_body_T",)),
    rec.WheelSamples: Layout(("speed_rps",)),
    rec.MtaSamples: Layout(("dipole_body_Am2",)),
    rec.PsSets: Layout(("sun_gei", "b_model_gei_T", "r_gei_m", "in_eclipse"),
                       nonzero=("sun_gei", "b_model_gei_T", "r_gei_m")),
    rec.AsSets: Layout(("q_gei_body",), nonzero=("q_gei_body",)),
    rec.RsSets: Layout(()),
}


def measurement_columns(
    layout: Layout, columns: Mapping[str, NDArray[np.generic]]
) -> tuple[FloatArray, BoolArray, int]:
    """The vectors (N, k) float64, validity (N,) and bad-vector count of N released rows.

    ``columns``: the rows' record fields by name (``"t"`` the stamps), as the
    synchroniser holds them.
    """
    n = int(columns["t"].shape[0])
    parts = [np.asarray(columns[f], dtype=np.float64).reshape(n, -1) for f in layout.fields]
    vector = np.concatenate(parts, axis=1) if parts else np.zeros((n, 0))
    ok = np.all(np.isfinite(vector), axis=1)
    for f in layout.nonzero:
        ok &= np.any(np.asarray(columns[f]).reshape(n, -1) != 0, axis=1)
    if layout.present is None:
        return vector, ok, int(np.count_nonzero(~ok))
    present = np.asarray(columns[layout.present], dtype=bool)
    return vector, present & ok, int(np.count_nonzero(present & ~ok))
