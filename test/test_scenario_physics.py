"""Scenario-level physics of the simulated truth (``sim.engine.simulate`` on short spans).

Spin transitions against seed 000 Appendix A, Table A1: the 1996/239 spin-up (start
32343 s, full spin 34569 s) and the 1997/310 spin-down (start 80417 s, complete 82810 s);
then a sweep over every shipped scenario (one representative span each) checking the
physics every law must obey.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from sim_days import sim_day

from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.sun import sun_direction_gei
from sampex_att_ros.sim.control import spin_wheel_reference
from sampex_att_ros.sim.dynamics import angular_momentum_gei, steady_spin_omega
from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.pointing_laws import (
    SPIN_RATE_RPS,
    PointingMode,
    attitude_from_phase,
    boresight_angle_to_rad,
    orr_phase,
    sun_angle_rad,
    wrap_pi,
)
from sampex_att_ros.sim.scenarios import ModeSpec, Scenario, load_scenario, scenario_names

SPIN_UP_START_S = 32343.0 - 28800.0  # offsets from the spin_up scenario start (1996/239/28800)
FULL_SPIN_S = 34569.0 - 28800.0
SPIN_DOWN_START_S = 1000.0  # spin-down of 1997/310: 80417 -> 82810 s, 2393 s
SPIN_DOWN_S = 82810.0 - 80417.0


@pytest.fixture(scope="module")
def spin_up_day() -> SimDay:
    return simulate(load_scenario("spin_up"), hours=(FULL_SPIN_S + 600.0) / 3600.0)


def _at(day: SimDay, offset_s: float) -> int:
    t = day.truth.t_s - day.t_start_s
    i = int(np.argmin(np.abs(t - offset_s)))
    assert abs(t[i] - offset_s) <= 2.5
    return i


def test_spin_up_reaches_full_spin_at_table_a1_time(spin_up_day: SimDay) -> None:
    day = spin_up_day
    tr = day.truth
    t = tr.t_s - day.t_start_s
    ratio = tr.omega_body_rps[:, 1] / SPIN_RATE_RPS
    assert abs(ratio[_at(day, FULL_SPIN_S)] - 1.0) < 0.01
    after = t >= FULL_SPIN_S
    assert np.max(np.abs(ratio[after] - 1.0)) < 0.01
    # ... and not much earlier: the spin-up lasts the 2226 s of Table A1
    assert ratio[_at(day, FULL_SPIN_S - 120.0)] < 0.99
    assert 0.45 < ratio[_at(day, 0.5 * (SPIN_UP_START_S + FULL_SPIN_S))] < 0.55
    # before the spin-up: a non-spinning MORR_RAM day, also where the velocity passes near
    # the sunline (~3090 s) and the ram phase turns at ~0.9 deg/s: the look-ahead limiter
    # keeps the commanded target at the slew limit, and the rotation stays "fairly modest"
    # (seed 000 section 1), i.e. far below the 1 rpm of the spin
    traj = day.trajectory
    assert traj is not None
    before = traj.t_s - day.t_start_s < SPIN_UP_START_S
    limit = load_scenario("spin_up").control.max_slew_rate_rps
    step = traj.t_s[1] - traj.t_s[0]
    assert np.nanmax(np.abs(np.diff(traj.phase_cmd_rad[before]))) <= limit * step + 1e-12
    wy_before = np.abs(tr.omega_body_rps[t < SPIN_UP_START_S, 1])
    assert np.max(wy_before) < 0.1 * SPIN_RATE_RPS


def test_spin_up_mode_label_follows_the_achieved_rate(spin_up_day: SimDay) -> None:
    day = spin_up_day
    tr = day.truth
    t = tr.t_s - day.t_start_s
    assert np.all(tr.mode[t < SPIN_UP_START_S - 2.5] == PointingMode.MORR_RAM)
    ramp = (t > SPIN_UP_START_S + 2.5) & (t < FULL_SPIN_S - 2.5)
    assert np.all(tr.mode[ramp] == PointingMode.SPIN_UP)
    assert np.all(tr.mode[t > FULL_SPIN_S + 2.5] == PointingMode.SPIN)


def test_spin_up_keeps_the_sun_near_plus_y(spin_up_day: SimDay) -> None:
    tr = spin_up_day.truth
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, sun_direction_gei(tr.t_s)))
    assert np.max(sun) < 5.0  # measured 2.4 deg at the stiffness-free point of the ramp
    # wheel: momentum exchange, from about +278 to about -350 rad/s, within the limit
    speed = tr.wheel_speed_rps
    t = tr.t_s - spin_up_day.t_start_s
    assert np.median(speed[t < SPIN_UP_START_S]) > 200.0
    assert np.median(speed[t > FULL_SPIN_S]) < -250.0
    assert np.max(np.abs(speed)) < load_scenario("spin_up").spacecraft.wheel_speed_max_rps


def test_spin_down_completes_at_table_a1_duration() -> None:
    sc = load_scenario("spin")
    end = SPIN_DOWN_START_S + SPIN_DOWN_S
    sc = dataclasses.replace(
        sc,
        modes=(
            ModeSpec(0.0, "spin", {"spin_rate_rps": SPIN_RATE_RPS}),
            ModeSpec(SPIN_DOWN_START_S, "spin_down", {"ramp_s": SPIN_DOWN_S}),
            ModeSpec(end, "orr"),
        ),
    )
    day = simulate(sc, hours=(end + 900.0) / 3600.0)
    tr = day.truth
    t = tr.t_s - day.t_start_s
    wy = tr.omega_body_rps[:, 1]
    rate_orr = 2.0 * math.pi / (86400.0 / sc.orbit_tle().mean_motion_rev_per_day)
    assert np.all(np.abs(wy[t < SPIN_DOWN_START_S] / SPIN_RATE_RPS - 1.0) < 0.01)
    # the last sample of the ramp (after it the ORR law slews the phase at up to 0.2 deg/s)
    last = int(np.flatnonzero(t <= end)[-1])
    assert end - t[last] < 5.0
    assert abs(abs(wy[last]) - rate_orr) < 0.01 * SPIN_RATE_RPS
    assert abs(wy[_at(day, end - 300.0)]) > 0.05 * SPIN_RATE_RPS  # not done early
    ramp = (t > SPIN_DOWN_START_S + 2.5) & (t < end - 2.5)
    assert np.all(tr.mode[ramp] == PointingMode.SPIN_DOWN)
    assert np.all(tr.mode[t > end + 2.5] == PointingMode.ORR)
    assert np.max(np.abs(tr.wheel_speed_rps)) < sc.spacecraft.wheel_speed_max_rps


# ---------------------------------------------------------------- every scenario: sane physics
#
# One representative span per shipped scenario (the start unless the defining feature is
# later), checked against the physics every pointing law must obey.  These are the checks
# that catch a broken law: a spin without a wheel drifting off the sun (the sun outside
# the FSS field, coast everywhere), a slew-limit excursion, a runaway wheel.

SWEEP_SPANS_S: dict[str, tuple[float, float]] = {
    # (offset from the scenario start, duration), s; default (0, 6000): about one orbit
    "coalignment": (2.4 * 3600.0, 5400.0),  # the 3.0 h sunlit co-alignment pass (sun-B < 1 deg)
    "spin_up": (0.0, FULL_SPIN_S + 600.0),  # MORR_RAM incl. the ram turn near 3090 s, spin-up, spin
    "sun_acquisition": (0.0, 7200.0),  # PB705-like acquisition, then 1 h of ORR
    "pb705_wheel_sign": (0.0, 7200.0),  # the same day as sun_acquisition
}
DEFAULT_SPAN_S = (0.0, 6000.0)
SETTLE_S = 600.0  # after each change of the mode label
NON_SPIN = (PointingMode.ORR, PointingMode.MORR_RAM, PointingMode.MORR_NORAM)


def test_coast_occupies_more_of_a_noon_midnight_day() -> None:
    """Seed 000 section 4: coast "could occupy a significant fraction of the day,
    especially when the orbit was in a noon-midnight orientation" (the ACS's own coast
    against the dawn-dusk ORR day of the same summer)."""
    noon = sim_day("noon_midnight", 3.0)
    dawn = sim_day("orr_nominal", 3.0)  # the day of test_onboard_loop's sunline test
    assert np.mean(noon.acs.coast_sun_b) > 0.1
    assert np.mean(noon.acs.coast_sun_b) > 2.0 * np.mean(dawn.acs.coast_sun_b)


def _span_scenario(name: str) -> tuple[Scenario, float]:
    """The scenario restricted to its sweep span: a later offset keeps the orbit (the TLE
    of the original start), the law in force at the offset and the later segments."""
    sc = load_scenario(name)
    offset, duration = SWEEP_SPANS_S.get(name, DEFAULT_SPAN_S)
    if offset > 0.0:
        before = [m for m in sc.modes if m.start_s <= offset][-1:]
        after = [m for m in sc.modes if m.start_s > offset]
        modes = tuple(ModeSpec(max(m.start_s - offset, 0.0), m.mode, dict(m.params)) for m in before + after)
        sc = dataclasses.replace(
            sc, tle=sc.orbit_tle(), start_t_s=sc.start_t_s + offset, modes=modes, faults=()
        )
    return sc, duration


#: Settling time of the pointing loop after the ACS regains a solution (ASSUMED: several
#: times the ~120 s nutation period of seed 002 section 2).
ACS_SETTLE_S = 600.0


def _since_false(t: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """Seconds since ``ok`` was last false (since the span start when it never was)."""
    bad = np.flatnonzero(~ok)
    last = np.full(t.shape, t[0])
    if bad.size:
        k = np.searchsorted(bad, np.arange(t.size), side="right") - 1
        last = np.where(k >= 0, t[bad[np.maximum(k, 0)]], t[0])
    return np.asarray(t - last)


def _since_label_change(t: np.ndarray, mode: np.ndarray) -> np.ndarray:
    """Seconds since the mode label last changed (since the span start at first)."""
    change = np.concatenate([[0], np.flatnonzero(np.diff(mode) != 0) + 1])
    start = t[change][np.searchsorted(change, np.arange(t.size), side="right") - 1]
    return np.asarray(t - start)


@pytest.mark.parametrize("name", scenario_names())
def test_every_scenario_has_sane_physics(name: str) -> None:
    sc, duration = _span_scenario(name)
    day = simulate(sc, hours=duration / 3600.0)
    tr = day.truth
    t = tr.t_s - day.t_start_s
    mode = tr.mode
    craft = sc.spacecraft
    wheel = sc.control.wheel_enabled
    sun_gei = sun_direction_gei(tr.t_s)
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, sun_gei))
    wy = tr.omega_body_rps[:, 1]
    spin = mode == PointingMode.SPIN
    non_spin = np.isin(mode, NON_SPIN)
    ramp = np.isin(mode, (PointingMode.SPIN_UP, PointingMode.SPIN_DOWN))
    acq = mode == PointingMode.SUN_ACQUISITION
    assert spin.any() or non_spin.any()

    # attitude representation
    np.testing.assert_allclose(np.linalg.norm(tr.q_gei_body, axis=1), 1.0, atol=1e-9)

    # wheel: within its limit; at nominal outside spin, at the momentum-exchange speed in
    # spin (about -350 rad/s), untouched when there is no wheel
    speed = tr.wheel_speed_rps
    assert np.max(np.abs(speed)) <= craft.wheel_speed_max_rps
    if not wheel:
        np.testing.assert_allclose(speed, speed[0], atol=1e-9)
    else:
        assert np.all(np.abs(speed[non_spin] - craft.wheel_speed_nominal_rps) < 60.0)
        h_spin = spin_wheel_reference(
            craft.wheel_momentum_nominal_Nms, craft.inertia()[1, 1], SPIN_RATE_RPS, 0.0
        )
        assert np.all(np.abs(speed[spin] - h_spin / craft.wheel_inertia_kgm2) < 40.0)

    # sun on +Y (the FSS boresight).  In full spin +Y cones about the steady spin axis,
    # which the products of inertia put off +Y: 1.3 deg with the spin-mode wheel momentum,
    # 5.1 deg without a wheel (seed 000 Appendix B: "not balanced for spinning around the
    # Y axis"); the rods hold that axis (the total momentum) on the sun.
    if spin.any():
        h_now = float(np.median(speed[spin])) * craft.wheel_inertia_kgm2
        w_ss = steady_spin_omega(craft.inertia(), h_now, SPIN_RATE_RPS)
        offset = math.degrees(math.acos(w_ss[1] / np.linalg.norm(w_ss)))
        assert offset < 6.0
        assert np.max(sun[spin]) < offset + 2.0  # the 2 deg requirement of seed 002 s. 2 about that axis
        l_gei = angular_momentum_gei(
            tr.q_gei_body[spin], tr.omega_body_rps[spin], speed[spin] * craft.wheel_inertia_kgm2,
            craft.inertia(),
        )  # fmt: skip
        cos_l = np.sum(l_gei * sun_gei[spin], axis=1) / np.linalg.norm(l_gei, axis=1)
        assert np.degrees(np.arccos(np.min(cos_l))) < 1.5
    if non_spin.any():  # held on the sun within the 2 deg requirement (seed 002 section 2)
        assert np.max(sun[non_spin]) < 2.0
    if ramp.any():
        assert np.max(sun[ramp]) < 5.0  # transitions: measured 2.4 deg
    if acq.any():  # PB705-like start with the sun in the FSS field (seed 002 s. 5), then acquired
        assert np.all(day.fss.sun_present[day.fss.t_s - day.t_start_s < 600.0])
        assert np.max(sun[acq & (t > 0.8 * 3600.0)]) < 2.0

    # rate about +Y near the mode's nominal rate
    if spin.any():  # 1 rpm, 0.1053 rad/s (seed 000 section 6), rods alone too
        assert np.max(np.abs(wy[spin] / SPIN_RATE_RPS - 1.0)) < 0.02
    traj = day.trajectory
    assert traj is not None
    step = traj.t_s[1] - traj.t_s[0]
    if non_spin.any():  # the slew limit on the commanded target; the truth "fairly modest"
        dphi = np.diff(traj.phase_cmd_rad)
        assert np.nanmax(np.abs(dphi)) <= sc.control.max_slew_rate_rps * step + 1e-12
        assert np.max(np.abs(wy[non_spin])) < 0.1 * SPIN_RATE_RPS
        # 1-RPO: one inertial turn per orbit, ~0.06 deg/s (seed 002 s. 2), where the ram
        # constraint does not move the target off the ORR law (5 s truth samples)
        r5, v5 = propagate(sc.orbit_tle(), tr.t_s)
        i5 = np.rint((tr.t_s - traj.t_s[0]) / step).astype(np.int64)
        on_law = np.abs(wrap_pi(traj.phase_cmd_rad[i5] - orr_phase(r5, v5, sun_gei))) < math.radians(0.5)
        orr = (mode == PointingMode.ORR) & (_since_label_change(t, mode) > 1800.0) & on_law
        if orr.sum() > 100:
            r, v = propagate(sc.orbit_tle(), tr.t_s[orr])
            n_orb = np.linalg.norm(np.cross(r, v), axis=1) / np.sum(r**2, axis=1)
            # the mean: the truth wanders about the law by the ACS's estimation error
            sense = np.sign(np.sum(np.cross(r, v) * sun_gei[orr], axis=1))
            assert abs(np.mean(wy[orr] * sense) - np.mean(n_orb)) < math.radians(0.005)
    if acq.any():
        assert np.max(np.abs(np.degrees(wy[acq]))) < 0.45  # PB705: w_y ~0.3 deg/s

    # ram constraint (seed 000 section 1: ORR and MORR before late 1996): the commanded
    # boresight at least 90 deg from the velocity; the truth follows within the 2 deg
    # requirement wherever the ACS has a solution (in coast it drifts)
    constrained = traj.ram_constrained & np.isfinite(traj.phase_cmd_rad)
    if constrained.any():
        _, v_all = propagate(sc.orbit_tle(), traj.t_s)
        sun_c = sun_direction_gei(traj.t_s[constrained])
        target = attitude_from_phase(sun_c, traj.phase_cmd_rad[constrained])
        assert np.min(np.degrees(boresight_angle_to_rad(target, v_all[constrained]))) >= 90.0
        ram = np.degrees(boresight_angle_to_rad(traj.q_gei_body, v_all))
        # where the ACS has had a solution for a while: after a coast period or an MF gap
        # the loop first has to pull the drifted attitude back (ACS_SETTLE_S)
        settled = traj.acs_solution & (_since_false(traj.t_s, traj.acs_solution) >= ACS_SETTLE_S)
        assert np.min(ram[constrained & settled]) >= 88.0
        if name == "morr_ram":
            assert np.min(ram[constrained]) < 100.0  # the constraint binds in the span

    # onboard ACS: the FSS sees the sun whenever it is sunlit (outside the acquisition),
    # so coast comes from the sun-B geometry only (seed 000 section 4): the ACS's coast
    # fraction is the fraction of time the independent condition (true sun-B angle and
    # true eclipse) is inside the gate, up to the onboard field model's error
    ill = np.interp(day.fss.t_s, tr.t_s, tr.illumination)
    acq_fss = np.interp(day.fss.t_s, tr.t_s, acq.astype(float)) > 0.0
    sunlit = (ill >= 1.0) & ~acq_fss
    assert np.mean(day.fss.sun_present[sunlit]) > 0.99
    ang = np.degrees(tr.sun_b_angle_rad)
    lim = np.where(tr.in_eclipse, 40.0, 5.0)
    geometric = float(np.mean((ang < lim) | (ang > 180.0 - lim)))
    coast = float(np.mean(day.acs.coast))
    assert abs(coast - geometric) < 0.05, (coast, geometric)

    # each span holds its scenario's defining feature
    if name == "coalignment":  # sun and B parallel or antiparallel within 5 deg, sunlit
        assert np.min(np.minimum(ang, 180.0 - ang)[~tr.in_eclipse]) < 5.0
    if name in ("eclipse", "noon_midnight"):
        assert tr.in_eclipse.any()
    if name == "spin_up":
        assert ramp.any() and spin.any() and (mode == PointingMode.MORR_RAM).any()
    if name == "reentry":
        assert not wheel and spin.all()
