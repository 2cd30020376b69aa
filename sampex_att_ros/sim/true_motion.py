"""True attitude, rates and actuator history of a simulated day (``simulate_truth``).

The environment (orbit, sun, true field, illumination) comes in as arrays on a uniform
time grid; the rigid body + wheel equations (seed 002 eqs 1-5, :mod:`.dynamics`) are
integrated with fixed-step RK4 between grid points, with the external torques of
:mod:`.torques` and the control laws of :mod:`.control` evaluated once per grid step and
held over it.  The pointing law in force comes from a schedule of :class:`ModeSegment`.

Per step k (state at t_k, commands held on [t_k, t_k+1)):

1. what the ACS knows (:mod:`.onboard`, when ``onboard`` inputs are given, as
   :func:`.engine.simulate` does): the FSS and TAM read the true attitude (the TAM with
   the field of the rods in force, the dipole of step k-1), the onboard ACS solves TRIAD
   or coasts (seed 000 sections 2-4), its rate tracker and Euler propagation give the
   attitude and rate the control laws use; the body sunline is the FSS's, the body field
   the compensated TAM's.  Without ``onboard`` the laws use the truth (perfect knowledge:
   the tests of the laws themselves);
2. target about +Y (:mod:`.pointing_laws`): the slew- and acceleration-limited ORR / MORR phase
   at t_k+1 (:class:`.pointing_laws.PhaseSlewLimiter`, starting from the ACS's phase and rate at
   the segment start), through the look-ahead arcs of :func:`.pointing_laws.ram_viable_arcs`
   where the ram constraint applies (:meth:`ModeSegment.ram_constrained`: MORR_RAM, and
   ORR before late 1996, seed 000 section 1), followed by the wheel with rate and
   acceleration feed-forward, or the spin-rate profile (1 rpm, linear ramps over
   ``ramp_s`` from the rate at the start of SPIN_UP / SPIN_DOWN);
3. actuators (:mod:`.control`): in ORR/MORR the wheel tracks the phase and the rods dump
   wheel momentum; in the spin modes the wheel drives the spin rate by momentum exchange
   and the rods hold the total pitch momentum at its non-spin value (ASSUMED, see
   :mod:`.control`); without a wheel (``ControlParams.wheel_enabled`` false, the
   2007-2012 spin) the rods hold the commanded pitch rate instead; in every mode the rods
   precess the momentum onto the sun and damp nutation; no rods in eclipse (the ACS's
   eclipse flag: "during eclipses when there is no magnetic control", seed 002 section
   7); torque, speed and dipole limits;
4. one RK4 step (or several if the grid step exceeds ``max_step_s``).

The mode label follows what is achieved (seed 000 Table A1 columns "full spin reached" and
"spin-down complete"): a SPIN segment is labelled SPIN_UP until ``|w_y / w_spin - 1| < 1 %``
and a non-spin segment that follows a spin-type one SPIN_DOWN until ``|w_y - w_orr|`` is
below 1 % of the spin rate (:data:`TRANSITION_TOLERANCE`).  A SPIN or SPIN_DOWN start
defaults to the spin-mode wheel momentum ``h_nom - Iy (w_spin - w_orr)`` (with a wheel;
without one the wheel stays at its nominal speed) and to the steady spin of the wheel
momentum actually on board.

Sun acquisition (seed 002 section 5, PB705): the wheel is held at its nominal speed while
the rods precess the momentum onto the sun and damp nutation, holding the pitch rate;
once +Y is within ``ControlParams.acquisition_engage_rad`` of the sun and the transverse
rate below ``acquisition_engage_rate_rps`` (the ACS's own sunline and rates) the wheel
follows the ORR target ("w_y drops from 0.3 to 0.06 deg/s partly due to a substantial
wheel torque"), from the body's phase and rate, so a following ORR segment continues
from the same target: the hand-over to 1-RPO needs no re-phasing slew.  The default
initial state of a SUN_ACQUISITION start is PB705-like: w_y = 0.3 deg/s and a transverse
rate of 0.6 deg/s (which, with the wheel momentum, nutates at ~120 s), the momentum 15
deg (ASSUMED) from the sun so that the FSS sees the sun from t = 0 (:func:`.truth_modes.
pb705_state`), random phases from ``rng``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import FloatArray
from ..core.astro.frames import as_vector_stack
from ..core.errors import ScenarioError, SimError
from ..core.kit.quat import Quat, Vec3, cross, rot_body_to_gei, rot_gei_to_body
from .control import (
    ControlParams,
    dump_torque_demand,
    limit_wheel_torque,
    rod_dipole_prioritised,
    rod_torque_demand,
    spin_rate_command,
    spin_wheel_reference,
    wheel_pitch_torque,
    wheel_rate_torque,
    wheel_speed_hold_torque,
)
from .dynamics import angular_momentum_gei, inverse_inertia_tuple, omega_from_momentum, rk4_step
from .onboard import OnboardAcs, OnboardInputs
from .pointing_laws import (
    SPIN_RATE_RPS,
    PhaseSlewLimiter,
    PointingMode,
    attitude_from_phase,
    morr_preferred_phase,
    orr_phase,
    ram_constraint_in_force,
    ram_phase,
    sun_plane_basis,
)
from .spacecraft import SpacecraftParams
from .torques import ExternalTorque, lerp3
from .truth_modes import (
    RAMP_MODES,
    SPIN_MODES,
    TRANSITION_TOLERANCE,
    initial_phase,
    pb705_state,
    ram_arcs_by_segment,
    segment_index,
    steady_spin_start,
    transition_done,
    transition_label,
)

__all__ = [
    "TRANSITION_TOLERANCE",
    "Environment",
    "ModeSegment",
    "PointingMode",
    "TruthTrajectory",
    "orr_rate_rps",
    "simulate_truth",
]


def _stack(name: str, value: ArrayLike, n: int, width: int) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (n, width):
        raise SimError(f"Environment.{name}: expected shape ({n}, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SimError(f"Environment.{name}: contains non-finite values")
    return arr


@dataclass(frozen=True)
class Environment:
    """Environment on the simulation grid (GEI of date, SI).

    Attributes:
        t_s: (N,) UTC seconds since 1970, uniform step ``dt_s``, N >= 2.
        r_gei_m: (N, 3) position, m.      v_gei_mps: (N, 3) velocity, m/s.
        sun_gei: (N, 3) unit sun vector.  b_gei_T: (N, 3) true field, T.
        illumination: (N,) 0 (umbra) .. 1 (full sun).
    """

    t_s: FloatArray
    r_gei_m: FloatArray
    v_gei_mps: FloatArray
    sun_gei: FloatArray
    b_gei_T: FloatArray
    illumination: FloatArray
    dt_s: float = field(init=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, dtype=np.float64)
        if t.ndim != 1 or t.shape[0] < 2:
            raise SimError(f"Environment.t_s: expected shape (N,) with N >= 2, got {t.shape}")
        if not np.all(np.isfinite(t)):
            raise SimError("Environment.t_s: contains non-finite values")
        n = t.shape[0]
        steps = np.diff(t)
        dt = float((t[-1] - t[0]) / (n - 1))
        if not dt > 0.0 or np.max(np.abs(steps - dt)) > 1e-6 * max(dt, 1.0):
            raise SimError(
                f"Environment.t_s: expected a uniform increasing grid, steps range "
                f"{steps.min()}..{steps.max()} s"
            )
        sun = _stack("sun_gei", self.sun_gei, n, 3)
        norm = np.linalg.norm(sun, axis=1)
        if np.max(np.abs(norm - 1.0)) > 1e-6:
            raise SimError(f"Environment.sun_gei: expected unit vectors, norms {norm.min()}..{norm.max()}")
        ill = np.asarray(self.illumination, dtype=np.float64)
        if ill.shape != (n,):
            raise SimError(f"Environment.illumination: expected shape ({n},), got {ill.shape}")
        if not np.all((ill >= 0.0) & (ill <= 1.0)):
            raise SimError("Environment.illumination: values must be in [0, 1]")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "r_gei_m", _stack("r_gei_m", self.r_gei_m, n, 3))
        object.__setattr__(self, "v_gei_mps", _stack("v_gei_mps", self.v_gei_mps, n, 3))
        object.__setattr__(self, "sun_gei", sun)
        object.__setattr__(self, "b_gei_T", _stack("b_gei_T", self.b_gei_T, n, 3))
        object.__setattr__(self, "illumination", ill)
        object.__setattr__(self, "dt_s", dt)


@dataclass(frozen=True)
class ModeSegment:
    """A pointing law in force from ``start_s`` (UTC s) until the next segment.

    ``spin_rate_rps``: SPIN target and SPIN_UP end rate (rad/s, positive about +Y);
    ``ramp_s``: duration of the SPIN_UP / SPIN_DOWN rate ramp (assumed 2400 s, within the
    ~2000-6000 s of seed 000 Appendix A);
    ``ram_avoidance``: the ram constraint applies (boresight >= 90 deg from the velocity,
    seed 000 section 1); None: by the law and the date (:meth:`ram_constrained`).
    """

    start_s: float
    mode: PointingMode
    spin_rate_rps: float = SPIN_RATE_RPS
    ramp_s: float = 2400.0
    ram_avoidance: bool | None = None

    def ram_constrained(self) -> bool:
        """The ram constraint applies: as set, else MORR_RAM always, MORR_NORAM never, ORR
        and SUN_ACQUISITION (which hands over to ORR) while the constraint programmed
        before launch was in force (:func:`.pointing_laws.ram_constraint_in_force`)."""
        if self.ram_avoidance is not None:
            return bool(self.ram_avoidance)
        if self.mode == PointingMode.MORR_RAM:
            return True
        if self.mode in (PointingMode.ORR, PointingMode.SUN_ACQUISITION):
            return ram_constraint_in_force(self.start_s)
        return False

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "mode", PointingMode(int(self.mode)))
        except ValueError as exc:
            raise ScenarioError(f"ModeSegment.mode: unknown pointing mode {self.mode!r}") from exc
        if not math.isfinite(self.start_s):
            raise ScenarioError(f"ModeSegment.start_s: must be finite, got {self.start_s}")
        if not (math.isfinite(self.ramp_s) and self.ramp_s > 0.0):
            raise ScenarioError(f"ModeSegment.ramp_s: must be finite and > 0, got {self.ramp_s}")
        if not math.isfinite(self.spin_rate_rps):
            raise ScenarioError(f"ModeSegment.spin_rate_rps: must be finite, got {self.spin_rate_rps}")
        if self.ram_avoidance is not None:
            if self.ram_avoidance not in (0, 1):
                raise ScenarioError(
                    f"ModeSegment.ram_avoidance: expected true/false (1/0), got {self.ram_avoidance}"
                )
            object.__setattr__(self, "ram_avoidance", bool(self.ram_avoidance))


@dataclass(frozen=True)
class TruthTrajectory:
    """Simulated truth on the environment grid (GEI, body = sampex_body, SI).

    Attributes:
        t_s: (N,).  q_gei_body: (N, 4) (x, y, z, w).  omega_body_rps: (N, 3) body rate
        w.r.t. GEI.  wheel_speed_rps: (N,) about +Y.  wheel_torque_Nm: (N,) motor torque
        on the wheel held over [t_k, t_k+1).  dipole_body_Am2: (N, 3) commanded
        (saturated) rod dipole, held likewise.  mode: (N,) PointingMode values of the
        achieved state (a scheduled SPIN is SPIN_UP until at full spin, see above).
        q_est_gei_body: (N, 4) the attitude the control laws used at t_k: the onboard
        ACS estimate (:mod:`.onboard`), or the truth when run with perfect knowledge.
        omega_est_body_rps: (N, 3) the body rate the control laws used, rad/s.
        acs_solution: (N,) the onboard ACS solved TRIAD at t_k (false: coast, no sample,
        or perfect knowledge).
        phase_cmd_rad: (N,) target phase of the boresight about the sunline commanded for
        t_k in the non-spin laws (and sun acquisition once engaged), rad, continuous; NaN
        elsewhere.
        ram_constrained: (N,) the ram constraint applied to the law in force.
    """

    t_s: FloatArray
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    wheel_speed_rps: FloatArray
    wheel_torque_Nm: FloatArray
    dipole_body_Am2: FloatArray
    mode: NDArray[np.int64]
    q_est_gei_body: FloatArray
    omega_est_body_rps: FloatArray
    acs_solution: NDArray[np.bool_]
    phase_cmd_rad: FloatArray
    ram_constrained: NDArray[np.bool_]

    def dipole_in_force_body_Am2(self) -> FloatArray:
        """(N, 3) rod dipole acting at t_k, when the sensors are read: the one commanded
        at t_k-1 (zero at the first step), A m^2, body."""
        d = np.zeros_like(self.dipole_body_Am2)
        d[1:] = self.dipole_body_Am2[:-1]
        return d


def orr_rate_rps(env: Environment) -> FloatArray:
    """Rate (rad/s, about +Y) of the ORR phase: ``sgn(n . s) |r x v| / |r|^2``."""
    h = np.cross(env.r_gei_m, env.v_gei_mps)
    sense = np.where(np.sum(h * env.sun_gei, axis=1) >= 0.0, 1.0, -1.0)
    return np.asarray(sense * np.linalg.norm(h, axis=1) / np.sum(env.r_gei_m**2, axis=1))


def _tuples(a: FloatArray) -> list[Vec3]:
    return [(float(x), float(y), float(z)) for x, y, z in a.tolist()]


def simulate_truth(
    env: Environment,
    *,
    params: SpacecraftParams,
    modes: Sequence[ModeSegment],
    rng: np.random.Generator,
    q0_gei_body: ArrayLike | None = None,
    omega0_body_rps: ArrayLike | None = None,
    wheel_speed0_rps: float | None = None,
    control: ControlParams = ControlParams(),  # noqa: B008 - frozen, immutable default
    max_step_s: float = 1.0,
    onboard: OnboardInputs | None = None,
) -> TruthTrajectory:
    """Integrate the controlled attitude over ``env``'s grid; see the module docstring.

    Defaults of the initial state: on the target of the first mode (phase, +Y on the sun,
    rate about +Y = the law's rate, nominal wheel speed), or PB705-like tumbling when the
    first mode is SUN_ACQUISITION.  ``rng`` draws the noise torque and the random parts of
    the default initial state.  ``max_step_s`` bounds the RK4 step (grid steps longer than
    that are split into equal sub-steps with the commands held).  ``onboard``: what the
    simulated ACS knows besides its sensors (:mod:`.onboard`); the control laws then use
    the ACS's own estimate.  None: they use the truth (perfect knowledge; tests of the
    laws themselves).
    """
    if not isinstance(env, Environment):
        raise SimError(f"env: expected Environment, got {type(env).__name__}")
    if not (math.isfinite(max_step_s) and max_step_s > 0.0):
        raise SimError(f"max_step_s: must be finite and > 0, got {max_step_s}")
    seg_of = segment_index(env.t_s, [m.start_s for m in modes])
    n = env.t_s.shape[0]
    dt = env.dt_s
    n_sub = max(1, math.ceil(dt / max_step_s - 1e-9))
    sub_dt = dt / n_sub

    inertia = params.inertia()
    inv_i = inverse_inertia_tuple(inertia)
    ix, iy, iz = float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2])
    iw = params.wheel_inertia_kgm2
    h_nom = params.wheel_momentum_nominal_Nms
    h_max = iw * params.wheel_speed_max_rps
    tau_max = params.wheel_torque_max_Nm
    mu_max = params.dipole_max_Am2
    margin = control.ram_margin_rad
    max_step = control.max_slew_rate_rps * dt
    limiter = PhaseSlewLimiter(
        max_step=max_step, max_step_change=control.max_slew_accel_rps2 * dt * dt, margin_rad=margin
    )
    cos_engage = math.cos(control.acquisition_engage_rad)
    kp_ok = control.wheel_enabled
    control_transition = replace(
        control, nutation_damping_gain_per_s=control.transition_nutation_damping_gain_per_s
    )
    rods_ok = control.rods_enabled and params.magnetic_torque

    # Laws precomputed on the grid (vectorised).
    seg_ram = [m.ram_constrained() for m in modes]
    phi_orr = orr_phase(env.r_gei_m, env.v_gei_mps, env.sun_gei)
    w_orr = orr_rate_rps(env)
    phi_morr = morr_preferred_phase(env.r_gei_m, env.sun_gei, env.b_gei_T, phi_start_rad=float(phi_orr[0]))
    phi_ram = ram_phase(env.v_gei_mps, env.sun_gei)
    viable_lo, viable_hi = ram_arcs_by_segment(
        seg_of, seg_ram, phi_ram, max_step_rad=max_step, margin_rad=margin
    )
    e1, e2 = sun_plane_basis(env.sun_gei)
    if params.env_noise_torque_Nm > 0.0:
        noise = rng.normal(scale=params.env_noise_torque_Nm, size=(n, 3))
    else:
        noise = np.zeros((n, 3))

    # Initial state.
    first_i = int(seg_of[0])
    first = modes[first_i]
    speed_def = params.wheel_speed_nominal_rps
    spin_start = first.mode in (PointingMode.SPIN, PointingMode.SPIN_DOWN)
    if spin_start and kp_ok:  # the spin-mode wheel momentum of the momentum exchange
        speed_def = spin_wheel_reference(h_nom, iy, first.spin_rate_rps, float(w_orr[0])) / iw
    speed0 = speed_def if wheel_speed0_rps is None else float(wheel_speed0_rps)
    if not (math.isfinite(speed0) and abs(speed0) <= params.wheel_speed_max_rps):
        raise SimError(f"wheel_speed0_rps: must be finite and within +-wheel_speed_max_rps, got {speed0}")
    if first.mode == PointingMode.SUN_ACQUISITION and (q0_gei_body is None or omega0_body_rps is None):
        q_def, w_def = pb705_state(env.sun_gei[0], rng, inertia, iw * speed0)
    else:
        phi0 = initial_phase(
            first.mode, float(phi_orr[0]), float(phi_morr[0]), float(phi_ram[0]), margin, seg_ram[first_i]
        )
        q_def = attitude_from_phase(env.sun_gei[0], phi0)[0]
        rate0 = (
            first.spin_rate_rps
            if first.mode in (PointingMode.SPIN, PointingMode.SPIN_DOWN)
            else float(w_orr[0])
        )
        w_def = np.array([0.0, rate0, 0.0])
    if spin_start and first.spin_rate_rps != 0.0:
        q_def, w_def = steady_spin_start(q_def, inertia, iw * speed0, first.spin_rate_rps)
    q0 = q_def if q0_gei_body is None else as_vector_stack(q0_gei_body, name="q0_gei_body", width=4)[0]
    w0 = w_def if omega0_body_rps is None else as_vector_stack(omega0_body_rps, name="omega0_body_rps")[0]
    if not (np.all(np.isfinite(q0)) and np.linalg.norm(q0) > 0.0 and np.all(np.isfinite(w0))):
        raise SimError("q0_gei_body / omega0_body_rps: must be finite, q non-zero")
    q0 = q0 / np.linalg.norm(q0)
    l0 = angular_momentum_gei(q0, w0, iw * speed0, inertia)[0]
    q: Quat = (float(q0[0]), float(q0[1]), float(q0[2]), float(q0[3]))
    lg: Vec3 = (float(l0[0]), float(l0[1]), float(l0[2]))
    h = iw * speed0
    if onboard is not None:
        if onboard.is_sample.shape != (n,):
            raise SimError(f"onboard: expected inputs for {n} grid steps, got {onboard.is_sample.shape}")
        # the ACS had been running before the span: it starts knowing the state
        ob: OnboardAcs | None = OnboardAcs(
            onboard, q, (float(w0[0]), float(w0[1]), float(w0[2])), inertia_kgm2=inertia, h0_Nms=h
        )
    else:
        ob = None

    # Outputs.
    out_q = np.empty((n, 4))
    out_w = np.empty((n, 3))
    out_speed = np.empty(n)
    out_tw = np.empty(n)
    out_mu = np.empty((n, 3))
    out_mode = np.empty(n, dtype=np.int64)
    out_qe = np.empty((n, 4))
    out_we = np.empty((n, 3))
    out_sol = np.zeros(n, dtype=bool)
    out_phi = np.full(n, np.nan)
    out_ram = np.zeros(n, dtype=bool)

    r_l = _tuples(env.r_gei_m)
    b_l = _tuples(env.b_gei_T)
    s_l = _tuples(env.sun_gei)
    e1_l = _tuples(e1)
    e2_l = _tuples(e2)
    nz_l = _tuples(noise)
    ill_l = env.illumination.tolist()
    phi_orr_l = phi_orr.tolist()
    phi_morr_l = phi_morr.tolist()
    phi_ram_l = phi_ram.tolist()
    w_orr_l = w_orr.tolist()
    vlo_l = viable_lo.tolist()
    vhi_l = viable_hi.tolist()
    t_l = env.t_s.tolist()
    seg_l = seg_of.tolist()
    torque = ExternalTorque(params)
    zero: Vec3 = (0.0, 0.0, 0.0)
    i00, i01, i02 = (float(v) for v in inertia[0])
    i10, i11, i12 = (float(v) for v in inertia[1])
    i20, i21, i22 = (float(v) for v in inertia[2])
    engage_rate = control.acquisition_engage_rate_rps

    seg_cur = -1
    phi_cmd = 0.0
    rate_start = 0.0
    rate_prev = 0.0  # target rate of the previous step (acceleration feed-forward)
    t_seg0 = 0.0
    engaged = False
    label = PointingMode.ORR  # the mode label while a transition is not yet achieved
    pending = False
    spin_ref = SPIN_RATE_RPS  # full rate of the last spin-type segment
    mu: Vec3 = zero  # dipole commanded at the previous step, in force at the reading
    rod_torque: Vec3 = zero  # the ACS's reckoning of the rods' torque over the last step
    for k in range(n):
        w = omega_from_momentum(q, lg, h, inv_i)
        out_q[k] = q
        out_w[k] = w
        out_speed[k] = h / iw
        seg = modes[seg_l[k]]
        mode = seg.mode

        # What the ACS knows (module .onboard), or the truth with perfect knowledge.
        if ob is not None:
            ob.update(k, t_l[k], dt, q, s_l[k], b_l[k], ill_l[k], mu, h, rod_torque)
            qc, wc = ob.q, ob.w
            s_b, b_b, eclipse = ob.sun_body, ob.b_body, ob.eclipse
            out_sol[k] = ob.solution
        else:
            qc, wc = q, w
            s_b = rot_gei_to_body(q, s_l[k])
            b_b = rot_gei_to_body(q, b_l[k])
            eclipse = ill_l[k] < 1.0
        out_qe[k] = qc
        out_we[k] = wc
        zx, zy, zz = rot_body_to_gei(qc, (0.0, 0.0, 1.0))
        a1, a2 = e1_l[k], e2_l[k]
        phi_b = math.atan2(zx * a2[0] + zy * a2[1] + zz * a2[2], zx * a1[0] + zy * a1[1] + zz * a1[2])
        if seg_l[k] != seg_cur:
            prev = modes[seg_cur].mode if seg_cur >= 0 else None
            handover = prev == PointingMode.SUN_ACQUISITION and engaged and mode == PointingMode.ORR
            seg_cur = seg_l[k]
            if not handover:  # from an engaged acquisition ORR goes on from the same target
                phi_cmd = phi_b
                rate_prev = wc[1]
                limiter.reset(phi_b, wc[1] * dt)
            rate_start = wc[1]
            t_seg0 = t_l[k]
            engaged = False
            label, pending = transition_label(mode, prev)
            if mode in SPIN_MODES:
                spin_ref = seg.spin_rate_rps
        if pending and transition_done(mode, w[1], seg.spin_rate_rps, w_orr_l[k], spin_ref):
            pending = False
        out_mode[k] = int(label if pending else mode)
        ram_on = seg_ram[seg_l[k]]
        out_ram[k] = ram_on

        # Wheel: pitch (seed 002 section 2).  y_err / y_gain: the rods' pitch-momentum demand.
        y_err = h - h_nom
        y_gain = control.momentum_dump_gain_per_s
        # sun acquisition engages once +Y is near the sun and the nutation damped (by the
        # ACS's own sunline and rates); the limiter starts from the body's phase and rate
        if (
            mode == PointingMode.SUN_ACQUISITION
            and not engaged
            and s_b[1] >= cos_engage
            and math.hypot(wc[0], wc[2]) < engage_rate
        ):
            engaged = True
            phi_cmd = phi_b
            rate_prev = wc[1]
            limiter.reset(phi_b, wc[1] * dt)
        phased = mode in (PointingMode.ORR, PointingMode.MORR_NORAM, PointingMode.MORR_RAM) or (
            mode == PointingMode.SUN_ACQUISITION and engaged
        )
        if phased:
            # target at t_k+1 (phi_cmd is the one at t_k): the rate and acceleration
            # feed-forward then act over the step in which the target moves; an engaged
            # acquisition tracks the ORR target, so the hand-over needs no slew
            same = k + 1 < n and (seg_l[k + 1] == seg_l[k] or seg_ram[seg_l[k + 1]] == ram_on)
            j = k + 1 if same else k
            pref = phi_morr_l[j] if mode in (PointingMode.MORR_NORAM, PointingMode.MORR_RAM) else phi_orr_l[j]
            new = limiter.step(pref, phi_ram_l[j], (vlo_l[j], vhi_l[j])) if ram_on else limiter.step(pref)
            out_phi[k] = phi_cmd
            rate_next = (new - phi_cmd) / dt
            accel = (rate_next - rate_prev) / dt
            rate_cmd = 0.5 * (rate_next + rate_prev)
            rate_prev = rate_next
            err = (phi_cmd - phi_b + math.pi) % (2.0 * math.pi) - math.pi
            phi_cmd = new
            tau = wheel_pitch_torque(err, wc[1] - rate_cmd, iy, control, accel)
        elif mode == PointingMode.SUN_ACQUISITION:  # the rods hold the body's pitch rate
            rate_cmd = rate_start
            y_err = iy * (wc[1] - rate_start)
            tau = wheel_speed_hold_torque(h / iw, params.wheel_speed_nominal_rps, iw, control)
        else:  # spin modes: wheel momentum exchange, the rods hold the total pitch momentum
            if mode == PointingMode.SPIN:
                rate_cmd, accel = seg.spin_rate_rps, 0.0
            else:
                end = seg.spin_rate_rps if mode == PointingMode.SPIN_UP else w_orr_l[k]
                rate_cmd, accel = spin_rate_command(t_l[k] - t_seg0, seg.ramp_s, rate_start, end)
            y_err = h - spin_wheel_reference(h_nom, iy, rate_cmd, w_orr_l[k])
            tau = wheel_rate_torque(wc[1] - rate_cmd, accel, iy, control)
        if kp_ok:
            tau = limit_wheel_torque(tau, h, dt, torque_max_Nm=tau_max, h_max_Nms=h_max)
        else:  # no wheel (failed 2007/229, seed 000 Appendix A): the rods hold the pitch rate
            tau = 0.0
            y_err = iy * (wc[1] - rate_cmd)
            y_gain = control.rod_rate_hold_gain_per_s

        # Rods: precession, nutation damping, dumping; none in eclipse (seed 002 s. 7).
        if rods_ok and not eclipse:
            l_b = (
                i00 * wc[0] + i01 * wc[1] + i02 * wc[2],
                i10 * wc[0] + i11 * wc[1] + i12 * wc[2] + h,
                i20 * wc[0] + i21 * wc[1] + i22 * wc[2],
            )  # the ACS's momentum: I w_est + h (eq 5)
            mu = rod_dipole_prioritised(
                rod_torque_demand(
                    s_b, wc, l_b, ix, iz, control_transition if mode in RAMP_MODES else control
                ),
                dump_torque_demand(y_err, y_gain, control.pitch_rod_torque_max_Nm),
                b_b,
                mu_max,
                control.rod_pitch_weight,
                control.rod_pitch_gate,
            )
        else:
            mu = zero
        rod_torque = cross(mu, b_b)
        out_tw[k] = tau
        out_mu[k] = mu

        k1 = k + 1 if k + 1 < n else k
        torque.set_step(r_l[k], r_l[k1], b_l[k], b_l[k1], mu, nz_l[k])
        if k + 1 < n:
            if n_sub == 1:
                q, lg, h = rk4_step(q, lg, h, dt, tau, inv_i, torque)
            else:
                r0, r1, bb0, bb1 = r_l[k], r_l[k1], b_l[k], b_l[k1]
                for j in range(n_sub):
                    f0, f1 = j / n_sub, (j + 1) / n_sub
                    torque.set_step(
                        lerp3(r0, r1, f0),
                        lerp3(r0, r1, f1),
                        lerp3(bb0, bb1, f0),
                        lerp3(bb0, bb1, f1),
                        mu,
                        nz_l[k],
                    )
                    q, lg, h = rk4_step(q, lg, h, sub_dt, tau, inv_i, torque)

    return TruthTrajectory(
        t_s=env.t_s.copy(),
        q_gei_body=out_q,
        omega_body_rps=out_w,
        wheel_speed_rps=out_speed,
        wheel_torque_Nm=out_tw,
        dipole_body_Am2=out_mu,
        mode=out_mode,
        q_est_gei_body=out_qe,
        omega_est_body_rps=out_we,
        acs_solution=out_sol,
        phase_cmd_rad=out_phi,
        ram_constrained=out_ram,
    )
