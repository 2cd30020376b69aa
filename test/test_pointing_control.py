"""Pointing laws (seed 000 section 1) and the controlled truth (seed 002 sections 2, 5)."""

from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest
from numpy.typing import ArrayLike

from sampex_att_ros.core.astro.ephemeris import propagate, synthetic_sampex_tle
from sampex_att_ros.core.astro.frames import fss_angles, rotate_gei_to_body
from sampex_att_ros.core.astro.geomag import igrf_gei
from sampex_att_ros.core.astro.sun import sun_direction_gei
from sampex_att_ros.sim.analytic_env import analytic_environment
from sampex_att_ros.sim.control import (
    ControlParams,
    limit_wheel_torque,
    rod_dipole,
    rod_dipole_prioritised,
)
from sampex_att_ros.sim.dynamics import angular_momentum_gei
from sampex_att_ros.sim.pointing_laws import (
    LOW_FIELD_T,
    SPIN_RATE_RPS,
    VIABLE_RATE_FRACTION,
    PhaseSlewLimiter,
    apply_ram_avoidance,
    attitude_from_phase,
    body_axis_gei,
    body_phase,
    boresight_angle_to_rad,
    morr_preferred_phase,
    orr_phase,
    phase_of,
    ram_phase,
    ram_viable_arcs,
    sun_angle_rad,
    wrap_pi,
)
from sampex_att_ros.sim.sensors import FssParams
from sampex_att_ros.sim.spacecraft import DEFAULT_SPACECRAFT
from sampex_att_ros.sim.true_motion import (
    Environment,
    ModeSegment,
    PointingMode,
    TruthTrajectory,
    orr_rate_rps,
    simulate_truth,
)

ORBIT_S = 2.0 * math.pi * math.sqrt((6371e3 + 600e3) ** 3 / 3.986004418e14)
SUN_OBLIQUE = (0.6, -0.8, 0.1)  # neither dawn-dusk nor noon-midnight for the test orbit


def target_phase_sequence(
    phi_preferred_rad: ArrayLike,
    *,
    dt_s: float,
    max_rate_rps: float,
    phi0_rad: float,
    phi_ram_rad: ArrayLike | None = None,
    margin_rad: float = 0.0,
    max_accel_rps2: float = math.inf,
    rate0_rps: float = 0.0,
) -> np.ndarray:
    """Slew-limited (and, with ``phi_ram_rad``, ram-admissible) target phase sequence (N,).

    Sample k is one :class:`PhaseSlewLimiter` step from sample k-1 (from ``phi0_rad``
    moving at ``rate0_rps`` for k = 0), with ram avoidance on the look-ahead arcs of
    :func:`ram_viable_arcs` (computed at :data:`VIABLE_RATE_FRACTION` of the rate limit
    when the acceleration is limited).  The result is continuous (unwrapped).
    """
    pref = np.asarray(phi_preferred_rad, dtype=np.float64).tolist()
    step = max_rate_rps * dt_s
    lim = PhaseSlewLimiter(max_step=step, max_step_change=max_accel_rps2 * dt_s**2, margin_rad=margin_rad)
    lim.reset(float(phi0_rad), rate0_rps * dt_s)
    out = np.empty(len(pref))
    if phi_ram_rad is None:
        for k, p in enumerate(pref):
            out[k] = lim.step(p)
        return out
    ram_arr = np.asarray(phi_ram_rad, dtype=np.float64)
    frac = 1.0 if math.isinf(max_accel_rps2) else VIABLE_RATE_FRACTION
    lo, hi = ram_viable_arcs(ram_arr, max_step_rad=frac * step, margin_rad=margin_rad)
    for k, (p, r, a, b) in enumerate(zip(pref, ram_arr.tolist(), lo.tolist(), hi.tolist(), strict=True)):
        out[k] = lim.step(p, r, (a, b))
    return out


def _run(env: Environment, modes: list[ModeSegment], seed: int = 1) -> TruthTrajectory:
    return simulate_truth(env, params=DEFAULT_SPACECRAFT, modes=modes, rng=np.random.default_rng(seed))


@pytest.fixture(scope="module")
def env_two_orbits() -> Environment:
    return analytic_environment(duration_s=2.0 * ORBIT_S, dt_s=1.0, sun_gei=SUN_OBLIQUE)


# ---------------------------------------------------------------- target laws (exact)


def test_attitude_from_phase_puts_y_on_sun_and_z_at_phase(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    phi = np.linspace(-3.0, 3.0, env.t_s.size)
    q = attitude_from_phase(env.sun_gei, phi)
    assert np.max(sun_angle_rad(q, env.sun_gei)) < 1e-7
    np.testing.assert_allclose(np.cos(body_phase(q, env.sun_gei) - phi), 1.0, atol=1e-12)


@pytest.mark.parametrize("sun", [(0.0, -1.0, 0.0), (1.0, 0.0, 0.3), SUN_OBLIQUE])
def test_orr_law_one_turn_per_orbit(sun: tuple[float, float, float]) -> None:
    env = analytic_environment(duration_s=ORBIT_S, dt_s=10.0, sun_gei=sun)
    phi = orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei)
    turn = np.unwrap(phi)
    assert abs(abs(turn[-1] - turn[0]) - 2.0 * math.pi) < math.radians(5.0)
    # the rate is uniform: the orbit rate, with the sense of n . s
    assert np.allclose(np.abs(np.diff(turn)) / 10.0, 2.0 * math.pi / ORBIT_S, rtol=1e-3)
    # boresight upward (zenith angle < 90 deg) over both polar regions
    q = attitude_from_phase(env.sun_gei, phi)
    zen = boresight_angle_to_rad(q, env.r_gei_m)
    lat = np.arcsin(env.r_gei_m[:, 2] / np.linalg.norm(env.r_gei_m, axis=1))
    polar = np.abs(lat) > math.radians(70.0)
    assert np.any(lat > math.radians(70)) and np.any(lat < -math.radians(70))
    assert np.all(zen[polar] < math.radians(90.0))


def test_orr_law_is_zenith_projection_for_dawn_dusk() -> None:
    inc = math.radians(82.0)
    normal = (0.0, -math.sin(inc), math.cos(inc))  # orbit normal of the analytic orbit
    env = analytic_environment(duration_s=ORBIT_S, dt_s=10.0, sun_gei=normal)
    phi = orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei)
    np.testing.assert_allclose(np.cos(phi - phase_of(env.r_gei_m, env.sun_gei)), 1.0, atol=1e-9)


@pytest.mark.parametrize("sun", [(0.0, -1.0, 0.0), (1.0, 0.0, 0.3), SUN_OBLIQUE, (0.3, 0.9, -0.35)])
def test_orr_phase_is_referenced_to_the_zenith_over_both_poles(sun: tuple[float, float, float]) -> None:
    """Seed 000 section 1 / Figure 2: "aimed upward when the spacecraft passes above one
    polar region and then, after half a rotation ... and half an orbit, aimed upward above
    the other": at the northernmost and southernmost points the boresight is the
    projection of the local zenith onto the plane normal to the sun, whatever the orbit's
    orientation to the sun (not only dawn-dusk)."""
    env = analytic_environment(duration_s=ORBIT_S, dt_s=1.0, sun_gei=sun)
    phi = orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei)
    zen = phase_of(env.r_gei_m, env.sun_gei)
    z = env.r_gei_m[:, 2]
    for k in (int(np.argmax(z)), int(np.argmin(z))):
        assert abs(float(wrap_pi(phi[k] - zen[k]))) < math.radians(0.1)  # 1 s grid: ~0.06 deg
    # half a rotation between them, at the uniform orbit rate
    k_n, k_s = int(np.argmax(z)), int(np.argmin(z))
    assert abs(abs(float(wrap_pi(phi[k_n] - phi[k_s]))) - math.pi) < math.radians(0.1)


def test_orr_truth_obeys_the_ram_constraint_with_turns_and_reversals() -> None:
    """Seed 000 section 1: the constraint "programmed ... before launch" (ORR of 1992) puts
    the boresight at least 90 deg from ram, and causes "occasional complex turns and
    reversals".  A near noon-midnight orbit, where the free ORR law comes within 90 deg."""
    env = analytic_environment(duration_s=2.0 * ORBIT_S, dt_s=1.0, sun_gei=(1.0, 0.0, 0.3))
    free = attitude_from_phase(env.sun_gei, orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei))
    assert np.mean(boresight_angle_to_rad(free, env.v_gei_mps) < math.pi / 2) > 0.1
    seg = ModeSegment(env.t_s[0], PointingMode.ORR)
    assert seg.ram_constrained()  # t = 0 (1970): before late 1996
    tr = _run(env, [seg])
    target = attitude_from_phase(env.sun_gei, tr.phase_cmd_rad)
    assert np.min(boresight_angle_to_rad(target, env.v_gei_mps)) >= math.pi / 2
    assert np.min(boresight_angle_to_rad(tr.q_gei_body, env.v_gei_mps)) >= math.pi / 2
    rate = np.diff(tr.phase_cmd_rad)
    assert np.max(np.abs(rate)) <= ControlParams().max_slew_rate_rps * env.dt_s + 1e-12
    # reversals: the commanded rotation about the sunline changes sense
    moving = rate[np.abs(rate) > 1e-6]
    assert np.count_nonzero(np.diff(np.sign(moving)) != 0) >= 2
    # without the constraint (after late 1996) the free law is followed
    tr_free = _run(env, [ModeSegment(env.t_s[0], PointingMode.ORR, ram_avoidance=False)])
    assert np.min(boresight_angle_to_rad(tr_free.q_gei_body, env.v_gei_mps)) < math.radians(80.0)


def test_morr_ram_target_law_never_within_90_deg_of_ram(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    phi_orr = orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei)
    pref = morr_preferred_phase(env.r_gei_m, env.sun_gei, env.b_gei_T, phi_start_rad=float(phi_orr[0]))
    ram = ram_phase(env.v_gei_mps, env.sun_gei)
    clamped = apply_ram_avoidance(pref, ram)
    limited = target_phase_sequence(
        pref, dt_s=env.dt_s, max_rate_rps=math.radians(0.2), phi0_rad=float(clamped[0]), phi_ram_rad=ram
    )
    for phi in (clamped, limited):
        q = attitude_from_phase(env.sun_gei, phi)
        ang = boresight_angle_to_rad(q, env.v_gei_mps)
        assert np.min(ang) >= math.pi / 2 - 1e-9
    # the constraint binds somewhere (otherwise the test proves nothing) ...
    q_pref = attitude_from_phase(env.sun_gei, pref)
    assert np.min(boresight_angle_to_rad(q_pref, env.v_gei_mps)) < math.radians(60.0)
    # ... and the limited target never moves faster than the slew limit
    assert np.max(np.abs(np.diff(limited))) <= math.radians(0.2) * env.dt_s + 1e-12


def _fast_ram_turn(n: int = 3000) -> np.ndarray:
    """Ram phase of a velocity passing 3 deg from the sunline (orbit rate 0.0637 deg/s):
    a 180 deg turn of the forbidden arc, ~1.2 deg/s at its fastest (near 1500 s)."""
    u = np.radians(0.0637) * (np.arange(n) - 0.5 * n)  # orbit angle from the closest pass
    return np.asarray(np.arctan2(np.sin(u), math.sin(math.radians(3.0))), dtype=np.float64)


@pytest.mark.parametrize("accel", [math.inf, math.radians(0.03)])
def test_ram_limiter_look_ahead_holds_rate_and_constraint_through_a_fast_turn(accel: float) -> None:
    ram = _fast_ram_turn()
    assert np.max(np.abs(wrap_pi(np.diff(ram)))) > math.radians(1.0)  # 5x the slew limit
    margin = math.radians(3.0)
    pref = np.asarray(ram + math.pi, dtype=np.float64)  # the middle of the admissible arc
    rate = math.radians(0.2)
    phi = target_phase_sequence(
        pref, dt_s=1.0, max_rate_rps=rate, phi0_rad=float(pref[0]), phi_ram_rad=ram, margin_rad=margin,
        max_accel_rps2=accel,
    )  # fmt: skip
    assert np.max(np.abs(np.diff(phi))) <= rate + 1e-12
    if math.isfinite(accel):
        assert np.max(np.abs(np.diff(phi, 2))) <= accel + 1e-12
    # admissible throughout: |wrap(phi - ram - pi)| <= 90 deg (- margin, less what the
    # acceleration-limited target lags behind an arc edge that starts to move)
    a = np.abs(wrap_pi(phi - ram - math.pi))
    slack = 0.0 if math.isinf(accel) else math.radians(1.0)
    assert np.max(a) <= 0.5 * math.pi - margin + slack + 1e-9
    # the myopic limiter (no look-ahead) keeps the rate but is overrun by the arc edge:
    # the target leaves the admissible arc (the margin) during the turn
    lim = PhaseSlewLimiter(max_step=rate, margin_rad=margin)
    lim.reset(float(pref[0]))
    myopic = np.array([lim.step(float(p), float(r)) for p, r in zip(pref, ram, strict=True)])
    assert np.max(np.abs(np.diff(myopic))) <= rate + 1e-12
    assert np.max(np.abs(wrap_pi(myopic - ram - math.pi))) > 0.5 * math.pi - margin + math.radians(1.0)


def test_ram_viable_arcs_shrink_before_the_turn() -> None:
    ram = _fast_ram_turn()
    step = math.radians(0.2)
    lo, hi = ram_viable_arcs(ram, max_step_rad=step, margin_rad=0.0)
    assert np.all(lo <= hi)
    assert np.all(lo >= -0.5 * math.pi - 1e-12) and np.all(hi <= 0.5 * math.pi + 1e-12)
    assert hi[-1] - lo[-1] == pytest.approx(math.pi)  # nothing ahead: the whole arc
    # far from the turn the whole arc is viable; just before it only the leading half
    # (the turn is positive): a target there needs almost no motion through the turn
    assert lo[500] == pytest.approx(-0.5 * math.pi) and hi[500] == pytest.approx(0.5 * math.pi)
    assert lo[1400] > math.radians(-5.0) and hi[1400] == pytest.approx(0.5 * math.pi)
    # each arc reaches the next within one step
    d = wrap_pi(np.diff(ram))
    assert np.all(lo[:-1] >= lo[1:] + d - step - 1e-12)
    assert np.all(hi[:-1] <= hi[1:] + d + step + 1e-12)


def test_slew_limiter_brakes_onto_a_goal_without_overshoot() -> None:
    rate, accel = math.radians(0.2), math.radians(0.03)
    lim = PhaseSlewLimiter(max_step=rate, max_step_change=accel)
    lim.reset(0.0)
    goal = math.radians(20.0)
    phi = np.array([lim.step(goal) for _ in range(400)])
    steps = np.diff(np.concatenate([[0.0], phi]))
    assert np.max(np.abs(steps)) <= rate + 1e-12
    assert np.max(np.abs(np.diff(steps))) <= accel + 1e-12
    assert np.max(phi) <= goal + accel  # no overshoot beyond one acceleration step
    assert abs(phi[-1] - goal) < 1e-9  # arrived
    assert 100 < np.argmax(phi >= goal - 1e-9) < 120  # 20 deg at 0.2 deg/s + ramps


def test_morr_target_law_low_field_perpendicular_and_continuous(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    pref = morr_preferred_phase(env.r_gei_m, env.sun_gei, env.b_gei_T, phi_start_rad=0.0)
    q = attitude_from_phase(env.sun_gei, pref)
    low = np.linalg.norm(env.b_gei_T, axis=1) < LOW_FIELD_T
    assert 0.1 < low.mean() < 0.9
    ang_b = boresight_angle_to_rad(q, env.b_gei_T)
    assert np.max(np.abs(ang_b[low] - math.pi / 2)) < 1e-9
    # low-field passes are continuous (no 180 deg flips inside a pass)
    jumps = np.abs(np.angle(np.exp(1j * np.diff(pref))))
    inside = low[1:] & low[:-1]
    assert np.max(jumps[inside]) < math.radians(2.0)


@pytest.fixture(scope="module")
def igrf_env() -> Environment:
    """One orbit of a real-IGRF environment (1998/160, the morr_noram day), every 10 s."""
    t0 = datetime(1998, 6, 9, tzinfo=UTC).timestamp()
    tle = synthetic_sampex_tle(t0, raan_deg=200.0, argp_deg=90.0)
    t = t0 + np.arange(0.0, 6000.0, 10.0)
    r, v = propagate(tle, t)
    return Environment(
        t_s=t, r_gei_m=r, v_gei_mps=v, sun_gei=sun_direction_gei(t), b_gei_T=igrf_gei(r, t),
        illumination=np.ones(t.size),
    )  # fmt: skip


def test_morr_high_field_boresight_looks_up_real_igrf(igrf_env: Environment) -> None:
    """Seed 000 section 1: at |B| > 0.3 G the boresight is along B, parallel in the south
    and antiparallel in the north, "so that the look direction was generally upward".
    Oracle: the geometric zenith angle and the geographic hemisphere (not the law's own
    formula)."""
    env = igrf_env
    pref = morr_preferred_phase(env.r_gei_m, env.sun_gei, env.b_gei_T, phi_start_rad=0.0)
    z = body_axis_gei(attitude_from_phase(env.sun_gei, pref), 2)
    lat = np.degrees(np.arcsin(env.r_gei_m[:, 2] / np.linalg.norm(env.r_gei_m, axis=1)))
    high = (np.linalg.norm(env.b_gei_T, axis=1) >= LOW_FIELD_T) & (np.abs(lat) > 30.0)
    north, south = high & (lat > 0.0), high & (lat < 0.0)
    assert north.sum() > 50 and south.sum() > 50
    rhat = env.r_gei_m / np.linalg.norm(env.r_gei_m, axis=1, keepdims=True)
    zenith = np.degrees(np.arccos(np.clip(np.sum(z * rhat, axis=1), -1.0, 1.0)))
    assert np.max(zenith[high]) < 90.0  # measured max 57.5 deg, median ~25 deg
    assert np.median(zenith[high]) < 45.0
    z_dot_b = np.sum(z * env.b_gei_T, axis=1)
    assert np.all(z_dot_b[north] < 0.0)  # antiparallel in the north
    assert np.all(z_dot_b[south] > 0.0)  # parallel in the south
    # and as close to the field line as the sun constraint allows: |cos| = |B_perp| / |B|
    b_perp = env.b_gei_T - np.sum(env.b_gei_T * env.sun_gei, axis=1)[:, None] * env.sun_gei
    np.testing.assert_allclose(
        np.abs(z_dot_b[high]), np.linalg.norm(b_perp, axis=1)[high], rtol=1e-9
    )


# ---------------------------------------------------------------- controlled truth


def test_orr_truth_sun_on_y_and_one_turn_per_orbit(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    tr = _run(env, [ModeSegment(env.t_s[0], PointingMode.ORR)])
    assert np.all(tr.mode == PointingMode.ORR)
    assert np.max(sun_angle_rad(tr.q_gei_body, env.sun_gei)) < math.radians(2.0)
    one = env.t_s - env.t_s[0] <= ORBIT_S
    turn = np.unwrap(body_phase(tr.q_gei_body, env.sun_gei)[one])
    assert abs(abs(turn[-1] - turn[0]) - 2.0 * math.pi) < math.radians(5.0)
    # 1-RPO rate ~ (0, 0.06, 0) deg/s (seed 002 section 2)
    np.testing.assert_allclose(np.degrees(np.median(np.abs(tr.omega_body_rps[:, 1]))), 0.062, atol=0.003)
    assert np.max(np.abs(tr.dipole_body_Am2)) <= DEFAULT_SPACECRAFT.dipole_max_Am2
    speed = tr.wheel_speed_rps
    assert np.max(np.abs(speed - DEFAULT_SPACECRAFT.wheel_speed_nominal_rps)) < 20.0


def test_morr_ram_truth_stays_away_from_ram(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    tr = _run(env, [ModeSegment(env.t_s[0], PointingMode.MORR_RAM)])
    ram = np.degrees(boresight_angle_to_rad(tr.q_gei_body, env.v_gei_mps))
    assert np.min(ram) >= 90.0  # seed 000 section 1: "at least 90 deg away from the ram direction"
    assert np.percentile(ram, 1) < 100.0  # the constraint binds
    assert np.max(sun_angle_rad(tr.q_gei_body, env.sun_gei)) < math.radians(2.0)


def test_morr_truth_perpendicular_to_b_in_low_field(env_two_orbits: Environment) -> None:
    env = env_two_orbits
    tr = _run(env, [ModeSegment(env.t_s[0], PointingMode.MORR_NORAM)])
    low = np.linalg.norm(env.b_gei_T, axis=1) < LOW_FIELD_T
    dev = np.abs(np.degrees(boresight_angle_to_rad(tr.q_gei_body, env.b_gei_T)) - 90.0)
    # after the slew-limited turn into each low-field pass the boresight holds B-normal
    settled = low.copy()
    edges = np.flatnonzero(np.diff(low.astype(int)) == 1) + 1
    for e in edges:
        settled[e : e + 450] = False
    assert settled.sum() > 1000
    assert np.percentile(dev[settled], 95) < 5.0
    # while a plain ORR is far from B-normal much of the time
    tr_orr = _run(env, [ModeSegment(env.t_s[0], PointingMode.ORR)])
    dev_orr = np.abs(np.degrees(boresight_angle_to_rad(tr_orr.q_gei_body, env.b_gei_T)) - 90.0)
    assert np.percentile(dev_orr[settled], 95) > 20.0


def test_spin_rate_and_axis() -> None:
    env = analytic_environment(duration_s=ORBIT_S, dt_s=1.0, sun_gei=SUN_OBLIQUE)
    tr = _run(env, [ModeSegment(env.t_s[0], PointingMode.SPIN)])
    wy = tr.omega_body_rps[:, 1]
    assert abs(np.mean(wy) / SPIN_RATE_RPS - 1.0) < 0.01
    assert np.max(np.abs(wy / SPIN_RATE_RPS - 1.0)) < 0.02
    assert np.max(sun_angle_rad(tr.q_gei_body, env.sun_gei)) < math.radians(3.0)
    # the spin axis (the total momentum) stays on the sun
    h = tr.wheel_speed_rps * DEFAULT_SPACECRAFT.wheel_inertia_kgm2
    l_gei = angular_momentum_gei(tr.q_gei_body, tr.omega_body_rps, h, DEFAULT_SPACECRAFT.inertia())
    cos_l = np.sum(l_gei * env.sun_gei, axis=1) / np.linalg.norm(l_gei, axis=1)
    assert np.min(cos_l) > math.cos(math.radians(3.0))


def test_spin_up_reaches_spin_and_spin_down_returns() -> None:
    env = analytic_environment(duration_s=17000.0, dt_s=1.0, sun_gei=SUN_OBLIQUE)
    t0 = env.t_s[0]
    modes = [
        ModeSegment(t0, PointingMode.ORR),
        ModeSegment(t0 + 600.0, PointingMode.SPIN_UP),
        ModeSegment(t0 + 8000.0, PointingMode.SPIN),
        ModeSegment(t0 + 9000.0, PointingMode.SPIN_DOWN),
        ModeSegment(t0 + 15000.0, PointingMode.ORR),
    ]
    tr = _run(env, modes)
    t = env.t_s - t0
    wy = tr.omega_body_rps[:, 1]
    near_spin = np.abs(wy / SPIN_RATE_RPS - 1.0) < 0.01
    first = t[np.argmax(near_spin & (t > 600.0))]
    # full spin reached within the range of seed 000 Appendix A (spin-up ~2200-4000 s)
    assert 1500.0 < first - 600.0 < 6000.0
    spin = (t > 8000.0) & (t < 9000.0)
    assert np.all(near_spin[spin])
    assert np.all(tr.mode[spin] == PointingMode.SPIN)
    rate_orr = float(np.median(orr_rate_rps(env)))
    assert abs(np.median(wy[t > 16000.0]) - rate_orr) < math.radians(0.005)
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, env.sun_gei))
    assert np.max(sun) < 10.0  # transients of the transitions stay modest
    assert np.max(sun[t > 16000.0]) < 2.0


def test_sun_acquisition_pb705_like() -> None:
    env = analytic_environment(duration_s=7200.0, dt_s=1.0, sun_gei=SUN_OBLIQUE)
    # the free ORR law after the hand-over (the ram constraint is tested on its own)
    tr = _run(env, [ModeSegment(env.t_s[0], PointingMode.SUN_ACQUISITION, ram_avoidance=False)], seed=5)
    w = np.degrees(tr.omega_body_rps)
    early = env.t_s - env.t_s[0] < 600.0
    # PB705 (seed 002 section 5): w_y ~0.3 deg/s, w_x and w_z sinusoidal, ~0.6 deg/s
    assert 0.25 < np.median(w[early, 1]) < 0.45
    assert 0.45 < np.max(np.abs(w[early, 0])) < 0.8 and 0.45 < np.max(np.abs(w[early, 2])) < 0.8
    x = w[early, 0]
    i = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    assert 105.0 < np.mean(np.diff(i)) < 135.0  # nutation period ~120 s
    # FSS and TAM used from t = 0 (seed 002 section 5): the sun in the FSS field of view
    # throughout, though off +Y by more than the wheel's engagement angle at first
    s_b = rotate_gei_to_body(tr.q_gei_body, env.sun_gei)
    alpha, beta = fss_angles(s_b)
    fov = math.radians(FssParams().fov_half_deg)
    assert np.all(s_b[:, 1] > 0.0) and np.max(np.abs(alpha)) < fov and np.max(np.abs(beta)) < fov
    sun = np.degrees(sun_angle_rad(tr.q_gei_body, env.sun_gei))
    assert np.max(sun[early]) > math.degrees(ControlParams().acquisition_engage_rad)
    last = env.t_s - env.t_s[0] > 6600.0
    assert np.max(sun[last]) < 2.0  # the 2 deg requirement of seed 002 section 2
    # transition to 1-RPO (seed 002 Table 1, PB705)
    rate_orr = float(np.median(np.abs(orr_rate_rps(env))))
    assert abs(np.median(tr.omega_body_rps[last, 1]) - rate_orr) < math.radians(0.003)
    assert np.max(np.hypot(w[last, 0], w[last, 2])) < 0.01


def test_acquisition_hands_over_to_orr_without_a_re_phasing_slew() -> None:
    """Issue 8 item 5: once engaged, the acquisition follows the ORR target itself, so the
    ORR segment starts on its target: the commanded phase is the ORR law's (ram-admissible)
    goal from the first sample of ORR on, never a slew from elsewhere."""
    env = analytic_environment(duration_s=5400.0, dt_s=1.0, sun_gei=SUN_OBLIQUE)
    t0 = float(env.t_s[0])
    modes = [ModeSegment(t0, PointingMode.SUN_ACQUISITION), ModeSegment(t0 + 3600.0, PointingMode.ORR)]
    tr = _run(env, modes, seed=5)
    orr = env.t_s >= t0 + 3600.0
    goal = apply_ram_avoidance(
        orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei), ram_phase(env.v_gei_mps, env.sun_gei),
        margin_rad=ControlParams().ram_margin_rad,
    )  # fmt: skip
    off = np.abs(wrap_pi(tr.phase_cmd_rad[orr] - goal[orr]))
    # the slew-limited target on its goal (to within one step of the goal's own motion)
    assert np.max(off) <= ControlParams().max_slew_rate_rps * env.dt_s
    assert np.all(np.isfinite(tr.phase_cmd_rad[orr]))


def test_coarse_grid_uses_substeps_and_agrees() -> None:
    fine = analytic_environment(duration_s=ORBIT_S, dt_s=1.0, sun_gei=SUN_OBLIQUE)
    coarse = analytic_environment(duration_s=ORBIT_S, dt_s=5.0, sun_gei=SUN_OBLIQUE)
    modes = [ModeSegment(0.0, PointingMode.MORR_NORAM)]
    a = _run(fine, modes)
    b = _run(coarse, modes)
    assert b.t_s.size == (a.t_s.size - 1) // 5 + 1
    assert np.max(sun_angle_rad(b.q_gei_body, coarse.sun_gei)) < math.radians(2.0)
    d = np.angle(
        np.exp(
            1j * (body_phase(a.q_gei_body[::5], fine.sun_gei[::5]) - body_phase(b.q_gei_body, coarse.sun_gei))
        )
    )
    # the acceleration-limited target changes its rate in 5 s steps on the coarse grid:
    # the slews start/stop a few seconds apart (0.2 deg/s); measured 2.0 deg
    assert np.percentile(np.abs(d), 95) < math.radians(2.5)


# ---------------------------------------------------------------- control pieces


def test_rod_dipole_cross_product_law_and_saturation() -> None:
    rng = np.random.default_rng(11)
    for _ in range(50):
        bx, by, bz = rng.normal(scale=3e-5, size=3).tolist()
        tx, ty, tz = rng.normal(scale=1e-4, size=3).tolist()
        b = (bx, by, bz)
        t = (tx, ty, tz)
        bb = np.array(b)
        mu = np.array(rod_dipole(t, b, 1e9))
        expected = np.array(t) - np.dot(t, bb) / np.dot(bb, bb) * bb
        np.testing.assert_allclose(np.cross(mu, bb), expected, atol=1e-15)
        small = np.array(rod_dipole(t, b, 1.0))
        assert np.max(np.abs(small)) <= 1.0 + 1e-12
        both = np.array(rod_dipole_prioritised(t, (0.0, 1e-3, 0.0), b, 5.0, 10.0, 2.0))
        assert np.max(np.abs(both)) <= 5.0 + 1e-9
        # weighted projection: the torque made is normal to B either way
        made = np.cross(np.array(rod_dipole(t, b, 1e9, 10.0)), bb)
        assert abs(np.dot(made, bb)) < 1e-12 * np.linalg.norm(made) * np.linalg.norm(bb)
        # with a large pitch weight the pitch torque is kept (when B is not along y)
        if abs(by) < 0.5 * math.hypot(bx, bz):
            assert abs(made[1] - ty) < abs(expected[1] - ty) + 1e-18


def test_wheel_torque_limits() -> None:
    assert limit_wheel_torque(1.0, 0.0, 1.0, torque_max_Nm=0.02, h_max_Nms=2.0) == 0.02
    assert limit_wheel_torque(-1.0, 0.0, 1.0, torque_max_Nm=0.02, h_max_Nms=2.0) == -0.02
    assert limit_wheel_torque(0.02, 1.995, 1.0, torque_max_Nm=0.02, h_max_Nms=2.0) == pytest.approx(0.005)
    assert limit_wheel_torque(0.02, 2.1, 1.0, torque_max_Nm=0.02, h_max_Nms=2.0) == 0.0
    assert limit_wheel_torque(-0.02, 2.1, 1.0, torque_max_Nm=0.02, h_max_Nms=2.0) == -0.02


def test_control_params_validation() -> None:
    from sampex_att_ros.core.errors import SimError

    with pytest.raises(SimError, match="pitch_bandwidth_rps"):
        ControlParams(pitch_bandwidth_rps=-1.0)
    with pytest.raises(SimError, match="ram_margin_rad"):
        ControlParams(ram_margin_rad=2.0)
