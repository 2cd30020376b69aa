"""Scenario-level physics of the simulated truth (``sim.engine.simulate`` on short spans).

Spin transitions against seed 000 Appendix A, Table A1: the 1996/239 spin-up (start
32343 s, full spin 34569 s) and the 1997/310 spin-down (start 80417 s, complete 82810 s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sampex_att_ros.core.sun import sun_direction_gei
from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.pointing import SPIN_RATE_RPS, PointingMode, sun_angle_rad
from sampex_att_ros.sim.scenarios import ModeSpec, load_scenario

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
    # before the spin-up: a non-spinning MORR_RAM day (slew limit 0.2 deg/s; ~1 deg/s
    # briefly where the velocity passes near the sunline and the ram phase turns fast)
    wy_before = np.abs(np.degrees(tr.omega_body_rps[t < SPIN_UP_START_S, 1]))
    assert np.median(wy_before) < 0.25
    assert np.max(wy_before) < 0.25 * math.degrees(SPIN_RATE_RPS)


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
    assert abs(abs(wy[_at(day, end)]) - rate_orr) < 0.01 * SPIN_RATE_RPS
    assert abs(wy[_at(day, end - 300.0)]) > 0.05 * SPIN_RATE_RPS  # not done early
    ramp = (t > SPIN_DOWN_START_S + 2.5) & (t < end - 2.5)
    assert np.all(tr.mode[ramp] == PointingMode.SPIN_DOWN)
    assert np.all(tr.mode[t > end + 2.5] == PointingMode.ORR)
    assert np.max(np.abs(tr.wheel_speed_rps)) < sc.spacecraft.wheel_speed_max_rps
