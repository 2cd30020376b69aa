"""The simulated ACS steers by its own estimate (seed 000 sections 2-4; seed 002 sections 2, 7).

Issue 8 item 3 and item 2 against the seeds' statements:

* the attitude the control laws used is the onboard ACS's own TRIAD solution, i.e. the
  output of ``core.acs`` on the same sensor readings, and outside coast it differs from the
  truth by the TRIAD error: not below what the 0.5 deg FSS digitisation allows (seed 002
  section 4), within the 2 deg requirement (seed 002 section 2);
* in coast the ACS propagates (seed 000 section 4: "maneuvers under way ... continued to
  be carried out"), so its error grows there;
* no magnetic control in eclipse (seed 002 section 7);
* the ram constraint of ORR in 1992 (seed 000 section 1): the commanded boresight always
  at least 90 deg from the ram direction.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sim_days import sim_day

from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.frames import rotation_angle_rad
from sampex_att_ros.core.astro.sun import sun_direction_gei
from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.pointing_laws import (
    RAM_CONSTRAINT_DROPPED_T_S,
    PointingMode,
    attitude_from_phase,
    boresight_angle_to_rad,
    sun_angle_rad,
)
from sampex_att_ros.sim.scenarios import load_scenario
from sampex_att_ros.sim.sensors import FssParams
from sampex_att_ros.sim.true_motion import ModeSegment, TruthTrajectory

KNOWLEDGE_REQUIREMENT_DEG = 2.0  # seed 002 section 2
FSS_QUANTUM_DEG = FssParams().quantum_deg  # 0.5 deg, seed 002 section 4


@pytest.fixture(scope="module")
def noon_day() -> SimDay:
    """Two noon-midnight hours of 1992/230: eclipses, coast on both gates, the ram turns."""
    return simulate(load_scenario("noon_midnight"), hours=2.0)


def _traj(day: SimDay) -> TruthTrajectory:
    assert day.trajectory is not None
    return day.trajectory


def _grid_index(day: SimDay, t_s: np.ndarray) -> np.ndarray:
    tr = _traj(day)
    idx: np.ndarray = np.rint((t_s - tr.t_s[0]) / (tr.t_s[1] - tr.t_s[0])).astype(np.int64)
    assert np.allclose(tr.t_s[idx], t_s)
    return idx


def test_control_used_the_core_acs_solution(noon_day: SimDay) -> None:
    tr = _traj(noon_day)
    acs = noon_day.acs
    idx = _grid_index(noon_day, acs.t_s)
    assert acs.coast.any() and (~acs.coast).any()
    # the loop solved exactly where the core ACS solved, and with the same attitude
    np.testing.assert_array_equal(tr.acs_solution[idx], ~acs.coast)
    sol = ~acs.coast
    diff = np.degrees(rotation_angle_rad(tr.q_est_gei_body[idx[sol]], acs.q_gei_body[sol]))
    assert np.max(diff) < 1e-5


def test_estimate_error_is_the_triad_error_outside_coast(noon_day: SimDay) -> None:
    tr = _traj(noon_day)
    err = np.degrees(rotation_angle_rad(tr.q_est_gei_body, tr.q_gei_body))
    sol = tr.acs_solution
    # not finer than the FSS digitisation allows: the rms of a uniform 0.5 deg quantum ...
    assert np.median(err[sol]) > FSS_QUANTUM_DEG / math.sqrt(12.0)
    # ... and within the attitude requirement when the FSS measures the sun (in eclipse
    # the ACS uses its last measured sunline, seed 000 sections 2 and 4) and the pair is
    # well conditioned (TRIAD's pitch error grows like 1/sin(sun-B): ~25 deg near
    # co-alignment, seed 002 section 6); 30 deg..150 deg at most doubles the field error
    acs = noon_day.acs
    idx = _grid_index(noon_day, acs.t_s)
    good = np.zeros(tr.t_s.size, dtype=bool)
    ang = np.degrees(acs.sun_b_angle_rad)
    good[idx] = acs.sun_measured & (ang > 30.0) & (ang < 150.0)
    assert good.sum() > 1000
    assert np.percentile(err[sol & good], 95) < KNOWLEDGE_REQUIREMENT_DEG
    # in coast the ACS propagates and the truth drifts away from what it believes
    coast = ~sol
    assert coast.sum() > 600
    assert np.median(err[coast]) > np.median(err[sol])


def test_sun_on_plus_y_only_as_finely_as_the_fss_sees_it() -> None:
    """Issue 8 item 3: the sun held within 0.04 deg of +Y would be finer than the ACS can
    see with a 0.5 deg FSS; the controlled sunline wanders within the digitisation."""
    day = sim_day("orr_nominal", 3.0)
    tr = _traj(day)
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, sun_direction_gei(tr.t_s)))
    assert np.percentile(sun, 95) > 0.04
    assert np.max(sun) < KNOWLEDGE_REQUIREMENT_DEG


def test_no_magnetic_control_in_eclipse(noon_day: SimDay) -> None:
    tr = _traj(noon_day)
    acs = noon_day.acs
    idx = _grid_index(noon_day, acs.t_s)
    ecl = np.zeros(tr.t_s.size, dtype=bool)
    ecl[idx] = acs.in_eclipse
    assert ecl.any() and (~ecl).any()
    assert np.all(tr.dipole_body_Am2[ecl] == 0.0)
    assert np.any(np.abs(tr.dipole_body_Am2[~ecl]) > 0.0)


def test_orr_1992_obeys_the_ram_constraint(noon_day: SimDay) -> None:
    """Seed 000 section 1: the boresight "always be pointed at least 90 deg away from the
    ram direction"; on a 1992 ORR day the constraint was in force."""
    tr = _traj(noon_day)
    assert np.all(tr.ram_constrained[tr.mode == PointingMode.ORR])
    sun = sun_direction_gei(tr.t_s)
    _, v = propagate(noon_day.scenario.orbit_tle(), tr.t_s)
    cmd = np.isfinite(tr.phase_cmd_rad)
    assert cmd.mean() > 0.99
    target = attitude_from_phase(sun[cmd], tr.phase_cmd_rad[cmd])
    assert np.min(np.degrees(boresight_angle_to_rad(target, v[cmd]))) >= 90.0
    # the truth follows it within the attitude requirement wherever the ACS has a solution
    ram_true = np.degrees(boresight_angle_to_rad(tr.q_gei_body, v))
    assert np.min(ram_true[tr.acs_solution]) >= 90.0 - KNOWLEDGE_REQUIREMENT_DEG
    # ... where the unconstrained zenith-referenced ORR would come within 90 deg of ram
    from sampex_att_ros.sim.pointing_laws import orr_phase

    r, _ = propagate(noon_day.scenario.orbit_tle(), tr.t_s)
    free = attitude_from_phase(sun, orr_phase(r, v, sun))
    assert np.mean(np.degrees(boresight_angle_to_rad(free, v)) < 90.0) > 0.2


def test_ram_constraint_is_dropped_late_in_1996() -> None:
    before = ModeSegment(RAM_CONSTRAINT_DROPPED_T_S - 86400.0, PointingMode.ORR)
    after = ModeSegment(RAM_CONSTRAINT_DROPPED_T_S + 86400.0, PointingMode.ORR)
    assert before.ram_constrained() and not after.ram_constrained()
    assert ModeSegment(after.start_s, PointingMode.MORR_RAM).ram_constrained()
    assert not ModeSegment(before.start_s, PointingMode.MORR_NORAM).ram_constrained()
    assert not ModeSegment(before.start_s, PointingMode.ORR, ram_avoidance=False).ram_constrained()


def test_spinning_continues_in_coast() -> None:
    """Seed 000 section 4: in coast "maneuvers under way ... continued to be carried out,
    including spinning": the ACS propagates its attitude at the spin rate and keeps the
    spin going (both at full spin by the simulator's 1 % definition, truth_modes)."""
    from sampex_att_ros.sim.pointing_laws import SPIN_RATE_RPS
    from sampex_att_ros.sim.truth_modes import TRANSITION_TOLERANCE

    day = simulate(load_scenario("spin"), hours=1.5)
    tr = _traj(day)
    coast = ~tr.acs_solution
    assert coast.sum() > 300
    w_est = tr.omega_est_body_rps[coast, 1]
    w_true = tr.omega_body_rps[coast, 1]
    assert np.max(np.abs(w_est / SPIN_RATE_RPS - 1.0)) < TRANSITION_TOLERANCE
    assert np.max(np.abs(w_true / SPIN_RATE_RPS - 1.0)) < TRANSITION_TOLERANCE
    # the propagated attitude turns: between successive coast samples by ~6 deg/s
    i = np.flatnonzero(coast[1:] & coast[:-1])
    step = np.degrees(rotation_angle_rad(tr.q_est_gei_body[i], tr.q_est_gei_body[i + 1]))
    dt = tr.t_s[1] - tr.t_s[0]
    assert np.median(step) / dt == pytest.approx(math.degrees(SPIN_RATE_RPS), rel=TRANSITION_TOLERANCE)


def test_half_second_grid_propagates_between_onboard_samples() -> None:
    """On a 0.5 s grid the sensors are still read every 1 s (the onboard grid): between
    samples the ACS propagates, and its solutions are still the core ACS's."""
    from dataclasses import replace

    sc = replace(load_scenario("noon_midnight"), dt_s=0.5)
    day = simulate(sc, hours=0.75)
    tr = _traj(day)
    acs = day.acs
    idx = _grid_index(day, acs.t_s)
    assert tr.t_s.size > 2 * acs.t_s.size - 5
    np.testing.assert_array_equal(tr.acs_solution[idx], ~acs.coast)
    off = np.ones(tr.t_s.size, dtype=bool)
    off[idx] = False
    assert not np.any(tr.acs_solution[off])
    sol = ~acs.coast
    diff = np.degrees(rotation_angle_rad(tr.q_est_gei_body[idx[sol]], acs.q_gei_body[sol]))
    assert np.max(diff) < 1e-5
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, sun_direction_gei(tr.t_s)))
    assert np.max(sun) < KNOWLEDGE_REQUIREMENT_DEG
