"""Onboard ACS core: gating, eclipse sunline hold, AS rule, spin mode, PS interpolation,
pairing, chunking invariance and bad input (seed 000 sections 2-4, 6)."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.acs.config import (
    REASON_BAD_INPUT,
    REASON_NO_EPHEMERIS,
    REASON_NO_SUN,
    REASON_NONE,
    REASON_SUN_B_ECLIPSE,
    REASON_SUN_B_SUNLIT,
    AcsConfig,
)
from sampex_att_ros.core.acs.processor import AcsOutput, AcsProcessor
from sampex_att_ros.core.acs.stream import AcsStream, acs_from_streams, run_streams
from sampex_att_ros.core.astro.frames import rotation_angle_rad
from sampex_att_ros.core.errors import AcsConfigError
from sampex_att_ros.core.kit.triad import triad_q
from sampex_att_ros.core.streams.ps_interp import interpolate_ps
from sampex_att_ros.core.streams.records import FssSamples, PsSets, TamSamples
from sampex_att_ros.core.streams.stamps import TIME_JUMP, StampFilter

T0 = 710_553_600.0  # 1992-07-08


def run_acs(*, config: AcsConfig | None = None, **arrays: Any) -> AcsOutput:
    """The onboard ACS in one call: :meth:`AcsProcessor.process` of a fresh processor over
    aligned per-sample arrays, the stamps checked with the time-jump rule of
    core.streams.stamps (``config.max_time_jump_s``) as the streaming path does."""
    proc = AcsProcessor(config)
    t = np.atleast_1d(np.asarray(arrays.pop("t_s"), dtype=np.float64))
    codes = StampFilter(max_jump_s=proc.config.max_time_jump_s).classify(t, final=True)
    return proc.process(t_s=t, time_jump=codes == TIME_JUMP, **arrays)


def _truth(t: np.ndarray, rate_rps: float) -> Rotation:
    """Body +Y on the GEI +X sunline, rotating about it at ``rate_rps``."""
    base = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2])
    return base * Rotation.from_rotvec(np.outer(rate_rps * (t - T0), [0.0, 1.0, 0.0]))


def _field(t: np.ndarray, sun_b_deg: float | None = None) -> np.ndarray:
    """A field turning slowly; or at a fixed angle from the +X sunline."""
    if sun_b_deg is not None:
        a = math.radians(sun_b_deg)
        return np.tile([3e-5 * math.cos(a), 0.0, 3e-5 * math.sin(a)], (t.size, 1))
    ph = 2 * np.pi * (t - T0) / 5800.0
    return 3e-5 * np.stack([0.3 * np.cos(ph), np.sin(ph), np.cos(ph)], axis=1)


def _arrays(n: int, dt: float = 5.0, rate: float = 0.001, sun_b_deg: float | None = None) -> dict:
    t = T0 + dt * np.arange(n)
    rot = _truth(t, rate)
    sun_gei = np.tile([1.0, 0.0, 0.0], (n, 1))
    b_gei = _field(t, sun_b_deg)
    return {
        "t_s": t, "sun_body": rot.apply(sun_gei, inverse=True), "sun_present": np.ones(n, bool),
        "b_body_T": rot.apply(b_gei, inverse=True), "sun_model_gei": sun_gei, "b_model_gei_T": b_gei,
        "in_eclipse": np.zeros(n, bool), "q_true": rot.as_quat(),
    }


def _run(a: dict, **cfg: object) -> AcsOutput:
    kw = {k: v for k, v in a.items() if k != "q_true"}
    return run_acs(**kw, config=AcsConfig(**cfg))  # type: ignore[arg-type]


def _streams(
    n: int, dt: float = 5.0, rate: float = 0.001
) -> tuple[FssSamples, TamSamples, PsSets, np.ndarray]:
    a = _arrays(n, dt, rate)
    t = a["t_s"]
    ps_t = T0 - 3.0 + 6.0 * np.arange(int(n * dt / 6) + 3)
    m = ps_t.size
    ps = PsSets(t_s=ps_t, sequence=np.arange(m), r_gei_m=np.ones((m, 3)), v_gei_mps=np.ones((m, 3)),
                lat_rad=np.zeros(m), lon_rad=np.zeros(m), alt_m=np.zeros(m), b_model_gei_T=_field(ps_t),
                sun_gei=np.tile([1.0, 0.0, 0.0], (m, 1)), in_eclipse=np.zeros(m, bool))
    fss = FssSamples(t_s=t.copy(), sun_present=np.ones(n, bool), alpha_rad=np.zeros(n), beta_rad=np.zeros(n),
                     sun_body=a["sun_body"])
    return fss, TamSamples(t_s=t.copy(), b_body_T=a["b_body_T"]), ps, a["q_true"]


# -- TRIAD and AS rule ------------------------------------------------------------------------
def test_noise_free_solution_is_the_truth_and_as_sets_follow_the_1_deg_rule() -> None:
    a = _arrays(2000, rate=0.001)
    out = _run(a)
    assert not out.coast.any() and np.all(out.reason == REASON_NONE)
    assert np.max(rotation_angle_rad(out.q_gei_body, a["q_true"])) < 1e-9
    idx = np.flatnonzero(out.emit)
    assert idx[0] == 0
    # every AS set is >= 1 deg from the previous one; every sample in between is < 1 deg from it
    for k0, k1 in itertools.pairwise(idx):
        ang = np.degrees(rotation_angle_rad(out.q_gei_body[k0], out.q_gei_body[k0 + 1:k1 + 1]))
        assert ang[-1] >= 1.0 and np.all(ang[:-1] < 1.0)
    # 0.001 rad/s at 5 s: 0.286 deg a sample, so every 4th sample
    assert np.all(np.diff(idx) == 4)
    np.testing.assert_array_equal(out.as_sets().t_s, a["t_s"][idx])
    assert not out.spin.any()


def test_as_threshold_is_a_parameter() -> None:
    a = _arrays(400, rate=0.001)
    assert np.all(np.diff(np.flatnonzero(_run(a, as_threshold_deg=2.0).emit)) == 7)


# -- coast gating -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sun_b_deg", "eclipse", "reason"),
    [
        (4.0, False, REASON_SUN_B_SUNLIT),
        (176.0, False, REASON_SUN_B_SUNLIT),
        (6.0, False, REASON_NONE),
        (174.0, False, REASON_NONE),
        (39.0, True, REASON_SUN_B_ECLIPSE),
        (141.0, True, REASON_SUN_B_ECLIPSE),
        (41.0, True, REASON_NONE),
        (139.0, True, REASON_NONE),
        (20.0, False, REASON_NONE),
    ],
)
def test_coast_gating_thresholds(sun_b_deg: float, eclipse: bool, reason: int) -> None:
    a = _arrays(3, sun_b_deg=sun_b_deg)
    a["in_eclipse"][1:] = eclipse
    a["sun_present"][1:] = not eclipse
    out = _run(a)
    assert out.reason[0] == (REASON_SUN_B_SUNLIT if sun_b_deg in (4.0, 176.0) else REASON_NONE)
    assert np.all(out.reason[1:] == reason)
    assert np.all(out.coast[1:] == (reason != REASON_NONE))
    assert np.all(np.isnan(out.q_gei_body[1:]) == (reason != REASON_NONE))
    assert not np.any(out.emit[1:] & out.coast[1:])
    np.testing.assert_allclose(out.sun_b_angle_rad, math.radians(sun_b_deg), atol=1e-12)
    assert np.all(out.in_eclipse[1:] == eclipse)


def test_gating_parameters_and_disable() -> None:
    a = _arrays(3, sun_b_deg=8.0)
    assert np.all(_run(a).reason == REASON_NONE)
    assert np.all(_run(a, coast_sunlit_deg=10.0).reason == REASON_SUN_B_SUNLIT)
    out = _run(a, coast_sunlit_deg=10.0, gating_enabled=False)
    assert np.all(out.reason == REASON_NONE) and np.all(np.isfinite(out.q_gei_body))
    a["in_eclipse"][:] = True
    assert np.all(_run(a, coast_eclipse_deg=5.0).reason == REASON_NONE)


def test_eclipse_uses_the_last_measured_body_sunline() -> None:
    a = _arrays(40, rate=0.0)
    rng = np.random.default_rng(5)
    a["sun_present"][10:30] = False
    a["in_eclipse"][10:30] = True
    a["sun_body"][10:30] = rng.normal(size=(20, 3))  # garbage, must be ignored
    # the body sunline measured at sample 9, slightly off +Y
    held = np.array([0.02, 1.0, -0.01]) / np.linalg.norm([0.02, 1.0, -0.01])
    a["sun_body"][9] = held
    out = _run(a)
    assert np.all(out.in_eclipse[10:30]) and not out.in_eclipse[:10].any()
    want = triad_q(sun_body=np.tile(held, (20, 1)), b_body=a["b_body_T"][10:30],
                   sun_ref=a["sun_model_gei"][10:30], b_ref=a["b_model_gei_T"][10:30])
    np.testing.assert_allclose(out.q_gei_body[10:30], want, atol=1e-15)
    assert not out.sun_measured[10:30].any() and out.sun_measured[:10].all()


def test_sunlight_without_sun_measurement_coasts_no_sun_not_held() -> None:
    # The audit case (sun acquisition): in sunlight (PS flag) the FSS loses the sun; the
    # body sunline of 10 min ago is NOT used (the attitude has moved since): coast NO_SUN.
    a = _arrays(200, rate=0.001)
    a["sun_present"][50:] = False
    a["sun_body"][50:] = 0.0
    out = _run(a)
    assert np.all(out.reason[:50] == REASON_NONE) and np.all(out.reason[50:] == REASON_NO_SUN)
    assert np.all(np.isnan(out.q_gei_body[50:])) and not out.emit[50:].any()
    assert not out.in_eclipse.any()  # the eclipse flag is the PS flag only
    np.testing.assert_array_equal(out.sun_measured, np.arange(200) < 50)
    # the same samples in PS eclipse: the held sunline is used, with the 40 deg gate
    b = dict(a, in_eclipse=np.arange(200) >= 50)
    out_b = _run(b)
    assert np.all(out_b.reason[50:] == REASON_NONE) and out_b.in_eclipse[50:].all()
    b30 = _arrays(5, sun_b_deg=30.0)
    b30["sun_present"][2:] = False
    b30["in_eclipse"][2:] = True
    assert np.all(_run(b30).reason[2:] == REASON_SUN_B_ECLIPSE)
    # a measured sunline in PS eclipse (penumbra): measured vector, eclipse gate
    b30["sun_present"][:] = True
    out30 = _run(b30)
    assert np.all(out30.reason[2:] == REASON_SUN_B_ECLIPSE) and out30.sun_measured.all()
    # optional short sunlit hold: 12 s covers the samples 5 and 10 s after the last measurement
    c = _arrays(10)
    c["sun_present"][2:] = False
    out_c = _run(c, sun_hold_sunlit_s=12.0)
    assert np.all(out_c.reason[:4] == REASON_NONE) and np.all(out_c.reason[4:] == REASON_NO_SUN)


def test_no_sunline_yet_and_hold_limit() -> None:
    a = _arrays(10)
    a["sun_present"][:4] = False
    out = _run(a)
    assert np.all(out.reason[:4] == REASON_NO_SUN) and np.all(out.reason[4:] == REASON_NONE)
    a = _arrays(10)
    a["sun_present"][2:] = False
    a["in_eclipse"][2:] = True
    out = _run(a, sun_hold_max_s=12.0)  # last measured at sample 1: held 5 and 10 s, not 15 s
    assert np.all(out.reason[:4] == REASON_NONE)
    assert np.all(out.reason[4:] == REASON_NO_SUN)


def test_as_rule_equals_a_plain_loop_with_mixed_rates() -> None:
    """The bulk path (an AS set at every sample) and the windowed search agree with the rule
    written as a plain loop: an AS set when >= 1 deg from the last one."""
    rng = np.random.default_rng(8)
    n = 3000
    step_deg = np.repeat(rng.choice([0.2, 0.7, 1.3, 3.0], n // 100), 100) * rng.uniform(0.9, 1.1, n)
    t = T0 + np.arange(n, dtype=float)
    rot = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]) * Rotation.from_rotvec(
        np.outer(np.radians(np.cumsum(step_deg)), [0.0, 1.0, 0.0]))
    b_gei = _field(t)
    a = {"t_s": t, "sun_body": rot.apply(np.tile([1.0, 0.0, 0.0], (n, 1)), inverse=True),
         "sun_present": np.ones(n, bool), "b_body_T": rot.apply(b_gei, inverse=True),
         "sun_model_gei": np.tile([1.0, 0.0, 0.0], (n, 1)), "b_model_gei_T": b_gei,
         "in_eclipse": np.zeros(n, bool)}
    out = run_acs(**a, config=AcsConfig(spin_mode="nonspin"))
    want = np.zeros(n, bool)
    last = None
    for i in range(n):
        if last is None or np.degrees(rotation_angle_rad(out.q_gei_body[i], out.q_gei_body[last]))[0] >= 1.0:
            want[i] = True
            last = i
    np.testing.assert_array_equal(out.emit, want)
    assert 0.2 < want.mean() < 0.9  # both long fire-every-sample runs and sparse stretches


# -- spin mode --------------------------------------------------------------------------------
@pytest.mark.parametrize(("dt", "gap"), [(5.0, 5.0), (1.0, 6.0), (0.5, 6.0), (2.0, 6.0), (4.0, 4.0)])
def test_spin_mode_as_cadence(dt: float, gap: float) -> None:
    a = _arrays(int(120 / dt), dt=dt, rate=0.1053)  # 1 rpm
    out = _run(a, spin_mode="spin")
    d = np.diff(a["t_s"][out.emit])
    np.testing.assert_allclose(d, gap)
    assert np.all(d <= 6.0)


def test_spin_mode_is_detected_from_the_rate() -> None:
    spin = _run(_arrays(100, dt=1.0, rate=0.1053))
    assert spin.spin[1:].all() and not spin.spin[0]
    np.testing.assert_allclose(np.diff(spin.t_s[spin.emit])[1:], 6.0)
    slow = _run(_arrays(100, dt=1.0, rate=0.001))
    assert not slow.spin.any()
    forced_off = _run(_arrays(100, dt=1.0, rate=0.1053), spin_mode="nonspin")
    assert not forced_off.spin.any() and forced_off.emit.all()  # 6 deg per sample > 1 deg


def _arrays_rates(rates: np.ndarray, dt: float, sun_b_deg: float) -> dict:
    """Like :func:`_arrays` with a per-step rotation rate (rad/s) about the sunline."""
    n = rates.size + 1
    t = T0 + dt * np.arange(n)
    phi = np.concatenate([[0.0], np.cumsum(rates * dt)])
    rot = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]) * Rotation.from_rotvec(np.outer(phi, [0.0, 1.0, 0.0]))
    sun_gei = np.tile([1.0, 0.0, 0.0], (n, 1))
    b_gei = _field(t, sun_b_deg)
    return {
        "t_s": t, "sun_body": rot.apply(sun_gei, inverse=True), "sun_present": np.ones(n, bool),
        "b_body_T": rot.apply(b_gei, inverse=True), "sun_model_gei": sun_gei, "b_model_gei_T": b_gei,
        "in_eclipse": np.zeros(n, bool),
    }


def test_spin_detection_has_hysteresis_and_a_noisy_rate_does_not_flap() -> None:
    rng = np.random.default_rng(11)
    thr = AcsConfig().spin_rate_threshold_rps
    # rates scattered around the threshold (+-30 %), then a clear slow-down below half of it
    noisy = thr * (1.0 + rng.uniform(-0.3, 0.3, 300))
    noisy[0] = 1.2 * thr  # enter at once
    rates = np.concatenate([noisy, np.full(50, 0.2 * thr)])
    a = _arrays_rates(rates, dt=1.0, sun_b_deg=60.0)
    out = _run(a)
    assert out.spin[1:301].all()  # entered at the first rate and held through the noise
    assert not out.spin[302:].any()  # left once the rate fell below spin_exit_fraction * threshold
    # without hysteresis (exit fraction 1) the same rates flap
    flappy = _run(a, spin_exit_fraction=1.0)
    assert np.count_nonzero(np.diff(flappy.spin[1:301].astype(int)) != 0) > 50
    # entering needs a rate above the threshold: below it (but above half) spin stays off
    mid = _run(_arrays_rates(np.full(100, 0.7 * thr), dt=1.0, sun_b_deg=60.0))
    assert not mid.spin.any()
    # any chunking gives the same spin states and AS sets
    kw = {k: v for k, v in a.items()}
    proc = AcsProcessor(AcsConfig())
    parts = []
    cuts = np.unique(np.concatenate([[0, rates.size + 1], rng.integers(0, rates.size + 1, 40)]))
    for lo, hi in itertools.pairwise(cuts):
        parts.append(proc.process(**{k: v[lo:hi] for k, v in kw.items()}))
    got = AcsOutput.concat(parts)
    np.testing.assert_array_equal(got.spin, out.spin)
    np.testing.assert_array_equal(got.emit, out.emit)


@pytest.mark.parametrize(("sun_b_deg", "detected"),
                         [(12.0, False), (168.0, False), (16.0, True), (90.0, True)])
def test_spin_rates_near_the_coast_gate_are_ignored(sun_b_deg: float, detected: bool) -> None:
    # 1 rpm, solved (sun-B above the 5 deg gate) but within 10 deg of it: no rate is trusted
    out = _run(_arrays(60, dt=1.0, rate=0.1053, sun_b_deg=sun_b_deg))
    assert (~out.coast).all()
    assert out.spin[1:].all() if detected else not out.spin.any()


# -- PS interpolation and pairing --------------------------------------------------------------
def test_interpolate_ps_between_bracketing_sets() -> None:
    _fss, _tam, ps, _ = _streams(50)
    t = np.array([ps.t_s[2], ps.t_s[2] + 1.5, ps.t_s[0] - 0.1, ps.t_s[-1] + 0.1, ps.t_s[-1]])
    sun, b, _ecl, valid = interpolate_ps(ps, t)
    np.testing.assert_array_equal(valid, [True, True, False, False, True])
    np.testing.assert_array_equal(b[0], ps.b_model_gei_T[2])
    np.testing.assert_allclose(b[1], 0.75 * ps.b_model_gei_T[2] + 0.25 * ps.b_model_gei_T[3], rtol=1e-14)
    assert np.all(np.isnan(b[2:4]))
    np.testing.assert_allclose(np.linalg.norm(sun[valid], axis=1), 1.0)
    # a gap in the PS sets longer than ps_max_gap_s is not interpolated across
    gap = ps.select(np.arange(len(ps)) % 20 < 10)
    _, _, _, v2 = interpolate_ps(gap, ps.t_s[10:12] + 1.0, max_gap_s=60.0)
    assert not v2.any()


def test_acs_from_streams_interpolates_and_waits_for_the_first_ps_set() -> None:
    fss, tam, ps, q_true = _streams(600)
    late = ps.select(ps.t_s > T0 + 100.0)
    out, counters = run_streams(fss, tam, late)
    before = tam.t_s < late.t_s[0]
    assert before.sum() > 10
    # not a fault: reason NO_EPHEMERIS, counted as waiting, nothing counted as rejected
    assert np.all(out.reason[before] == REASON_NO_EPHEMERIS)
    assert counters["waiting_for_ephemeris"] == before.sum() and counters["no_ephemeris"] == 0
    assert not any(v for k, v in counters.items() if "rejected" in k or "dropped" in k or "bad" in k)
    ok = ~out.coast
    assert ok.sum() == (~before).sum()
    # interpolated model: within 1e-6 rad of truth (nearest-set would be ~1e-3)
    assert np.max(rotation_angle_rad(out.q_gei_body[ok], q_true[ok])) < 1e-6


def test_pairing_uses_latest_fss_not_older_than_max_age() -> None:
    fss, tam, ps, _ = _streams(40)
    # FSS only every 20 s, 1 s before the TAM samples
    sel = np.arange(40) % 4 == 0
    f2 = FssSamples(t_s=fss.t_s[sel] - 1.0, sun_present=fss.sun_present[sel], alpha_rad=fss.alpha_rad[sel],
                    beta_rad=fss.beta_rad[sel], sun_body=fss.sun_body[sel])
    out = acs_from_streams(f2, tam, ps, AcsConfig(fss_max_age_s=6.0))
    fresh = (np.arange(40) % 4 == 0) | (np.arange(40) % 4 == 1)  # 1 s and 6 s old
    np.testing.assert_array_equal(out.sun_measured, fresh)
    np.testing.assert_array_equal(out.reason, np.where(fresh, REASON_NONE, REASON_NO_SUN))


# -- streaming == batch -----------------------------------------------------------------------
def _feed_interleaved(stream: AcsStream, recs: dict, rng: np.random.Generator, window_s: float) -> list:
    """Feed the records in random chunks of 1-6 samples, in a random interleaving of the
    streams that keeps them within ``window_s`` (stamp time) of each other, as a replay does."""
    parts = []
    cursors = dict.fromkeys(recs, 0)
    add = {"fss": stream.add_fss, "tam": stream.add_tam, "ps": stream.add_ps}
    while any(cursors[k] < len(recs[k]) for k in recs):
        nxt = {k: recs[k].t_s[cursors[k]] for k in recs if cursors[k] < len(recs[k])}
        lead = min(nxt.values())
        k = str(rng.choice([k for k, t in nxt.items() if t <= lead + window_s]))
        step = int(rng.integers(1, 7))
        idx = np.arange(len(recs[k]))
        sel = (idx >= cursors[k]) & (idx < cursors[k] + step)
        cursors[k] += step
        parts.append(add[k](recs[k].select(sel)))
    parts.append(stream.flush())
    return parts


@pytest.mark.parametrize(("rate", "dt"), [(0.004, 5.0), (0.1053, 1.0)])
def test_random_chunking_and_message_interleaving_give_identical_output(rate: float, dt: float) -> None:
    fss, tam, ps, _ = _streams(900, dt=dt, rate=rate)
    full = acs_from_streams(fss, tam, ps)
    spin_case = rate > 0.05
    assert full.spin[1:].all() if spin_case else not full.spin.any()
    if spin_case:  # the spin AS rule really is in force: one AS set every 6 s
        np.testing.assert_allclose(np.diff(full.t_s[full.emit])[1:], 6.0)
    for seed in (11, 12):
        stream = AcsStream()
        parts = _feed_interleaved(stream, {"fss": fss, "tam": tam, "ps": ps},
                                  np.random.default_rng(seed), window_s=120.0)
        got = AcsOutput.concat(parts)
        for f in dataclasses.fields(AcsOutput):
            np.testing.assert_array_equal(getattr(got, f.name), getattr(full, f.name), err_msg=f.name)
        assert stream.pending == 0


def test_processor_chunks_equal_one_call() -> None:
    a = _arrays(500, dt=1.0, rate=0.03)
    a["sun_present"][100:200] = False
    kw = {k: v for k, v in a.items() if k != "q_true"}
    whole = run_acs(**kw)
    proc = AcsProcessor()
    cuts = [0, 1, 2, 50, 51, 199, 300, 500]
    parts = [proc.process(**{k: v[i:j] for k, v in kw.items()})
             for i, j in itertools.pairwise(cuts)]
    got = AcsOutput.concat(parts)
    for f in dataclasses.fields(AcsOutput):
        np.testing.assert_array_equal(getattr(got, f.name), getattr(whole, f.name), err_msg=f.name)


# -- bad input --------------------------------------------------------------------------------
def test_bad_vectors_and_stamps_are_counted_not_fatal() -> None:
    a = _arrays(20)
    a["b_body_T"][2] = np.nan
    a["b_body_T"][3] = 0.0
    a["b_model_gei_T"][4] = np.nan
    a["sun_body"][5] = [np.nan, 1.0, 0.0]  # sun present but bad: no sunline in sunlight, counted
    a["t_s"][7] = a["t_s"][6]  # duplicate
    a["t_s"][9] = a["t_s"][8] - 100.0  # out of order
    a["t_s"][11] = np.nan
    proc = AcsProcessor()
    kw = {k: v for k, v in a.items() if k != "q_true"}
    out = proc.process(**kw)
    assert np.all(out.reason[[2, 3, 4, 7, 9, 11]] == REASON_BAD_INPUT)
    np.testing.assert_array_equal(np.flatnonzero(out.dropped), [7, 9, 11])
    assert out.reason[5] == REASON_NO_SUN and not out.sun_measured[5] and not out.in_eclipse[5]
    good = np.setdiff1d(np.arange(20), [2, 3, 4, 5, 7, 9, 11])
    assert np.all(np.isfinite(out.q_gei_body[good]))
    c = proc.counters
    assert (c["rejected_bad_field"], c["rejected_bad_model"], c["rejected_bad_sunline"]) == (2, 1, 1)
    assert (c["dropped_duplicate"], c["dropped_out_of_order"], c["dropped_bad_stamp"]) == (1, 1, 1)
    assert c["samples"] == 20 and c["solutions"] == len(good)


def test_stream_bad_fss_and_ps_inputs_are_counted() -> None:
    fss, tam, ps, _ = _streams(60)
    ps_sun = ps.sun_gei.copy()
    ps_sun[5] = np.nan
    ps_t = ps.t_s.copy()
    ps_t[8] = ps_t[7]  # duplicate
    ps_t[12] = ps_t[3]  # out of order
    bad_ps = dataclasses.replace(ps, sun_gei=ps_sun, t_s=ps_t)
    fss_vec = fss.sun_body.copy()
    fss_vec[4] = 0.0
    fss_t = fss.t_s.copy()
    fss_t[6] = fss_t[5]
    bad_fss = dataclasses.replace(fss, sun_body=fss_vec, t_s=fss_t)
    out, c = run_streams(bad_fss, tam, bad_ps)
    assert (c["ps_dropped_bad"], c["ps_dropped_duplicate"], c["ps_dropped_out_of_order"]) == (1, 1, 1)
    assert (c["fss_bad_vector"], c["fss_dropped_duplicate"]) == (1, 1)
    assert len(out) == 60 and np.count_nonzero(~out.coast) >= 55
    # no FSS and no PS at all: every sample rejected, no crash
    out2, c2 = run_streams(None, tam, None)
    assert np.all(out2.reason == REASON_NO_EPHEMERIS) and c2["waiting_for_ephemeris"] == 60


def test_config_errors_name_the_parameter() -> None:
    with pytest.raises(AcsConfigError, match="coast_sunlit_deg"):
        AcsConfig(coast_sunlit_deg=95.0)
    with pytest.raises(AcsConfigError, match="spin_mode"):
        AcsConfig(spin_mode="sometimes")
    with pytest.raises(AcsConfigError, match="spin_interval_s"):
        AcsConfig(spin_interval_s=0.0)
    with pytest.raises(AcsConfigError, match="bogus"):
        AcsConfig.from_mapping({"bogus": 1})


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("as_threshold_deg", math.inf), ("as_threshold_deg", 720.0), ("as_threshold_deg", 0.0),
        ("as_threshold_deg", math.nan), ("coast_sunlit_deg", math.nan), ("coast_eclipse_deg", -1.0),
        ("spin_rate_threshold_rps", math.inf), ("spin_exit_fraction", 0.0), ("spin_exit_fraction", 1.5),
        ("spin_detect_max_gap_s", math.nan), ("spin_interval_s", math.inf), ("fss_max_age_s", -2.0),
        ("ps_max_gap_s", math.inf), ("sun_hold_max_s", math.inf), ("sun_hold_sunlit_s", math.nan),
        ("max_time_jump_s", math.inf), ("max_wait_s", math.inf),
    ],
)
def test_non_finite_and_out_of_range_values_name_the_field(name: str, value: float) -> None:
    with pytest.raises(AcsConfigError, match=rf"AcsConfig\.{name}: expected a finite number"):
        AcsConfig(**{name: value})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("name", "value", "expected"),
    [
        ("coast_sunlit_deg", "abc", "expected a number, got 'abc' (str)"),
        ("coast_eclipse_deg", True, "expected a number, got True (bool)"),
        ("gating_enabled", "no", "expected bool, got 'no' (str)"),
        ("gating_enabled", 1, "expected bool, got 1 (int)"),
        ("spin_mode", True, "use auto, spin or nonspin"),
        ("spin_mode", 3, "expected str"),
        ("max_wait_s", None, "expected a number, got None"),
    ],
)
def test_every_field_is_type_checked(name: str, value: object, expected: str) -> None:
    pattern = f"AcsConfig.{name}: .*" + re.escape(expected)
    with pytest.raises(AcsConfigError, match=pattern):
        AcsConfig(**{name: value})  # type: ignore[arg-type]


def test_config_from_mapping_converts_ints_and_names_unknown_keys() -> None:
    cfg = AcsConfig.from_mapping({"coast_sunlit_deg": 6, "spin_mode": "nonspin"})
    assert cfg.coast_sunlit_deg == 6.0 and isinstance(cfg.coast_sunlit_deg, float)
    with pytest.raises(AcsConfigError, match=r"p\.yaml: unknown ACS parameter\(s\) coast_sunlt_deg, zz"):
        AcsConfig.from_mapping({"coast_sunlt_deg": 6.0, "zz": 1}, source="p.yaml")
    with pytest.raises(AcsConfigError, match=r"p\.yaml: AcsConfig\.gating_enabled"):
        AcsConfig.from_mapping({"gating_enabled": "no"}, source="p.yaml")


def test_degenerate_measured_pair_and_ps_gap_have_their_own_counters() -> None:
    a = _arrays(10)
    a["b_body_T"][3] = a["sun_body"][3] * 3e-5  # measured field along the measured sunline
    proc = AcsProcessor()
    out = proc.process(**{k: v for k, v in a.items() if k != "q_true"})
    assert out.reason[3] == REASON_BAD_INPUT
    c = proc.counters
    assert c["rejected_degenerate_pair"] == 1 and c["rejected_bad_field"] == 0
    # a PS gap longer than ps_max_gap_s after the ephemeris started: no_ephemeris, not waiting
    fss, tam, ps, _ = _streams(120)
    holed = ps.select((ps.t_s < T0 + 200.0) | (ps.t_s > T0 + 400.0))
    out2, c2 = run_streams(fss, tam, holed)
    in_gap = (tam.t_s > T0 + 200.0) & (tam.t_s < T0 + 393.0)
    assert np.all(out2.reason[in_gap] == REASON_NO_EPHEMERIS)
    assert c2["no_ephemeris"] >= in_gap.sum() and c2["waiting_for_ephemeris"] == 0


def test_shape_errors_name_the_field() -> None:
    a = _arrays(5)
    kw = {k: v for k, v in a.items() if k != "q_true"}
    kw["b_body_T"] = kw["b_body_T"][:4]
    with pytest.raises(ValueError, match="b_body_T"):
        run_acs(**kw)


def test_node_parameter_checks_are_the_config_ranges() -> None:
    """The node checks a value with its field's ParamInfo (nodes/params.py): the config's ranges."""
    for f in dataclasses.fields(AcsConfig):
        info = AcsConfig.spec(f.name)
        if f.type == "float":
            assert info.problem(math.inf) is not None and info.problem(math.nan) is not None, f.name
            assert info.problem(getattr(AcsConfig(), f.name)) is None, f.name
    info = AcsConfig.spec("as_threshold_deg")
    assert info.problem(720.0) is not None and info.problem(180.0) is None
