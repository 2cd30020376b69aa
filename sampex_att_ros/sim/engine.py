"""The simulator day: scenario -> environment -> truth -> sensors -> telemetry sets.

:func:`simulate` runs, in order:

1. the environment on a uniform grid (``scenario.dt_s``, 1 or 0.5 s, anchored at
   the UTC day start so every telemetry time lies on it): sgp4 orbit of the
   scenario TLE (or the SYNTHETIC SAMPEX TLE), sun, illumination and the IGRF
   truth field.  IGRF is evaluated every 10 s and interpolated by a cubic spline
   per component; against IGRF at every 1 s point over a day the spline's error
   is below 0.001 nT (median 3e-5 nT), so it is exact for every purpose here
   (measured with bench/sim_speed.py's environment numbers);
2. the truth dynamics (sim.truth.simulate_truth) with the scenario's mode segments;
3. the 5 s playback sensors (FSS, raw TAM with torque-rod contamination, wheel,
   MTA), the PS sets (seed 000 section 3: ephemeris, ONBOARD-model field, modelled
   sun and eclipse, optionally with the Appendix B ephemeris time offset) and the
   RS sets (spacecraft clock with drift and jitter, simple count model);
4. the onboard ACS (core.acs.acs_from_streams — the code the acs_triad node uses)
   on 1 s onboard samples of FSS and rod-compensated TAM against the PS model,
   which yields the AS sets (coast gating, 1 deg / 6 s emission rules);
5. fault injection (telemetry gaps on all downlinked streams, MF gaps on TAM,
   isolated bad AS quaternions) and the truth records: 5 s :class:`TruthSamples`
   and a :class:`SimEvent` for every injected fault, mode change, coast period and
   eclipse.

Every random draw comes from child generators of ``SeedSequence(seed)``, so the
same scenario and seed give identical arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar, cast

import numpy as np
from scipy.interpolate import CubicSpline

from sampex_att_ros.core.acs import AcsConfig, AcsOutput, acs_from_streams
from sampex_att_ros.core.eclipse import illumination
from sampex_att_ros.core.eclipse import in_eclipse as eclipse_flag
from sampex_att_ros.core.ephemeris import geodetic_from_gei, propagate
from sampex_att_ros.core.frames import rotate_gei_to_body
from sampex_att_ros.core.geomag import OnboardFieldModel, igrf_gei
from sampex_att_ros.core.records import (
    AsSets,
    FssSamples,
    MtaSamples,
    PsSets,
    RsSets,
    TamSamples,
    WheelSamples,
)
from sampex_att_ros.core.sun import sun_direction_gei, sun_distance_m

from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.timescale import SECONDS_PER_DAY
from .errors import SimError
from .faults import (
    BadQuaternions,
    EphemerisOffset,
    MfGap,
    TelemetryGap,
    ephemeris_offset_s,
    gap_mask,
    inject_bad_quaternions,
)
from .pointing import PointingMode
from .scenarios import MODE_NAMES, Scenario
from .sensors import sample_fss, sample_mta, sample_tam, sample_wheel
from .telemetry import (
    make_rs_sets,
    periodic_schedule,
    ps_schedule,
    rs_clock_stamps,
    rs_counts,
    rs_schedule,
)
from .truth import Environment, ModeSegment, TruthTrajectory, simulate_truth

__all__ = [
    "KIND_BAD_QUATERNION",
    "KIND_COAST",
    "KIND_ECLIPSE",
    "KIND_EPHEMERIS_OFFSET",
    "KIND_MF_GAP",
    "KIND_MODE_CHANGE",
    "KIND_TELEMETRY_GAP",
    "SimDay",
    "SimEvent",
    "TruthSamples",
    "build_environment",
    "simulate",
]


# sampex_att_msgs/TruthEvent KIND_*
KIND_TELEMETRY_GAP = 0
KIND_MF_GAP = 1
KIND_BAD_QUATERNION = 2
KIND_EPHEMERIS_OFFSET = 3
KIND_MODE_CHANGE = 4
KIND_COAST = 5
KIND_ECLIPSE = 6

IGRF_COARSE_STEP_S = 10.0
"""Truth-field evaluation step before the cubic spline (see the module docstring)."""
PS_MARGIN_S = 30.0
"""The onboard model is evaluated this far beyond the span so the ACS has PS coverage."""


@dataclass(frozen=True)
class SimEvent:
    """A truth event (/truth/event): kind = TruthEvent KIND_*, times UTC s, value SI."""

    kind: int
    start_s: float
    end_s: float
    value: float
    detail: str


@dataclass(frozen=True)
class TruthSamples:
    """Truth at the 5 s cadence (/truth/state); all arrays have first axis N.

    q_gei_body (N, 4) xyzw; omega_body_rps (N, 3) body rate w.r.t. GEI; wheel_speed_rps
    (N,); mode (N,) PointingMode; in_eclipse (N,) (illumination < 1); illumination (N,);
    coast (N,) onboard-ACS coast state; sun_b_angle_rad (N,) between true sun and true
    field; b_true_gei_T (N, 3) IGRF of date.
    """

    t_s: FloatArray
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    wheel_speed_rps: FloatArray
    mode: IntArray
    in_eclipse: BoolArray
    illumination: FloatArray
    coast: BoolArray
    sun_b_angle_rad: FloatArray
    b_true_gei_T: FloatArray

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        shapes = {
            "q_gei_body": (n, 4),
            "omega_body_rps": (n, 3),
            "wheel_speed_rps": (n,),
            "mode": (n,),
            "in_eclipse": (n,),
            "illumination": (n,),
            "coast": (n,),
            "sun_b_angle_rad": (n,),
            "b_true_gei_T": (n, 3),
        }
        for name, want in shapes.items():
            got = getattr(self, name).shape
            if got != want:
                raise ValueError(f"TruthSamples.{name}: expected shape {want}, got {got}")

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


@dataclass(frozen=True)
class SimDay:
    """A simulated telemetry span with its truth (shared API contract)."""

    scenario: Scenario
    seed: int
    t_start_s: float
    t_end_s: float
    fss: FssSamples
    tam: TamSamples
    wheel: WheelSamples
    mta: MtaSamples
    ps: PsSets
    rs: RsSets
    as_sets: AsSets
    truth: TruthSamples
    events: tuple[SimEvent, ...]
    acs: AcsOutput


# ---------------------------------------------------------------------------
# environment


def build_environment(scenario: Scenario, t_grid_s: FloatArray) -> Environment:
    """Orbit, sun, illumination and IGRF truth field on the uniform grid ``t_grid_s``."""
    tle = scenario.orbit_tle()
    r, v = propagate(tle, t_grid_s)
    sun = sun_direction_gei(t_grid_s)
    illum = illumination(r, sun, sun_distance_m(t_grid_s))
    return Environment(
        t_s=t_grid_s,
        r_gei_m=r,
        v_gei_mps=v,
        sun_gei=sun,
        b_gei_T=truth_field(r, t_grid_s),
        illumination=illum,
    )


def truth_field(r_gei_m: FloatArray, t_s: FloatArray) -> FloatArray:
    """IGRF of date (N, 3) T on a uniform grid: every 10 s, cubic spline in between."""
    n = t_s.shape[0]
    dt = float(t_s[1] - t_s[0]) if n > 1 else 1.0
    k = max(1, round(IGRF_COARSE_STEP_S / dt))
    if n < 4 * k:
        return igrf_gei(r_gei_m, t_s)
    idx = np.arange(0, n, k)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    coarse = igrf_gei(r_gei_m[idx], t_s[idx])
    out: FloatArray = np.asarray(CubicSpline(t_s[idx], coarse, axis=0)(t_s), dtype=np.float64)
    return out


# ---------------------------------------------------------------------------
# helpers


def _runs(mask: BoolArray) -> list[tuple[int, int]]:
    """Index ranges [i0, i1) of consecutive True values."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def _grid_index(t_grid: FloatArray, t_s: FloatArray, dt: float) -> IntArray:
    idx = np.rint((t_s - t_grid[0]) / dt).astype(np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= t_grid.shape[0]):
        raise SimError("sample times fall outside the simulation grid")
    if idx.size and np.max(np.abs(t_grid[idx] - t_s)) > 1e-6:
        raise SimError(
            "telemetry phases must be multiples of dt_s "
            f"({dt} s): sample times are not on the simulation grid"
        )
    return np.asarray(idx, dtype=np.int64)


_R = TypeVar("_R", FssSamples, TamSamples, WheelSamples, MtaSamples, PsSets, RsSets, AsSets)


def _keep(record: _R, mask: BoolArray) -> _R:
    """The samples of ``record`` where ``mask`` is true, same record type."""
    return cast(_R, record.select(mask))


def _model_ps(
    scenario: Scenario,
    t_ps: FloatArray,
    *,
    model: OnboardFieldModel,
    offsets: list[EphemerisOffset],
) -> PsSets:
    """PS sets at ``t_ps``: ephemeris at t + offset(t) (Appendix B), onboard-model field."""
    t_eph = t_ps.copy()
    for f in offsets:
        t_eph = t_eph + ephemeris_offset_s(t_ps, t_ref_s=scenario.start_t_s, fault=f)
    r, v = propagate(scenario.orbit_tle(), t_eph)
    lat, lon, alt = geodetic_from_gei(r, t_ps)
    sun = sun_direction_gei(t_ps)
    return PsSets(
        t_s=t_ps,
        sequence=np.arange(t_ps.shape[0], dtype=np.int64),
        r_gei_m=r,
        v_gei_mps=v,
        lat_rad=lat,
        lon_rad=lon,
        alt_m=alt,
        b_model_gei_T=model.field_gei(r, t_ps),
        sun_gei=sun,
        in_eclipse=eclipse_flag(r, sun, sun_distance_m(t_ps)),
    )


def _angle(a: FloatArray, b: FloatArray) -> FloatArray:
    an = a / np.linalg.norm(a, axis=1, keepdims=True)
    bn = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.asarray(np.arccos(np.clip(np.sum(an * bn, axis=1), -1.0, 1.0)), dtype=np.float64)


def _phase_on_grid(phase_s: float, dt: float) -> float:
    return float(np.rint(phase_s / dt) * dt)


# ---------------------------------------------------------------------------
# the day


def simulate(scenario: Scenario, *, seed: int | None = None, hours: float | None = None) -> SimDay:
    """Simulate ``scenario`` (``hours`` overrides its duration; ``seed`` its seed)."""
    seed = scenario.seed if seed is None else int(seed)
    if seed < 0:
        raise SimError(f"seed: expected >= 0, got {seed}")
    if hours is not None and not hours > 0.0:
        raise SimError(f"hours: expected > 0, got {hours}")
    duration = scenario.duration_s if hours is None else float(hours) * 3600.0
    dt = scenario.dt_s
    tel = scenario.telemetry
    (
        rng_phase,
        rng_truth,
        rng_fss,
        rng_tam,
        rng_wheel,
        rng_ob_fss,
        rng_ob_tam,
        rng_rs,
        rng_faults,
    ) = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(9))

    # -- grid anchored at the UTC day start, covering [t0, t1]
    t0 = scenario.start_t_s
    t1 = t0 + duration
    day0 = np.floor(t0 / SECONDS_PER_DAY) * SECONDS_PER_DAY
    g0 = day0 + np.ceil((t0 - day0) / dt - 1e-9) * dt
    n = int(np.floor((t1 - g0) / dt + 1e-9)) + 1
    if n < 8:
        raise SimError(f"duration: {duration} s is too short for the {dt} s grid")
    t_grid = g0 + np.arange(n, dtype=np.float64) * dt

    env = build_environment(scenario, t_grid)
    modes = [
        ModeSegment(
            start_s=max(t0 + m.start_s, float(t_grid[0])),
            mode=PointingMode(m.mode_index),
            **m.params,
        )
        for m in scenario.modes
        if t0 + m.start_s < t1
    ]
    truth = simulate_truth(
        env,
        params=scenario.spacecraft,
        modes=modes,
        rng=rng_truth,
        control=scenario.control,
        **scenario.initial,
    )

    # -- telemetry schedules
    ps_phase = tel.ps_phase_s if tel.ps_phase_s is not None else float(rng_phase.uniform(0.0, 5.0))
    pb_phase = _phase_on_grid(tel.playback_phase_s, dt)
    t_pb = periodic_schedule(t0, t1, period_s=tel.playback_period_s, phase_s=pb_phase)
    i_pb = _grid_index(t_grid, t_pb, dt)
    t_ob = periodic_schedule(t0, t1, period_s=tel.onboard_period_s, phase_s=0.0)
    i_ob = _grid_index(t_grid, t_ob, dt)

    # -- playback sensors (downlinked)
    sun_body = rotate_gei_to_body(truth.q_gei_body, env.sun_gei)
    b_body = rotate_gei_to_body(truth.q_gei_body, env.b_gei_T)
    sens = scenario.sensors
    fss = sample_fss(t_pb, sun_body[i_pb], env.illumination[i_pb], params=sens.fss, rng=rng_fss)
    tam = sample_tam(
        t_pb, b_body[i_pb], truth.dipole_body_Am2[i_pb], params=sens.tam, rng=rng_tam
    )
    wheel = sample_wheel(t_pb, truth.wheel_speed_rps[i_pb], params=sens.wheel, rng=rng_wheel)
    mta = sample_mta(t_pb, truth.dipole_body_Am2[i_pb], params=sens.mta)

    # -- PS sets and the onboard model (Appendix B offset shared by both)
    offsets = [f for f in scenario.faults if isinstance(f, EphemerisOffset)]
    model = OnboardFieldModel()
    t_ps_all = ps_schedule(t0 - PS_MARGIN_S, t1 + PS_MARGIN_S, phase_s=ps_phase)
    ps_all = _model_ps(scenario, t_ps_all, model=model, offsets=offsets)
    in_span = (ps_all.t_s >= t0) & (ps_all.t_s < t1)
    ps = _keep(ps_all, in_span)
    ps = PsSets(**{**ps.__dict__, "sequence": np.arange(len(ps), dtype=np.int64)})

    # -- onboard ACS on 1 s samples (rod contamination compensated, seed 000 App. B)
    fss_ob = sample_fss(
        t_ob, sun_body[i_ob], env.illumination[i_ob], params=sens.fss, rng=rng_ob_fss
    )
    tam_ob = sample_tam(
        t_ob,
        b_body[i_ob],
        truth.dipole_body_Am2[i_ob],
        params=sens.tam,
        rng=rng_ob_tam,
        compensated=True,
    )
    acs_config = AcsConfig(**scenario.acs)
    acs = acs_from_streams(fss_ob, tam_ob, ps_all, acs_config)
    as_sets = acs.as_sets()

    # -- RS sets
    rs_phase = (ps_phase + tel.rs_offset_s) % tel.rs_period_s
    t_rs = rs_schedule(t0, t1, phase_s=rs_phase, period_s=tel.rs_period_s)
    b_mag = np.linalg.norm(env.b_gei_T, axis=1)
    counts = rs_counts(
        np.interp(t_rs + 0.5 * tel.rs_period_s, t_grid, b_mag),
        model=tel.count_model,
        period_s=tel.rs_period_s,
        rng=rng_rs,
    )
    stamps, _jitter = rs_clock_stamps(
        t_rs,
        t_ref_s=t0,
        clock_offset_s=tel.rs_clock_offset_s,
        drift_s_per_day=tel.rs_clock_drift_s_per_day,
        jitter_probability=tel.rs_jitter_probability,
        rng=rng_rs,
    )
    rs = make_rs_sets(stamps, counts)

    # -- faults
    events: list[SimEvent] = []
    tm_gaps: list[tuple[float, float]] = []
    mf_gaps: list[tuple[float, float]] = []
    for f in scenario.faults:
        if isinstance(f, TelemetryGap):
            a, b = t0 + f.start_s, t0 + f.start_s + f.duration_s
            tm_gaps.append((a, b))
            events.append(
                SimEvent(KIND_TELEMETRY_GAP, a, b, f.duration_s, f"telemetry gap of {f.duration_s:g} s")
            )
        elif isinstance(f, MfGap):
            a, b = t0 + f.start_s, t0 + f.start_s + f.duration_s
            mf_gaps.append((a, b))
            events.append(SimEvent(KIND_MF_GAP, a, b, f.duration_s, f"MF gap of {f.duration_s:g} s"))
        elif isinstance(f, EphemerisOffset):
            off = ephemeris_offset_s(np.array([t0, t1]), t_ref_s=t0, fault=f)
            events.append(
                SimEvent(
                    KIND_EPHEMERIS_OFFSET,
                    t0,
                    t1,
                    float(off[0]),
                    f"PS ephemeris in-track time offset {off[0]:g} s at start, "
                    f"{off[1]:g} s at end (seed 000 Appendix B)",
                )
            )
    if tm_gaps:
        fss = _keep(fss, ~gap_mask(fss.t_s, tm_gaps))
        tam = _keep(tam, ~gap_mask(tam.t_s, tm_gaps))
        wheel = _keep(wheel, ~gap_mask(wheel.t_s, tm_gaps))
        mta = _keep(mta, ~gap_mask(mta.t_s, tm_gaps))
        ps = _keep(ps, ~gap_mask(ps.t_s, tm_gaps))
        rs = _keep(rs, ~gap_mask(t_rs, tm_gaps))
        as_sets = _keep(as_sets, ~gap_mask(as_sets.t_s, tm_gaps))
    if mf_gaps:
        tam = _keep(tam, ~gap_mask(tam.t_s, mf_gaps))
    for f in scenario.faults:
        if isinstance(f, BadQuaternions):
            as_sets, bad_t = inject_bad_quaternions(as_sets, fault=f, t_ref_s=t0, rng=rng_faults)
            for tb in bad_t:
                events.append(
                    SimEvent(
                        KIND_BAD_QUATERNION,
                        float(tb),
                        float(tb),
                        float(np.deg2rad(f.off_axis_deg)),
                        f"bad AS quaternion, sunline {f.off_axis_deg:g} deg off body +Y",
                    )
                )

    # -- truth samples and events
    truth_samples = _truth_samples(t_pb, i_pb, env, truth, acs)
    events.extend(_mode_events(truth, t_grid))
    events.extend(_coast_events(acs, tel.onboard_period_s))
    events.extend(_eclipse_events(env, dt))
    events.sort(key=lambda e: (e.start_s, e.kind))

    return SimDay(
        scenario=scenario,
        seed=seed,
        t_start_s=t0,
        t_end_s=t1,
        fss=fss,
        tam=tam,
        wheel=wheel,
        mta=mta,
        ps=ps,
        rs=rs,
        as_sets=as_sets,
        truth=truth_samples,
        events=tuple(events),
        acs=acs,
    )


def _truth_samples(
    t_pb: FloatArray, i_pb: IntArray, env: Environment, truth: TruthTrajectory, acs: AcsOutput
) -> TruthSamples:
    j = np.searchsorted(acs.t_s, t_pb + 1e-6, side="right") - 1
    coast = np.where(j >= 0, acs.coast[np.clip(j, 0, None)], False)
    return TruthSamples(
        t_s=t_pb.copy(),
        q_gei_body=truth.q_gei_body[i_pb].copy(),
        omega_body_rps=truth.omega_body_rps[i_pb].copy(),
        wheel_speed_rps=truth.wheel_speed_rps[i_pb].copy(),
        mode=np.asarray(truth.mode[i_pb], dtype=np.int64),
        in_eclipse=env.illumination[i_pb] < 1.0,
        illumination=env.illumination[i_pb].copy(),
        coast=np.asarray(coast, dtype=bool),
        sun_b_angle_rad=_angle(env.sun_gei[i_pb], env.b_gei_T[i_pb]),
        b_true_gei_T=env.b_gei_T[i_pb].copy(),
    )


def _mode_events(truth: TruthTrajectory, t_grid: FloatArray) -> list[SimEvent]:
    mode = np.asarray(truth.mode)
    change = np.flatnonzero(np.diff(mode) != 0) + 1
    starts = [0, *change.tolist()]
    out = []
    for k, i in enumerate(starts):
        end = float(t_grid[starts[k + 1]]) if k + 1 < len(starts) else float(t_grid[-1])
        m = int(mode[i])
        out.append(
            SimEvent(KIND_MODE_CHANGE, float(t_grid[i]), end, float(m), f"mode {MODE_NAMES[m]}")
        )
    return out


_REASONS = {1: "sun-B angle (sunlit)", 2: "sun-B angle (eclipse)", 3: "no sun yet", 4: "bad input"}


def _coast_events(acs: AcsOutput, period_s: float) -> list[SimEvent]:
    out = []
    for a, b in _runs(acs.coast):
        end = float(acs.t_s[b]) if b < acs.t_s.shape[0] else float(acs.t_s[b - 1] + period_s)
        reason = int(acs.reason[a])
        angles = acs.sun_b_angle_rad[a:b]
        value = float(np.nanmin(angles)) if np.any(np.isfinite(angles)) else float("nan")
        out.append(
            SimEvent(
                KIND_COAST,
                float(acs.t_s[a]),
                end,
                value,
                f"onboard ACS coast: {_REASONS.get(reason, 'reason ' + str(reason))}",
            )
        )
    return out


def _eclipse_events(env: Environment, dt: float) -> list[SimEvent]:
    out = []
    t = env.t_s
    for a, b in _runs(env.illumination < 1.0):
        end = float(t[b]) if b < t.shape[0] else float(t[b - 1] + dt)
        out.append(
            SimEvent(
                KIND_ECLIPSE,
                float(t[a]),
                end,
                float(np.min(env.illumination[a:b])),
                "eclipse (umbra or penumbra); value = minimum illumination",
            )
        )
    return out
