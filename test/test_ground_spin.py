"""Spin rules of seed 000 sections 3 and 6 (flags 100-103, scrub, RS jitter) on hand-built inputs.

The truth spins at a constant rate about a fixed body axis (ground_synth), so the
attitude at any time, and across any gap, is known in closed form (scipy rotations).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from ground_synth import Truth, angle_deg, as_sets, day_start, mf_sets, ps_sets, rs_sets
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.ground.config import GroundConfig
from sampex_att_ros.core.ground.records import GroundAttitude
from sampex_att_ros.core.ground.spin import RsStraightener, spin_gap, straighten_rs_stamp
from sampex_att_ros.core.streams.feed import run_batch
from sampex_att_ros.io.registry import load_estimator

#: the ground correction as the registry builds it (Table A1 bound)
GROUND = load_estimator("ground_correction")

T0 = day_start(1997, 100)   # full spin, Table A1 row 1996/239 - 1997/310
CFG = GroundConfig(algorithm="spin")
TOL_DEG = 1e-6


def _streams(truth: Truth, t_as: np.ndarray, span_s: float = 2400.0) -> dict[str, Any]:
    t_ps = T0 + 1.0 + np.arange(0.0, span_s, 6.0)
    t_rs = T0 + np.arange(0.0, span_s - 12.0, 6.0)
    return {"ps": ps_sets(t_ps), "tam": mf_sets(truth, t_ps), "rs": rs_sets(t_rs),
            "as_sets": as_sets(truth, t_as)}


def _run(streams: dict[str, Any], cfg: GroundConfig = CFG) -> tuple[GroundAttitude, dict[str, float]]:
    out, counters = run_batch(GROUND, streams, cfg)
    return out["ground_attitude"], counters


def test_rs_midpoint_interpolation_and_tuned_gap_fill() -> None:
    """AS every 6 s except a 300 s gap: 100 outside, 101 inside, both the truth at stamp + 3 s.

    Truth rate 0.1 rad/s, nominal 0.1053 rad/s: over 306 s the two differ by 1.6 rad < pi,
    so the whole turns (4) are found and the tuned rate is the truth (seed 000 section 6).
    """
    truth = Truth(T0, 0.1)
    t_as = T0 + np.concatenate([np.arange(0.0, 601.0, 6.0), np.arange(906.0, 2400.0, 6.0)])
    g, counters = _run(_streams(truth, t_as))
    assert np.allclose(g.t_s - T0, np.arange(0.0, 2388.0, 6.0) + 3.0)  # RS midpoints
    rel = g.t_s - T0
    gap = (rel > 600.0) & (rel < 906.0)
    assert np.all(g.flag[gap] == 101) and np.all(g.flag[~gap & (rel < 2394)] == 100)
    assert np.all(g.trusted)
    assert np.all(angle_deg(g.q_gei_body, truth.q(g.t_s)) < TOL_DEG)
    assert counters["records_spin"] == len(g)


def test_spin_gap_whole_turns_and_rate() -> None:
    truth = Truth(T0, 0.1)
    q = truth.q(np.array([T0, T0 + 306.0]))
    gap = spin_gap(tuple(q[0]), T0, tuple(q[1]), T0 + 306.0, spin_axis_body=(0.0, 1.0, 0.0),
                   spin_rate_rps=0.1053)
    assert gap.turns == 4                              # 30.6 rad = 4 turns + 5.47 rad
    assert gap.residual_rad == pytest.approx(30.6 - 8 * math.pi, abs=1e-9)
    assert gap.rate_rps == pytest.approx(0.1, abs=1e-12)
    assert gap.axis_off_rad == pytest.approx(0.0, abs=1e-9)


def test_axis_off_y_gives_102_and_long_gap_103() -> None:
    tilt = math.radians(3.0)                           # > 2.5 deg
    truth = Truth(T0, 0.1, (math.sin(tilt), math.cos(tilt), 0.0))
    t_as = T0 + np.concatenate([np.arange(0.0, 601.0, 6.0), np.arange(906.0, 2400.0, 6.0)])
    g, _ = _run(_streams(truth, t_as))
    rel = g.t_s - T0
    gap = (rel > 600.0) & (rel < 906.0)
    assert np.all(g.flag[gap] == 102) and not g.trusted[gap].any()
    assert np.all(angle_deg(g.q_gei_body, truth.q(g.t_s)) < TOL_DEG)
    # 1200 s gap, truth 0.104 rad/s: 1.6 rad off the nominal turns, still resolved
    truth = Truth(T0, 0.104)
    t_as = T0 + np.concatenate([np.arange(0.0, 601.0, 6.0), np.arange(1806.0, 2400.0, 6.0)])
    g, _ = _run(_streams(truth, t_as))
    rel = g.t_s - T0
    gap = (rel > 600.0) & (rel < 1806.0)
    assert np.all(g.flag[gap] == 103)
    assert np.all(angle_deg(g.q_gei_body, truth.q(g.t_s)) < TOL_DEG)


def test_bad_quaternions_are_scrubbed() -> None:
    """An isolated quaternion with the sunline 45 deg off +Y is deleted (seed 000 section 3)."""
    truth = Truth(T0, 0.1)
    t_as = T0 + np.arange(0.0, 1200.0, 6.0)
    streams = _streams(truth, t_as, 1200.0)
    q = streams["as_sets"].q_gei_body.copy()
    k = 50
    q[k] = (Rotation.from_quat(q[k]) * Rotation.from_rotvec([math.radians(45.0), 0.0, 0.0])).as_quat()
    streams["as_sets"] = type(streams["as_sets"])(t_s=streams["as_sets"].t_s, q_gei_body=q)
    g, counters = _run(streams)
    assert counters["as_scrubbed"] == 1
    assert np.all(angle_deg(g.q_gei_body, truth.q(g.t_s)) < TOL_DEG)
    # the two midpoints around the deleted one now span 12 s: a gap, flag 101
    rel = g.t_s - T0
    assert set(g.flag[(rel > 294.0) & (rel < 306.0)]) == {101}


def test_one_sided_edges_use_the_nominal_rate() -> None:
    """RS midpoints after the last quaternion: turned at 0.1053 rad/s about +Y, flag 103."""
    truth = Truth(T0, 0.1053)
    t_as = T0 + np.arange(0.0, 600.0, 6.0)
    g, counters = _run(_streams(truth, t_as, 1200.0))
    rel = g.t_s - T0
    after = rel > 594.0
    assert np.all(g.flag[after] == 103) and np.all(g.flag[~after] == 100)
    assert np.all(angle_deg(g.q_gei_body, truth.q(g.t_s)) < 1e-5)
    assert counters["spin_one_sided"] == after.sum()


def test_straighten_rs_stamp_cases() -> None:
    kw = {"period_s": 6.0, "tick_s": 1.0, "max_off_s": 2.5}
    assert straighten_rs_stamp(6.0, 11.0, 18.0, **kw) == 12.0     # 5, 7: jitter
    assert straighten_rs_stamp(6.0, 13.0, 18.0, **kw) == 12.0     # 7, 5: jitter
    assert straighten_rs_stamp(6.0, 11.0, 19.0, **kw) == 12.0     # 5, 8: jitter next to a drift tick
    assert straighten_rs_stamp(6.0, 13.0, 19.0, **kw) == 13.0     # 7, 6: drift tick, kept
    assert straighten_rs_stamp(6.0, 11.0, 17.0, **kw) == 11.0     # 5, 6: drift tick, kept
    assert straighten_rs_stamp(6.0, 11.0, 60.0, **kw) == 11.0     # gap after: left alone


def test_straightening_removes_jitter_and_keeps_the_drift() -> None:
    """A clock 1 s/day fast, read in whole seconds, with isolated +-1 s jitter (seed 000 section 3)."""
    rng = np.random.default_rng(7)
    t_true = T0 + 0.3 + np.arange(0.0, 86400.0, 6.0)
    clock = np.floor(t_true + 1.0 * (t_true - T0) / 86400.0)      # drift: ~1 s by the end of the day
    jitter = np.zeros(clock.shape)
    picks = rng.choice(np.arange(2, clock.size - 2, 4), size=120, replace=False)
    steps = np.diff(clock)
    for i in picks:    # isolated, and not next to a drift tick (those cannot be told apart)
        if np.all(steps[i - 2:i + 2] == 6.0):
            jitter[i] = rng.choice([-1.0, 1.0])
    stamps = clock + jitter
    assert np.count_nonzero(np.diff(stamps) != 6.0) > 100
    st = RsStraightener(period_s=6.0, tick_s=1.0, max_off_s=2.5)
    out = []
    for t in stamps:
        out += [s for _, s, _ in st.push(float(t), None)]
    out += [s for _, s, _ in st.flush()]
    assert np.array_equal(np.array(out), clock)                   # jitter gone, drift kept
    assert out[-1] - out[0] == clock[-1] - clock[0]
    assert st.corrected == np.count_nonzero(jitter)


def test_jittered_rs_stamps_give_records_at_the_straightened_midpoints() -> None:
    truth = Truth(T0, 0.1)
    streams = _streams(truth, T0 + np.arange(0.0, 1200.0, 6.0), 1200.0)
    t_rs = streams["rs"].t_s.copy()
    t_rs[10] -= 1.0
    t_rs[40] += 1.0
    streams["rs"] = rs_sets(t_rs)
    g, counters = _run(streams)
    assert counters["rs_jitter_corrected"] == 2
    assert np.allclose(g.t_s - T0, np.arange(0.0, 1188.0, 6.0) + 3.0)
