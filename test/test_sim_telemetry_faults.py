"""Simulated telemetry as seed 000 sections 3-7 and Appendices A-B, and seed 002 sections 4-7, state it."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from sim_days import sim_day

from sampex_att_ros.core.astro.timescale import SECONDS_PER_DAY
from sampex_att_ros.core.ground.pointing import boresight_angles
from sampex_att_ros.core.streams.truth import (
    KIND_AS_EARLY,
    KIND_AS_GAP,
    KIND_BAD_QUATERNION,
    KIND_EPHEMERIS_OFFSET,
    KIND_SPIN_TRANSITION,
)
from sampex_att_ros.io.spin_table_file import load_spin_table
from sampex_att_ros.io.telemetry_bag import read_bag_metadata, read_telemetry_bag, write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams
from sampex_att_ros.sim.assumed_truth import ASSUMED_TRUTH_KEY
from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.faults import EphemerisOffset, ephemeris_offset_s
from sampex_att_ros.sim.mdf_attitude import MDF_SPIN_RATE_RPS
from sampex_att_ros.sim.scenarios import load_scenario
from sampex_att_ros.sim.sensors import MtaParams, WheelParams, sample_mta, sample_wheel
from sampex_att_ros.sim.telemetry import correct_rs_jitter


@pytest.fixture(scope="module")
def spin_faults() -> SimDay:
    return sim_day("spin_faults", 6.0)


@pytest.fixture(scope="module")
def midnight() -> SimDay:
    return simulate(load_scenario("spin_midnight"))


@pytest.fixture(scope="module")
def gaps_day() -> SimDay:
    return sim_day("gaps")


def _day_start(t: float) -> float:
    return float(np.floor(t / SECONDS_PER_DAY) * SECONDS_PER_DAY)


# -- item 1: PS sets (seed 000 section 3) ------------------------------------------------
def test_full_day_has_14400_ps_sets_in_spite_of_gaps(gaps_day: SimDay) -> None:
    ps = gaps_day.ps
    day0 = _day_start(ps.t_s[0])
    assert len(ps) == 14400  # "always exactly 14,400 PS sets per day"
    assert 0.0 <= ps.t_s[0] - day0 <= 5.0
    assert np.all(np.diff(ps.t_s) == 6.0)
    # the phase is the first RS stamp of the day: a whole second
    assert (ps.t_s[0] - day0) % 1.0 == 0.0
    first_rs = gaps_day.rs.t_s[0]
    assert (first_rs - ps.t_s[0]) % 6.0 == 0.0


def test_ps_phase_follows_each_days_first_rs_stamp(midnight: SimDay) -> None:
    ps, rs = midnight.ps, midnight.rs
    second_day = _day_start(ps.t_s[-1])
    assert second_day > ps.t_s[0]  # the span crosses midnight
    p2 = ps.t_s[ps.t_s >= second_day]
    r2 = rs.t_s[rs.t_s >= second_day]
    assert 0.0 <= p2[0] - second_day <= 5.0
    assert p2[0] - second_day == np.mod(r2[0] - second_day, 6.0)


# -- item 4: Appendix B lag and its time law in fields -----------------------------------
def test_ephemeris_offset_event_carries_its_time_law() -> None:
    sc = load_scenario("orr_nominal")
    fault = EphemerisOffset(offset_s=30.0, rate_s_per_day=12.0, accel_s_per_day2=6.0)
    day = simulate(replace(sc, faults=(fault,)), hours=0.5)
    (ev,) = [e for e in day.events if e.kind == KIND_EPHEMERIS_OFFSET]
    assert ev.value == pytest.approx(30.0)
    dt = ev.end_s - ev.start_s
    law = sum(c * dt**k for k, c in enumerate(ev.model))
    assert ev.value_end == pytest.approx(law, rel=1e-12)
    t = np.array([ev.start_s + 100.0, ev.start_s + 1500.0])
    assert np.allclose(
        sum(c * (t - ev.start_s) ** k for k, c in enumerate(ev.model)),
        ephemeris_offset_s(t, t_ref_s=sc.start_t_s, fault=fault),
    )
    # physical sign: the onboard ephemeris lags, so it sits BEHIND the craft along v
    i = len(day.ps) // 2
    from sampex_att_ros.core.astro.ephemeris import propagate

    r_true, v_true = propagate(sc.orbit_tle(), day.ps.t_s[i : i + 1])
    along = np.dot(day.ps.r_gei_m[i] - r_true[0], v_true[0]) / np.linalg.norm(v_true[0])
    assert along < -30.0 * 7000.0  # > 30 s x ~7.5 km/s behind


# -- item 6: the MDF's own attitude (seed 000 sections 3-4, 6) ---------------------------
def test_ps_mdf_attitude_is_the_latest_as_quaternion_and_freezes_in_gaps(spin_faults: SimDay) -> None:
    ps, as_sets = spin_faults.ps, spin_faults.as_sets
    (gap,) = [e for e in spin_faults.events if e.kind == KIND_AS_GAP and e.value > 1100.0]
    inside = (ps.t_s > gap.start_s + 10.0) & (ps.t_s < gap.end_s)
    last = np.searchsorted(as_sets.t_s, gap.start_s) - 1
    assert np.allclose(ps.q_mdf_gei_body[inside], as_sets.q_gei_body[last])  # frozen in GEI
    assert np.allclose(ps.mdf_quaternion_age_s[inside], ps.t_s[inside] - as_sets.t_s[last])
    pitch, zenith, azimuth = boresight_angles(ps.q_mdf_gei_body, ps.r_gei_m, ps.b_model_gei_T)
    assert np.allclose(ps.mdf_pitch_rad, pitch, equal_nan=True)
    assert np.allclose(ps.mdf_zenith_rad, zenith, equal_nan=True)
    assert np.allclose(ps.mdf_azimuth_rad, azimuth, equal_nan=True)


def test_ps_sets_before_the_first_quaternion_of_the_day_use_it(midnight: SimDay) -> None:
    ps, as_sets = midnight.ps, midnight.as_sets
    day2 = _day_start(ps.t_s[-1])
    first = int(np.searchsorted(as_sets.t_s, day2))
    assert as_sets.t_s[first] > ps.t_s[ps.t_s >= day2][0]  # first AS set after the first PS sets
    early = (ps.t_s >= day2) & (ps.t_s < as_sets.t_s[first])
    assert early.sum() >= 40
    assert np.allclose(ps.q_mdf_gei_body[early], as_sets.q_gei_body[first])
    assert np.all(ps.mdf_quaternion_age_s[early] < 0.0)
    # not the previous day's last quaternion
    assert not np.allclose(ps.q_mdf_gei_body[early][0], as_sets.q_gei_body[first - 1])


def test_rs_mdf_attitude_on_a_spin_day(spin_faults: SimDay) -> None:
    rs, as_sets = spin_faults.rs, spin_faults.as_sets
    tm = rs.t_s + 3.0
    coast = rs.mdf_coast
    assert coast.any() and (~coast).any()
    # coast rule: 0.1053 rad/s about body +Y from the last quaternion (seed 000 section 6)
    i = np.flatnonzero(coast)
    last = np.searchsorted(as_sets.t_s, tm[i], side="right") - 1
    rel = Rotation.from_quat(as_sets.q_gei_body[last]).inv() * Rotation.from_quat(rs.q_mdf_gei_body[i])
    want = Rotation.from_rotvec(np.outer(MDF_SPIN_RATE_RPS * (tm[i] - as_sets.t_s[last]), [0, 1, 0]))
    assert np.all((rel.inv() * want).magnitude() < 1e-9)
    # outside coast the interpolation follows the true spin to within the 2 deg knowledge
    # requirement (seed 002 section 2), except around bad quaternions
    tr = spin_faults.truth
    known = np.all(np.isfinite(rs.q_mdf_gei_body), axis=1)
    assert not known[: 30].any()  # before the day's first quaternion: no attitude
    j = np.flatnonzero(~coast & known & np.isin(tm, tr.t_s))
    bad = np.array([e.start_s for e in spin_faults.events if e.kind == KIND_BAD_QUATERNION])
    j = j[np.min(np.abs(tm[j][:, None] - bad[None, :]), axis=1) > 12.0]
    k = np.searchsorted(tr.t_s, tm[j])
    err = (Rotation.from_quat(rs.q_mdf_gei_body[j]).inv() * Rotation.from_quat(tr.q_gei_body[k])).magnitude()
    assert j.size > 100 and np.median(np.rad2deg(err)) < 2.0


# -- item 7: spin-day telemetry ------------------------------------------------------------
def test_spin_day_quirks(spin_faults: SimDay) -> None:
    as_sets = spin_faults.as_sets
    spacing = np.diff(as_sets.t_s)
    assert np.any(spacing < 6.0)  # "once every six seconds (sometimes a bit less)"
    # each early set shows as one 5 s spacing (some fall in the injected AS gaps)
    assert 0 < np.sum(spacing == 5.0) <= sum(e.kind == KIND_AS_EARLY for e in spin_faults.events)
    assert as_sets.t_s[0] > spin_faults.ps.t_s[0]  # first AS set after the first PS sets
    # bad quaternions: isolated sunline jumps well off +Y (seed 000 section 3)
    bad = [e.start_s for e in spin_faults.events if e.kind == KIND_BAD_QUATERNION]
    assert len(bad) >= 3
    idx = np.searchsorted(as_sets.t_s, bad)
    sun = spin_faults.ps.sun_gei[0]
    y = Rotation.from_quat(as_sets.q_gei_body).apply([0.0, 1.0, 0.0])
    off = np.rad2deg(np.arccos(np.clip(y @ sun, -1, 1)))
    assert np.all(off[idx] > 20.0) and np.all(off[idx - 1] < 10.0) and np.all(off[idx + 1] < 10.0)
    # the spin rate is not the MDF generator's 0.1053 rad/s
    wy = spin_faults.truth.omega_body_rps[:, 1]
    assert abs(np.median(wy) - MDF_SPIN_RATE_RPS) > 3e-4


def test_rs_truth_stream_labels_accumulation_start_and_jitter(gaps_day: SimDay) -> None:
    rt, rs = gaps_day.rs_truth, gaps_day.rs
    assert rt is not None and np.array_equal(rt.t_s, rs.t_s)
    assert np.all(rt.accumulation_start_s % 1.0 == 0.0)
    clean = rs.t_s - rt.jitter_s
    assert np.all(np.isin(rt.jitter_s, (-1, 0, 1))) and np.any(rt.jitter_s != 0)
    # clock = start + drift (about 1 s a day, seed 000 section 3), read as whole seconds
    assert np.all((clean - rt.accumulation_start_s >= 0.0) & (clean - rt.accumulation_start_s <= 1.0))
    fixed = correct_rs_jitter(rs.t_s)
    moved = fixed != rs.t_s
    assert np.all(rt.jitter_s[moved] != 0)


# -- items 8-9: faults giving every flag of Table 1, Table A1 transitions ---------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "hours", "wanted"),
    [
        ("gaps", None, {0, 1, 2, 3}),
        ("spin_faults", 6.0, {100, 101, 103}),
        ("reentry", 10.0, {102}),
        ("spin_down", None, {100, 110}),
    ],
)
def test_scenarios_produce_the_table1_flags(name: str, hours: float | None, wanted: set[int]) -> None:
    day = sim_day(name, hours)  # gaps and spin_faults: the days of the fixtures above
    assert wanted <= set(day.flag_labels.tolist())


def test_spin_transitions_come_from_table_a1() -> None:
    table = load_spin_table()
    for name, column in (("spin_up", "spin_up_start_s"), ("spin_down", "spin_down_start_s")):
        sc = load_scenario(name)
        (spec,) = sc.spin_transitions
        assert spec.start_s == getattr(table.rows[spec.row_index], column)
    day = simulate(load_scenario("spin_up"), hours=2.0)
    (ev,) = [e for e in day.events if e.kind == KIND_SPIN_TRANSITION]
    row = table.rows[int(ev.value)]
    assert (ev.start_s, ev.end_s) == (row.spin_up_start_s, row.full_spin_s)


# -- items 10-11: RTSF data --------------------------------------------------------------------
def test_torquer_error_and_wheel_quirks() -> None:
    m_true = np.array([[1.0, 2.0, -3.0], [0.5, 0.0, 4.0]])
    mta = MtaParams(scale_factor_error=(0.05, -0.03, 0.04), misalignment_deg=(0.6, -0.5, 0.6))
    cmd = sample_mta(np.array([0.0, 5.0]), m_true, params=mta).dipole_body_Am2
    assert np.allclose(cmd @ mta.dipole_matrix().T, m_true)  # m_true = M m_cmd
    rng = np.random.default_rng(1)
    w = sample_wheel(np.arange(3.0), np.array([200.0, 210.0, 220.0]),
                     params=WheelParams(noise_rps=0.0, sign=-1.0), rng=rng).speed_rps
    assert np.array_equal(w, [-200.0, -210.0, -220.0])  # seed 002 Figure 5: wrong sign
    held = sample_wheel(np.arange(3.0), np.array([200.0, 210.0, 220.0]),
                        params=WheelParams(noise_rps=0.0, hold_first=True), rng=rng).speed_rps
    assert np.array_equal(held, [200.0, 200.0, 200.0])  # seed 002 Figure 3: constant speed


def test_real_time_stream_is_half_a_second() -> None:
    day = simulate(load_scenario("realtime_pb705"), hours=0.1)
    for rec in (day.fss, day.tam, day.wheel, day.mta):
        assert np.all(np.diff(rec.t_s) == 0.5)  # seed 002 section 4: 0.5 s real time


def test_bag_carries_assumed_truth_rs_truth_and_event_fields(midnight: SimDay, tmp_path: Path) -> None:
    day = simulate(load_scenario("reentry"), hours=0.5)
    path = tmp_path / "day.mcap"
    write_telemetry_bag(path, TelemetryStreams.from_sim_day(day))
    meta = json.loads(read_bag_metadata(path)[ASSUMED_TRUTH_KEY])
    sc = day.scenario
    assert np.allclose(meta["inertia_kgm2"], sc.spacecraft.inertia())
    assert meta["wheel_inertia_kgm2"] == sc.spacecraft.wheel_inertia_kgm2
    # the rod field stays in the raw MF sets with this coupling (seed 000 Appendix B)
    assert np.allclose(meta["rod_to_tam_T_per_Am2"], sc.sensors.tam.coupling())
    back = read_telemetry_bag(path)
    assert back.rs_truth is not None and day.rs_truth is not None
    assert np.array_equal(back.rs_truth.jitter_s, day.rs_truth.jitter_s)
    ev = next(e for e in back.events if e.kind == KIND_EPHEMERIS_OFFSET)
    want = next(e for e in day.events if e.kind == KIND_EPHEMERIS_OFFSET)
    assert ev.value_end == want.value_end and ev.model == want.model
    assert back.ps is not None and back.rs is not None
    assert np.array_equal(back.ps.q_mdf_gei_body, day.ps.q_mdf_gei_body, equal_nan=True)
    assert np.array_equal(back.rs.mdf_coast, day.rs.mdf_coast)


def test_mdf_tables_carry_mdf_attitude_and_assumed_truth(tmp_path: Path) -> None:
    from sampex_att_ros.io.mdf import read_mdf, write_mdf

    day = simulate(load_scenario("spin_faults"), hours=0.5)
    streams = TelemetryStreams.from_sim_day(day)
    write_mdf(tmp_path / "mdf", streams)
    back = read_mdf(tmp_path / "mdf")
    assert back.metadata == streams.metadata and ASSUMED_TRUTH_KEY in back.metadata
    assert back.ps is not None and back.rs is not None
    assert np.array_equal(back.ps.mdf_pitch_rad, day.ps.mdf_pitch_rad, equal_nan=True)
    assert np.array_equal(back.rs.q_mdf_gei_body, day.rs.q_mdf_gei_body, equal_nan=True)


def test_latest_quaternion_of_the_day_rule() -> None:
    from sampex_att_ros.sim.mdf_attitude import latest_of_day

    d = 10 * SECONDS_PER_DAY
    t_as = np.array([d - 50.0, d + 100.0, d + 160.0, d + SECONDS_PER_DAY + 30.0])
    t = np.array([d - 10.0, d + 2.0, d + 100.0, d + 150.0, d + 9000.0, d + SECONDS_PER_DAY + 1.0])
    # before the first AS set of its day a PS set takes that first set, not the previous day's
    assert latest_of_day(t_as, t).tolist() == [0, 1, 1, 1, 2, 3]
    assert latest_of_day(t_as, np.array([d + 3 * SECONDS_PER_DAY])).tolist() == [-1]


def test_ps_phase_is_the_first_rs_stamp_modulo_6() -> None:
    from sampex_att_ros.sim.telemetry import ps_phase_of_day

    d = 20 * SECONDS_PER_DAY
    stamps = np.array([d + 44.0, d + 50.0, d + SECONDS_PER_DAY + 3.0])
    phases = ps_phase_of_day(stamps, np.array([d, d + SECONDS_PER_DAY, d + 2 * SECONDS_PER_DAY]),
                             default_phase_s=5.0)
    assert phases == {d: 2.0, d + SECONDS_PER_DAY: 3.0, d + 2 * SECONDS_PER_DAY: 5.0}


def test_unknown_table_a1_row_is_refused_with_the_rows() -> None:
    import yaml  # type: ignore[import-untyped]

    from sampex_att_ros.core.errors import ScenarioError
    from sampex_att_ros.sim.scenarios import parse_scenario, scenario_dir

    data = yaml.safe_load((scenario_dir() / "spin_up.yaml").read_text())
    data["spin_transition"]["table_a1_row"] = "1996/240"
    with pytest.raises(ScenarioError, match=r"spin_transition.*no row starting on '1996/240'.*1996/239"):
        parse_scenario(data, source="x.yaml")
    data["spin_transition"]["table_a1_row"] = "1996/032"  # a 1996 test: no full-spin time
    with pytest.raises(ScenarioError, match="spin_up times are not known"):
        parse_scenario(data, source="x.yaml")


def test_flag_labels_travel_as_events(spin_faults: SimDay) -> None:
    from sampex_att_ros.core.streams.truth import KIND_FLAG_LABEL

    ps = spin_faults.ps
    rebuilt = np.full(len(ps), -1)
    for e in spin_faults.events:
        if e.kind == KIND_FLAG_LABEL:
            rebuilt[(ps.t_s >= e.start_s) & (ps.t_s < e.end_s)] = int(e.value)
    assert np.array_equal(rebuilt, spin_faults.flag_labels)
