"""Stamp plausibility (core.streams.stamps) and the bounded wait of the streaming ACS pairing.

A single corrupted stamp far in the future must cost one sample, not the rest of
its stream; a real telemetry gap (> 1100 s, seed 000 section 6) must be
accepted; a silent FSS or PS stream must not hold TAM samples back for ever.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from test_acs_core import T0, _streams, run_acs

from sampex_att_ros.core.acs.config import REASON_BAD_INPUT, REASON_NO_SUN, REASON_NONE, AcsConfig
from sampex_att_ros.core.acs.processor import AcsOutput
from sampex_att_ros.core.acs.stream import AcsStream, acs_from_streams, run_streams
from sampex_att_ros.core.streams.ps_interp import increasing_mask
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples
from sampex_att_ros.core.streams.stamps import (
    BAD_STAMP,
    DEFAULT_MAX_TIME_JUMP_S,
    DUPLICATE,
    KEEP,
    OUT_OF_ORDER,
    PENDING,
    TIME_JUMP,
    StampFilter,
)

DAY = 86_400.0


def test_filter_codes_glitch_gap_and_pending() -> None:
    t = np.array([0.0, 5.0, 5.0, 2.0, 10.0 + DAY, 10.0, np.nan, 15.0, 2015.0, 2020.0, 2025.0])
    codes = StampFilter(max_jump_s=300.0).classify(t, final=True)
    np.testing.assert_array_equal(
        codes, [KEEP, KEEP, DUPLICATE, OUT_OF_ORDER, TIME_JUMP, KEEP, BAD_STAMP, KEEP,
                KEEP, KEEP, KEEP])  # 2015: a 2000 s gap, confirmed by 2020
    # the plain running-maximum rule loses everything after the glitch
    keep_old, _, ooo_old = increasing_mask(t)
    assert not keep_old[5:].any() and ooo_old[5:].sum() == 5
    # a candidate at the end of a chunk is pending (with the rows after it) until the next one
    f = StampFilter(max_jump_s=300.0)
    np.testing.assert_array_equal(f.classify([0.0, 5.0, 5000.0, np.nan]), [KEEP, KEEP, PENDING, PENDING])
    assert f.last == 5.0
    np.testing.assert_array_equal(f.classify([5000.0, np.nan, 10.0]), [TIME_JUMP, BAD_STAMP, KEEP])
    g = StampFilter(max_jump_s=300.0)
    np.testing.assert_array_equal(g.classify([0.0, 1.0]), [KEEP, KEEP])
    np.testing.assert_array_equal(g.classify([5000.0], final=True), [TIME_JUMP])  # end: unconfirmed


def test_first_stamp_has_no_reference_and_is_judged_by_the_next() -> None:
    # a one-sample stream is kept (at the end nothing contradicts it); before the end it waits
    np.testing.assert_array_equal(StampFilter().classify([DAY], final=True), [KEEP])
    f = StampFilter()
    np.testing.assert_array_equal(f.classify([DAY]), [PENDING])
    np.testing.assert_array_equal(f.classify([DAY], final=True), [KEEP])
    assert f.last == DAY
    # the first sample followed by a real gap (far more than max_jump_s) is kept
    t = np.array([0.0, 2000.0, 2005.0, 2010.0])
    np.testing.assert_array_equal(StampFilter(max_jump_s=30.0).classify(t, final=True), [KEEP] * 4)
    # a first stamp glitched into the future is dropped and the stream starts at the next
    t = np.array([10.0 + DAY, 10.0, 15.0, 20.0])
    np.testing.assert_array_equal(StampFilter().classify(t, final=True), [TIME_JUMP, KEEP, KEEP, KEEP])
    # non-finite stamps before the first do not count as a reference
    t = np.array([np.nan, 100.0, np.nan, 5000.0])
    np.testing.assert_array_equal(StampFilter().classify(t, final=True),
                                  [BAD_STAMP, KEEP, BAD_STAMP, TIME_JUMP])


def test_default_max_jump_rejects_a_250_s_glitch() -> None:
    # nominal 2 s cadence; one stamp +250 s: with the old 300 s default it was accepted and the
    # next 50 good samples were counted out of order
    t = 2.0 * np.arange(200)
    t[100] += 250.0
    codes = StampFilter().classify(t, final=True)
    assert codes[100] == TIME_JUMP
    assert np.count_nonzero(codes == KEEP) == 199
    assert StampFilter().max_jump_s == DEFAULT_MAX_TIME_JUMP_S == 30.0
    assert AcsConfig().max_time_jump_s == 30.0 <= AcsConfig().ps_max_gap_s


def test_filter_chunking_is_invariant() -> None:
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.5, 6.0, 3000))
    t[rng.integers(0, 3000, 30)] += rng.choice([-50.0, 1e5, 3e3, 0.0], 30)
    t[rng.integers(0, 3000, 5)] = np.nan
    t[1500:] += 1500.0  # a real gap
    whole = StampFilter().classify(t, final=True)
    assert np.count_nonzero(whole == TIME_JUMP) >= 10 and whole[1500] == KEEP
    f = StampFilter()
    got: list[int] = []
    hold = np.zeros(0)
    cuts = np.unique(np.concatenate([[0, 3000], rng.integers(0, 3000, 200)]))
    for a, b in itertools.pairwise(cuts):
        chunk = np.concatenate([hold, t[a:b]])
        codes = f.classify(chunk, final=b == 3000)
        got += codes[codes != PENDING].tolist()
        hold = chunk[codes == PENDING]
    np.testing.assert_array_equal(got, whole)


def _glitch(rec: object, i: int, dt_s: float) -> object:
    t = rec.t_s.copy()  # type: ignore[attr-defined]
    t[i] += dt_s
    return dataclasses.replace(rec, t_s=t)  # type: ignore[type-var]


@pytest.mark.parametrize("which", ["tam", "fss", "ps"])
def test_one_future_stamp_costs_one_sample_not_the_rest(which: str) -> None:
    fss, tam, ps, _ = _streams(400)
    clean = acs_from_streams(fss, tam, ps)
    assert not clean.coast.any()
    recs = {"fss": fss, "tam": tam, "ps": ps}
    recs[which] = _glitch(recs[which], 100, DAY)  # one stamp a day ahead
    out, c = run_streams(recs["fss"], recs["tam"], recs["ps"])  # type: ignore[arg-type]
    key = {"tam": "dropped_time_jump", "fss": "fss_dropped_time_jump", "ps": "ps_dropped_time_jump"}[which]
    assert c[key] == 1
    if which == "tam":
        np.testing.assert_array_equal(np.flatnonzero(out.dropped), [100])
        assert out.reason[100] == REASON_BAD_INPUT
        rest = np.arange(400) != 100
        np.testing.assert_array_equal(out.q_gei_body[rest], clean.q_gei_body[rest])
    else:
        # FSS: sample 100 lost (its TAM sample pairs with the 5 s older FSS sample);
        # PS: one set lost, the interpolation spans 12 s instead of 6 s.
        assert not out.coast.any() and not out.dropped.any()
        assert c["fss_dropped_out_of_order"] == 0 and c["ps_dropped_out_of_order"] == 0
    # in-node streaming, message by message, agrees
    stream = AcsStream()
    parts = [stream.add_ps(recs["ps"]), stream.add_fss(recs["fss"])]  # type: ignore[arg-type]
    tam_r = recs["tam"]
    for i in range(len(tam_r)):  # type: ignore[arg-type]
        parts.append(stream.add_tam(tam_r.select(np.arange(len(tam_r)) == i)))  # type: ignore[attr-defined]
    parts.append(stream.flush())
    got = AcsOutput.concat(parts)
    np.testing.assert_array_equal(got.q_gei_body, out.q_gei_body)
    np.testing.assert_array_equal(got.dropped, out.dropped)


def test_run_acs_applies_the_same_rule() -> None:
    fss, tam, _ps, _ = _streams(50)
    t = tam.t_s.copy()
    t[10] += DAY
    arr = {"t_s": t, "sun_body": fss.sun_body, "sun_present": fss.sun_present, "b_body_T": tam.b_body_T,
           "sun_model_gei": np.tile([1.0, 0.0, 0.0], (50, 1)), "b_model_gei_T": tam.b_body_T * 0 + 1e-5,
           "in_eclipse": np.zeros(50, bool)}
    out = run_acs(**arr)
    np.testing.assert_array_equal(np.flatnonzero(out.dropped), [10])


def test_real_gap_in_every_stream_is_accepted() -> None:
    """A 1500 s telemetry gap (> 1100 s) in TAM, FSS and PS: everything after it is used."""
    fss, tam, ps, _ = _streams(600)
    shift = 1500.0

    def gap(rec: object, t_cut: float) -> object:
        t = rec.t_s.copy()  # type: ignore[attr-defined]
        t[t > t_cut] += shift
        return dataclasses.replace(rec, t_s=t)  # type: ignore[type-var]

    cut = T0 + 1500.0
    f2, t2, p2 = gap(fss, cut), gap(tam, cut), gap(ps, cut)
    assert np.max(np.diff(t2.t_s)) > 1100.0  # type: ignore[attr-defined]
    out, c = run_streams(f2, t2, p2)  # type: ignore[arg-type]
    assert c["dropped_time_jump"] == c["fss_dropped_time_jump"] == c["ps_dropped_time_jump"] == 0
    after = out.t_s > cut + shift
    assert after.sum() > 250 and not out.coast[after].any()


def _silent_fss(n: int = 600) -> tuple[FssSamples, TamSamples, PsSets]:
    fss, tam, ps, _ = _streams(n)
    return fss.select(fss.t_s < T0 + 1000.0), tam, ps


def test_silent_fss_stream_waits_at_most_max_wait_s() -> None:
    fss, tam, ps = _silent_fss()
    cfg = AcsConfig(max_wait_s=100.0)
    batch = acs_from_streams(fss, tam, ps, cfg)
    late = batch.t_s > T0 + 1001.0  # the last FSS sample is at T0 + 995 s, fresh for 6 s
    assert np.all(batch.reason[late] == REASON_NO_SUN) and np.all(batch.reason[~late] == REASON_NONE)
    # replay order: PS and FSS interleaved with TAM by stamp; pending stays bounded
    stream = AcsStream(cfg)
    parts = [stream.add_fss(fss)]
    ps_i = 0
    worst = 0
    for i in range(len(tam)):
        while ps_i < len(ps) and ps.t_s[ps_i] <= tam.t_s[i]:
            parts.append(stream.add_ps(ps.select(np.arange(len(ps)) == ps_i)))
            ps_i += 1
        parts.append(stream.add_tam(tam.select(np.arange(len(tam)) == i)))
        worst = max(worst, stream.pending)
    assert worst <= 100.0 / 5.0 + 1  # without the rule: every TAM sample after the FSS stopped
    assert stream.pending <= 21
    parts.append(stream.add_ps(ps.select(np.arange(len(ps)) >= ps_i)))
    parts.append(stream.flush())
    got = AcsOutput.concat(parts)
    for f in dataclasses.fields(AcsOutput):
        np.testing.assert_array_equal(getattr(got, f.name), getattr(batch, f.name), err_msg=f.name)


def test_silent_ps_stream_waits_at_most_max_wait_s() -> None:
    fss, tam, ps, _ = _streams(600)
    ps = ps.select(ps.t_s < T0 + 1000.0)
    cfg = AcsConfig(max_wait_s=60.0)
    batch = acs_from_streams(fss, tam, ps, cfg)
    stream = AcsStream(cfg)
    stream.add_ps(ps)
    parts = []
    worst = 0
    for i in range(len(tam)):
        sel = np.arange(len(tam)) == i
        parts.append(stream.add_fss(fss.select(sel)))
        parts.append(stream.add_tam(tam.select(sel)))
        worst = max(worst, stream.pending)
    assert worst <= 60.0 / 5.0 + 1
    parts.append(stream.flush())
    got = AcsOutput.concat(parts)
    np.testing.assert_array_equal(got.reason, batch.reason)
    np.testing.assert_array_equal(got.q_gei_body, batch.q_gei_body)


def test_max_wait_must_cover_the_ps_gap() -> None:
    with pytest.raises(ValueError, match="max_wait_s"):
        AcsConfig(max_wait_s=30.0)  # below ps_max_gap_s = 60
    assert AcsConfig().max_wait_s == 0.0  # default: no release by waiting (node == batch)
