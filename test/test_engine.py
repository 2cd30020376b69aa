"""The simulator day: reproducibility, partial days, truth records, faults, events."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from sampex_att_ros.core.ephemeris import propagate
from sampex_att_ros.core.geomag import igrf_gei
from sampex_att_ros.sim.engine import (
    KIND_COAST,
    KIND_ECLIPSE,
    KIND_EPHEMERIS_OFFSET,
    KIND_MF_GAP,
    KIND_MODE_CHANGE,
    KIND_TELEMETRY_GAP,
    SimDay,
    simulate,
    truth_field,
)
from sampex_att_ros.sim.errors import SimError
from sampex_att_ros.sim.faults import EphemerisOffset, MfGap, TelemetryGap
from sampex_att_ros.sim.scenarios import load_scenario


def _arrays(day: SimDay) -> dict[str, np.ndarray]:
    out = {}
    for name in ("fss", "tam", "wheel", "mta", "ps", "rs", "as_sets", "truth", "acs"):
        rec = getattr(day, name)
        for f in fields(rec):
            v = getattr(rec, f.name)
            if isinstance(v, np.ndarray):
                out[f"{name}.{f.name}"] = v
    return out


def test_same_scenario_and_seed_give_identical_arrays() -> None:
    sc = load_scenario("orr_nominal")
    a = _arrays(simulate(sc, hours=0.25))
    b = _arrays(simulate(sc, hours=0.25))
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k
    c = _arrays(simulate(sc, hours=0.25, seed=sc.seed + 1))
    assert not np.array_equal(a["tam.b_body_T"], c["tam.b_body_T"])


def test_partial_day_span_and_cadences() -> None:
    sc = load_scenario("eclipse")
    day = simulate(sc, hours=0.5)
    t0, t1 = sc.start_t_s, sc.start_t_s + 1800.0
    assert (day.t_start_s, day.t_end_s) == (t0, t1)
    for rec in (day.fss, day.tam, day.wheel, day.mta, day.ps, day.truth):
        assert rec.t_s[0] >= t0 and rec.t_s[-1] < t1
    assert np.all(np.diff(day.fss.t_s) == 5.0)
    assert np.array_equal(day.truth.t_s, day.fss.t_s)
    assert len(day.truth) == 360
    assert np.all(np.diff(day.ps.t_s) == 6.0)


def test_truth_samples_are_consistent() -> None:
    day = simulate(load_scenario("noon_midnight"), hours=1.0)
    tr = day.truth
    assert np.allclose(np.linalg.norm(tr.q_gei_body, axis=1), 1.0)
    assert np.array_equal(tr.in_eclipse, tr.illumination < 1.0)
    assert tr.in_eclipse.any() and (~tr.in_eclipse).any()
    # the FSS sees no sun in eclipse
    assert not np.any(day.fss.sun_present[tr.illumination < 0.5])
    # true field equals IGRF at the truth times
    r, _ = propagate(day.scenario.orbit_tle(), tr.t_s)
    assert np.allclose(tr.b_true_gei_T, igrf_gei(r, tr.t_s), atol=1e-12)
    # truth coast = the onboard ACS coast state at the same time
    j = np.searchsorted(day.acs.t_s, tr.t_s)
    assert np.array_equal(tr.coast, day.acs.coast[j])
    # onboard-model field differs from the truth by a realistic amount (tens to ~300 nT)
    b_true = igrf_gei(day.ps.r_gei_m, day.ps.t_s)
    err = np.linalg.norm(day.ps.b_model_gei_T - b_true, axis=1) * 1e9
    assert 10.0 < np.median(err) < 400.0


def test_events_cover_modes_coast_and_eclipse() -> None:
    day = simulate(load_scenario("noon_midnight"), hours=1.0)
    kinds = {e.kind for e in day.events}
    assert {KIND_MODE_CHANGE, KIND_COAST, KIND_ECLIPSE} <= kinds
    starts = [e.start_s for e in day.events]
    assert starts == sorted(starts)
    ecl = [e for e in day.events if e.kind == KIND_ECLIPSE]
    tr = day.truth
    inside = np.zeros(len(tr), dtype=bool)
    for e in ecl:
        assert e.end_s > e.start_s
        inside |= (tr.t_s >= e.start_s) & (tr.t_s < e.end_s)
    assert np.array_equal(inside, tr.in_eclipse)
    coast_time = sum(e.end_s - e.start_s for e in day.events if e.kind == KIND_COAST)
    assert coast_time == pytest.approx(day.acs.coast.sum() * 1.0)


def test_spin_up_mode_changes() -> None:
    sc = load_scenario("spin_up")
    day = simulate(sc, hours=2.0)
    changes = [e for e in day.events if e.kind == KIND_MODE_CHANGE]
    assert [int(e.value) for e in changes] == [2, 5, 4]
    assert changes[1].start_s == pytest.approx(sc.start_t_s + 3543.0, abs=1.0)
    assert changes[2].start_s == pytest.approx(sc.start_t_s + 5769.0, abs=1.0)


def test_gaps_and_ephemeris_offset_injection() -> None:
    sc = load_scenario("orr_nominal")
    faults = (
        TelemetryGap(start_s=600.0, duration_s=1200.0),
        MfGap(start_s=120.0, duration_s=100.0),
        EphemerisOffset(offset_s=60.0, rate_s_per_day=0.0, accel_s_per_day2=86400.0),
    )
    day = simulate(replace(sc, faults=faults), hours=0.75)
    t0 = sc.start_t_s
    gap = (t0 + 600.0, t0 + 1800.0)
    for rec in (day.fss, day.tam, day.wheel, day.mta, day.ps, day.as_sets):
        assert not np.any((rec.t_s >= gap[0]) & (rec.t_s < gap[1]))
        assert np.any(rec.t_s >= gap[1])
    assert not np.any((day.rs.t_s >= gap[0] + 2.0) & (day.rs.t_s < gap[1] - 2.0))
    mf = (day.tam.t_s >= t0 + 120.0) & (day.tam.t_s < t0 + 220.0)
    assert not mf.any()
    assert np.any((day.fss.t_s >= t0 + 120.0) & (day.fss.t_s < t0 + 220.0))
    assert len(day.truth) == 540  # truth is never gapped
    kinds = [e.kind for e in day.events]
    assert KIND_TELEMETRY_GAP in kinds and KIND_MF_GAP in kinds and KIND_EPHEMERIS_OFFSET in kinds
    # PS ephemeris at t + offset(t), offset = 60 s + 86400 s/day^2 * tau^2 (tau in days)
    tau = (day.ps.t_s - t0) / 86400.0
    r, _ = propagate(sc.orbit_tle(), day.ps.t_s + 60.0 + 86400.0 * tau**2)
    assert np.allclose(day.ps.r_gei_m, r, atol=1e-6)
    r_true, _ = propagate(sc.orbit_tle(), day.ps.t_s)
    assert np.all(np.linalg.norm(day.ps.r_gei_m - r_true, axis=1) > 60.0 * 7000.0)


def test_truth_field_interpolation_error_is_negligible() -> None:
    sc = load_scenario("orr_nominal")
    t = sc.start_t_s + np.arange(0.0, 3600.0, 1.0)
    r, _ = propagate(sc.orbit_tle(), t)
    err = np.linalg.norm(truth_field(r, t) - igrf_gei(r, t), axis=1)
    assert err.max() < 1e-11  # 0.01 nT


def test_bad_arguments() -> None:
    sc = load_scenario("orr_nominal")
    with pytest.raises(SimError, match="hours"):
        simulate(sc, hours=-1.0)
    with pytest.raises(SimError, match="seed"):
        simulate(sc, seed=-3)
