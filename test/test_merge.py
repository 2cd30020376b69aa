"""Time-ordered merge: stamp order across streams, ties in input order, NaN stamps skipped."""

from __future__ import annotations

import numpy as np

from sampex_att_ros.core.streams.merge import take, time_ordered
from sampex_att_ros.core.streams.records import TamSamples


def _tam(t: list[float]) -> TamSamples:
    return TamSamples(t_s=np.array(t), b_body_T=np.arange(3 * len(t), dtype=float).reshape(-1, 3))


def test_order_ties_and_nan() -> None:
    a, b = _tam([0.0, 5.0, 10.0]), _tam([5.0, np.nan, 7.0])
    got = list(time_ordered({"tam": a, "fss": b, "ps": None}, ["ps", "fss", "tam"]))
    assert got == [("tam", 0), ("fss", 0), ("tam", 1), ("fss", 2), ("tam", 2)]
    got = list(time_ordered({"tam": a, "fss": b}, ["tam", "fss"]))
    assert got[1:3] == [("tam", 1), ("fss", 0)]
    assert list(time_ordered({}, ["tam"])) == []


def test_take_is_one_sample_of_the_same_type() -> None:
    one = take(_tam([1.0, 2.0]), 1)
    assert isinstance(one, TamSamples) and one.t_s.tolist() == [2.0]
    assert one.b_body_T.tolist() == [[3.0, 4.0, 5.0]]
