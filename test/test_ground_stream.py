"""Streaming == batch, bounded buffers, and bad input (flagged and counted, never raised)."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import numpy as np
import pytest
from ground_synth import Truth, as_sets, day_start, mf_sets, ps_sets, rs_sets

from sampex_att_ros.core.errors import CoreError
from sampex_att_ros.core.ground.config import GroundConfig
from sampex_att_ros.core.ground.correction import INPUTS, GroundCorrection
from sampex_att_ros.core.ground.records import GroundAttitude
from sampex_att_ros.core.streams.feed import Feed, run_batch
from sampex_att_ros.core.streams.measurement import Measurement
from sampex_att_ros.core.streams.merge import take, time_ordered
from sampex_att_ros.io.registry import load_estimator
from sampex_att_ros.io.spin_table_file import load_spin_table
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.scenarios import load_scenario

#: the ground correction as the registry builds it (Table A1 bound)
GROUND = load_estimator("ground_correction")

TABLE = load_spin_table()


def _sim(name: str, hours: float) -> dict[str, Any]:
    d = simulate(load_scenario(name), hours=hours)
    return {"as_sets": d.as_sets, "tam": d.tam, "ps": d.ps, "rs": d.rs}


def _fields(g: GroundAttitude) -> dict[str, np.ndarray]:
    return {k: getattr(g, k) for k in ("t_s", "q_gei_body", "flag", "trusted", "pitch_rad",
                                       "zenith_rad", "azimuth_rad")}


def _equal(a: GroundAttitude, b: GroundAttitude) -> None:
    fa, fb = _fields(a), _fields(b)
    for k in fa:
        assert np.array_equal(fa[k], fb[k], equal_nan=k not in ("flag", "trusted")), k


def _stream_grouped(streams: dict[str, Any], cfg: GroundConfig | None = None
                    ) -> tuple[GroundAttitude, int, int]:
    """Feed runs of consecutive samples of one stream as one record (a node receiving bursts)."""
    gc = Feed(GROUND, cfg)
    parts, early, pending_max = [], 0, 0
    order = list(time_ordered(streams, INPUTS))
    k = 0
    while k < len(order):
        name, i = order[k]
        j = k
        while j + 1 < len(order) and order[j + 1][0] == name and order[j + 1][1] == order[j][1] + 1:
            j += 1
        for out in gc.add(name, streams[name].select(slice(i, order[j][1] + 1))):
            parts.append(out["ground_attitude"])
            early += len(out["ground_attitude"])
        pending_max = max(pending_max, int(gc.counters["pending_records"]))
        k = j + 1
    parts += [out["ground_attitude"] for out in gc.flush()]
    cat = {f: np.concatenate([_fields(p)[f] for p in parts]) for f in _fields(parts[0])}
    return GroundAttitude(**cat), early, pending_max


@pytest.mark.parametrize(("name", "hours"), [("gaps", 2.9), ("spin", 1.5), ("noon_midnight", 3.0)])
def test_streaming_equals_batch_with_bounded_buffers(name: str, hours: float) -> None:
    streams = _sim(name, hours)
    batch, counters = run_batch(GROUND, streams)
    g = batch["ground_attitude"]
    assert np.all(np.diff(g.t_s) > 0)                      # time order
    streamed, early, pending_max = _stream_grouped(streams)
    _equal(g, streamed)
    cfg = GroundConfig()
    # outputs come out while data flow (not all at the end) and memory stays bounded
    assert early > 0.9 * len(g)
    assert pending_max <= cfg.max_wait_s / 5.0
    assert counters["latency_max_s"] <= cfg.max_wait_s + cfg.rs_period_s


def _nonspin_day(**drop: Any) -> dict[str, Any]:
    t0 = day_start(1993, 50)
    truth = Truth(t0, 0.001)
    t = t0 + np.arange(0.0, 1200.0, 6.0)
    return {"ps": ps_sets(t), "tam": mf_sets(truth, t + 1.0), "as_sets": as_sets(truth, t[::3] + 2.0),
            "rs": rs_sets(t - 1.0)}


def _spin_day() -> dict[str, Any]:
    t0 = day_start(1997, 100)
    truth = Truth(t0, 0.1053)
    t = t0 + np.arange(0.0, 1200.0, 6.0)
    return {"ps": ps_sets(t + 1.0), "tam": mf_sets(truth, t + 1.0), "as_sets": as_sets(truth, t + 2.0),
            "rs": rs_sets(t)}


def test_day_without_as_sets_and_day_with_one_quaternion() -> None:
    s = _nonspin_day()
    s["as_sets"] = s["as_sets"].select(np.zeros(len(s["as_sets"]), dtype=bool))
    g = run_batch(GROUND, s)[0]["ground_attitude"]
    # the first PS set precedes every MF set (flag 3); the rest: nominal sunline, flag 2
    assert len(g) == len(s["ps"]) and g.flag[0] == 3 and np.all(g.flag[1:] == 2)
    assert not g.trusted.any()
    s = _nonspin_day()
    s["as_sets"] = s["as_sets"].select(np.arange(len(s["as_sets"])) == 10)
    g = run_batch(GROUND, s)[0]["ground_attitude"]
    assert len(g) == len(s["ps"]) and set(np.unique(g.flag[1:])) <= {0, 1, 2}
    sp = _spin_day()
    sp["as_sets"] = sp["as_sets"].select(np.arange(len(sp["as_sets"])) == 10)
    out, counters = run_batch(GROUND, sp)
    g = out["ground_attitude"]
    assert np.all(g.flag == 103) and np.all(np.isfinite(g.q_gei_body))
    assert counters["spin_one_sided"] == len(g)


def test_spin_day_with_all_quaternions_bad_and_rs_missing() -> None:
    sp = _spin_day()
    q = sp["as_sets"].q_gei_body
    bad = np.tile([np.sin(np.pi / 4), 0.0, 0.0, np.cos(np.pi / 4)], (len(q), 1))  # sunline far off +Y
    sp["as_sets"] = type(sp["as_sets"])(t_s=sp["as_sets"].t_s, q_gei_body=bad)
    g, counters = run_batch(GROUND, sp)
    assert counters["as_scrubbed"] == len(q)
    assert np.all(g["ground_attitude"].flag == 103) and np.all(np.isnan(g["ground_attitude"].q_gei_body))
    assert counters["no_attitude"] == len(g["ground_attitude"])
    sp = _spin_day()
    rel = sp["rs"].t_s - sp["rs"].t_s[0]
    sp["rs"] = sp["rs"].select((rel < 300) | (rel > 600))
    g, _ = run_batch(GROUND, sp)
    assert len(g["ground_attitude"]) == len(sp["rs"]) and np.all(g["ground_attitude"].flag[:-1] == 100)
    del sp["rs"]
    g, counters = run_batch(GROUND, sp)
    assert len(g["ground_attitude"]) == 0 and counters["ps_received"] == len(sp["ps"])


def test_out_of_order_and_duplicate_samples_are_rejected() -> None:
    s = _nonspin_day()
    gc = Feed(GROUND)
    order = list(time_ordered(s, INPUTS))
    order.insert(50, order[49])             # duplicate
    order.insert(80, order[20])             # out of order
    rows = []
    for name, i in order:
        for out in gc.add(name, take(s[name], i)):
            rows += list(out["ground_attitude"].t_s)
    for out in gc.flush():
        rows += list(out["ground_attitude"].t_s)
    c = gc.counters
    assert sum(v for k, v in c.items() if k.endswith("_duplicate")) == 1
    assert sum(v for k, v in c.items() if k.endswith("_out_of_order")) == 1
    assert np.all(np.diff(rows) > 0) and len(rows) == len(s["ps"])


@pytest.mark.parametrize(("stream", "field"), [
    ("as_sets", "q_gei_body"), ("as_sets", "t_s"), ("tam", "b_body_T"), ("tam", "t_s"),
    ("ps", "r_gei_m"), ("ps", "b_model_gei_T"), ("ps", "sun_gei"), ("ps", "t_s"), ("rs", "t_s")])
@pytest.mark.parametrize("spin", [False, True])
def test_nan_in_any_field_is_counted(stream: str, field: str, spin: bool) -> None:
    s = _spin_day() if spin else _nonspin_day()
    rec = s[stream]
    arr = getattr(rec, field).copy()
    arr[5:8] = np.nan
    s[stream] = type(rec)(**{**{f.name: getattr(rec, f.name) for f in fields(rec)}, field: arr})
    g, counters = run_batch(GROUND, s)
    if field == "t_s":   # dropped by the input stage's stamp check
        assert counters[f"{stream}_dropped_bad_stamp"] == 3
    else:                # delivered as invalid measurements, counted by the input stage
        assert counters[f"{stream}_bad_vector"] == 3
    assert len(g["ground_attitude"]) > 0 and np.all(np.isfinite(g["ground_attitude"].flag))


def test_unknown_stream_is_an_error() -> None:
    with pytest.raises(CoreError, match="stream: 'fss' is not one of"):
        GroundCorrection(GroundConfig(), TABLE).correct(Measurement(0.0, np.zeros(0), np.nan, "fss", True))


def test_regenerated_acs_attitude_is_the_as_input() -> None:
    s = _nonspin_day()
    a = run_batch(GROUND, s)[0]["ground_attitude"]
    s["acs_attitude"] = s.pop("as_sets")
    b, counters = run_batch(GROUND, s, GroundConfig(as_source="acs_attitude"))
    _equal(a, b["ground_attitude"])
    assert counters["acs_attitude_received"] == len(s["acs_attitude"])
