"""Attitude control laws of the simulated ACS: wheel pitch loop and torque-rod laws.

Actuators (seed 002 section 2): "Pitch control is derived through the wheel whose axis
coincides with the body y-axis, whereas the MTA primarily provides roll and yaw control,
and angular momentum dumping."  All laws run once per simulation step (zero-order hold).

Wheel (motor torque ``tau_w`` on the wheel, reaction ``-tau_w`` on the body, eq 5):
  PD on the phase error about +Y with rate and acceleration feed-forward,
  ``tau_w = Iy (kd (w_y - w_cmd) - kp wrap(phi_cmd - phi_body) - dw_cmd/dt)``, kp = wp^2,
  kd = 2 zeta wp;
  rate-only (kp = 0) in sun acquisition once engaged, and in the spin modes with the
  ramp's acceleration feed-forward (:func:`wheel_rate_torque`); a speed hold
  ``tau_w = -g I_whl (w_whl - w_ref)`` in sun acquisition before the wheel engages; then
  torque and speed limits.

Rods (desired body torque ``T``; only torques normal to B can be made): T is first moved
onto the plane normal to B by the weighted least-squares correction
``T' = T - (b . T) W^-1 b / (b^T W^-1 b)``, W = diag(1, w_pitch, 1), so that with a large
``w_pitch`` the pitch (y) torque is kept and the correction goes into x and z (the wheel,
not the rods, owns pitch); then the cross-product law ``mu = (B x T') / |B|^2`` gives
``mu x B = T'`` exactly; the dipole is scaled down as a whole so no rod exceeds its
saturation.  The dumping dipole only uses what the primary (precession + nutation)
dipole leaves of each rod's range.  Demands:
  * precession (sun on +Y, and in spin the spin axis on the sun): for a momentum-biased
    body the momentum moves along the applied torque, so ``T_p = kp_L |L| s_perp`` with
    ``s_perp`` the body sun vector minus its component along the momentum direction
    ``L / |L|`` (unit length when the sun is behind it); L then turns toward the sun at
    ``kp_L sin(angle)`` and +Y follows it through the nutation damping.  (A law on the
    +Y axis itself, which cones about L, pumps the nutation when kp_L ~ k_n: measured.)
  * nutation damping: ``T_n = -k_n (Ix w_x, 0, Iz w_z)``;
  * momentum dumping: ``T_d = -k_d (h - h_nom) y``; the wheel loop then hands the body
    torque to the wheel, driving h toward h_nom;
  * spin modes (ASSUMED: the flight spin-up law is not public): momentum exchange.  The
    wheel drives the body rate about +Y along the commanded profile (rate loop with
    acceleration feed-forward, :func:`wheel_rate_torque`) and the rods hold the *total*
    pitch momentum ``Iy w_y + h`` at its non-spin value ``Iy w_orr + h_nom`` by dumping
    the wheel toward ``h_ref = h_nom - Iy (w_cmd - w_orr)`` (:func:`spin_wheel_reference`).
    The 1 rpm spin (Iy x 0.1053 = 2.0 N m s) then takes the wheel from +0.89 to about
    -1.1 N m s (-347 rad/s) and back at spin-down, inside the +-2.24 N m s limit, and the
    spin-up/down lasts exactly the commanded ramp (2226 s on 1996/239, seed 000 Table A1).
    Rods alone (~1e-3 N m at best, much less on average with the pitch gate) need
    ~7000 s for the 2 N m s on a near noon-midnight orbit: too slow for Table A1;
  * sun acquisition before the wheel engages: ``T = -k_d Iy (w_y - w_y0) y`` holds the
    body's pitch rate (PB705: "w_y constant at about 0.3 deg/sec");
  * no wheel (``wheel_enabled`` false; the wheel failed on 2007/229 and the craft was then
    spun up to 1 rpm and "kept there" by the rods, seed 000 section 1 and Appendix A):
    there is no momentum to exchange, so in every mode the rods' pitch demand is a rate
    hold ``T = -k_r Iy (w_y - w_cmd) y`` on the mode's commanded rate (1 rpm in SPIN, the
    ramp in SPIN_UP/DOWN, the slew-limited target's rate in ORR/MORR), while the same
    precession and nutation laws keep the momentum on the sun.  Without the wheel's
    momentum the steady spin is about the principal axis nearest +Y (the momentum and the
    rate are parallel there), ~5 deg from +Y with the assumed products of inertia
    (:func:`.dynamics.steady_spin_omega` with h = 0): the rods hold that axis on the sun,
    so the sun stays ~5 deg off +Y; holding +Y itself on the sun would take a body-fixed
    torque ``w x I w`` of ~2e-3 N m, more than the rods can give.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.errors import SimError
from ..core.kit.quat import Vec3

__all__ = [
    "ControlParams",
    "dump_torque_demand",
    "limit_wheel_torque",
    "rod_dipole",
    "rod_dipole_prioritised",
    "rod_torque_demand",
    "spin_rate_command",
    "spin_wheel_reference",
    "wheel_pitch_torque",
    "wheel_rate_torque",
    "wheel_speed_hold_torque",
]


@dataclass(frozen=True)
class ControlParams:
    """Gains and limits of the simulated ACS (all assumed: the flight values are not public).

    Attributes:
        pitch_bandwidth_rps: wheel pitch-loop natural frequency wp, rad/s.
        pitch_damping: pitch-loop damping ratio zeta.
        precession_gain_per_s: kp_L, 1/s (time constant of the sun-pointing precession).
        nutation_damping_gain_per_s: k_n, 1/s.
        momentum_dump_gain_per_s: k_d, 1/s.
        rod_rate_hold_gain_per_s: gain of the rods' pitch-rate hold when there is no wheel
            (``wheel_enabled`` false: failed 2007/229, seed 000 Appendix A), 1/s (ASSUMED
            1/100 s; with k_d = 1/600 s the roll/yaw by-products of the precession and
            nutation laws left the 1 rpm spin ~2.5 % slow).
        transition_nutation_damping_gain_per_s: k_n during SPIN_UP / SPIN_DOWN, 1/s
            (ASSUMED 1/30 s): the momentum exchange passes through ``h + (Iy - Iz) w_y
            ~ 0``, where the nutation rate (:meth:`SpacecraftParams.nutation_rate_rps`)
            goes to zero and the gyroscopic stiffness is lost; with the 1/300 s gain the
            sun angle of the 1996/239 spin-up reached 11 deg, with 1/30 s 2.4 deg.
        pitch_rod_torque_max_Nm: limit of the rods' pitch (y) torque demand, N m: the
            rods cannot make a pitch torque without a roll/yaw by-product (the component
            of the demand along B is lost), so a large pitch demand would tilt +Y.
        rod_pitch_gate: the pitch demand is scaled by max(0, 1 - gate b_y^2) (b = unit
            body field), i.e. used mainly when B is far from +Y, where it is efficient.
        max_slew_rate_rps: slew-rate limit of the target phase about +Y in the non-spin
            laws, rad/s (0.2 deg/s: "the speed of rotation was always fairly modest",
            seed 000 section 1).
        max_slew_accel_rps2: acceleration limit of that target phase, rad/s^2 (ASSUMED
            0.03 deg/s^2, half of what the wheel's torque limit gives the body,
            0.02 N m / Iy = 0.06 deg/s^2): the wheel follows the target's rate changes
            (a reversal of 0.4 deg/s takes ~13 s) through its acceleration feed-forward,
            without the PD overshoot of an instantaneous rate step.
        ram_margin_rad: extra margin beyond 90 deg from ram in the MORR_RAM target, rad
            (3 deg: the truth lags the target by ~2 deg, so it stays >= 90 deg).
        acquisition_engage_rad: in SUN_ACQUISITION the wheel switches from speed hold to
            the ORR phase loop once +Y is within this angle of the sun and the transverse
            rate below ``acquisition_engage_rate_rps`` (latched), rad.
        acquisition_engage_rate_rps: that transverse-rate limit, rad/s (ASSUMED 0.1
            deg/s: the nutation of PB705, 0.6 deg/s, damped).
        acquisition_wheel_gain_per_s: speed-hold gain g, 1/s.
        rod_pitch_weight: w_pitch of the torque projection (1 = plain cross-product law).
        rods_enabled / wheel_enabled: switch the actuators off (tests, fault scenarios).
    """

    pitch_bandwidth_rps: float = 0.05
    pitch_damping: float = 0.8
    precession_gain_per_s: float = 1.0 / 300.0
    nutation_damping_gain_per_s: float = 1.0 / 300.0
    momentum_dump_gain_per_s: float = 1.0 / 600.0
    rod_rate_hold_gain_per_s: float = 1.0 / 100.0
    transition_nutation_damping_gain_per_s: float = 1.0 / 30.0
    pitch_rod_torque_max_Nm: float = 1.2e-3
    rod_pitch_gate: float = 2.0
    max_slew_rate_rps: float = math.radians(0.2)
    max_slew_accel_rps2: float = math.radians(0.03)
    ram_margin_rad: float = math.radians(3.0)
    acquisition_engage_rad: float = math.radians(10.0)
    acquisition_engage_rate_rps: float = math.radians(0.1)
    acquisition_wheel_gain_per_s: float = 0.05
    rod_pitch_weight: float = 10.0
    rods_enabled: bool = True
    wheel_enabled: bool = True

    def __post_init__(self) -> None:
        for name in (
            "pitch_bandwidth_rps",
            "pitch_damping",
            "precession_gain_per_s",
            "nutation_damping_gain_per_s",
            "momentum_dump_gain_per_s",
            "rod_rate_hold_gain_per_s",
            "transition_nutation_damping_gain_per_s",
            "pitch_rod_torque_max_Nm",
            "rod_pitch_gate",
            "max_slew_rate_rps",
            "ram_margin_rad",
            "acquisition_engage_rad",
            "acquisition_engage_rate_rps",
            "acquisition_wheel_gain_per_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise SimError(f"ControlParams.{name}: must be finite and >= 0, got {value}")
        if not (math.isfinite(self.max_slew_accel_rps2) and self.max_slew_accel_rps2 > 0.0):
            raise SimError(
                f"ControlParams.max_slew_accel_rps2: must be finite and > 0, got {self.max_slew_accel_rps2}"
            )
        if not (math.isfinite(self.rod_pitch_weight) and self.rod_pitch_weight >= 1.0):
            raise SimError(
                f"ControlParams.rod_pitch_weight: must be finite and >= 1, got {self.rod_pitch_weight}"
            )
        if self.ram_margin_rad >= 0.5 * math.pi:
            raise SimError(f"ControlParams.ram_margin_rad: must be < pi/2, got {self.ram_margin_rad}")

    @property
    def pitch_kp(self) -> float:
        """kp = wp^2, 1/s^2."""
        return self.pitch_bandwidth_rps**2

    @property
    def pitch_kd(self) -> float:
        """kd = 2 zeta wp, 1/s."""
        return 2.0 * self.pitch_damping * self.pitch_bandwidth_rps


def wheel_pitch_torque(
    phase_error_rad: float,
    rate_error_rps: float,
    iy_kgm2: float,
    params: ControlParams,
    accel_cmd_rps2: float = 0.0,
) -> float:
    """Wheel motor torque (N m) of the PD pitch loop.

    ``phase_error_rad = wrap(phi_cmd - phi_body)``; ``rate_error_rps = w_y - w_cmd``;
    ``accel_cmd_rps2``: acceleration feed-forward ``dw_cmd/dt`` (the body gets ``-tau``,
    eq 5), so that a change of the target's rate (e.g. a reversal of the slew-limited
    target, 0.4 deg/s) is followed as fast as the wheel's torque limit allows instead of
    through the PD loop's overshoot (~20 % of the step with zeta = 0.8).
    """
    return iy_kgm2 * (params.pitch_kd * rate_error_rps - params.pitch_kp * phase_error_rad - accel_cmd_rps2)


def wheel_rate_torque(
    rate_error_rps: float, accel_cmd_rps2: float, iy_kgm2: float, params: ControlParams
) -> float:
    """Wheel motor torque (N m) of the spin-mode rate loop (eq 5: the body gets ``-tau``).

    ``tau = Iy (kd (w_y - w_cmd) - dw_cmd/dt)``: the feed-forward ``-Iy dw_cmd/dt`` makes the
    body follow a rate ramp without lag, the kd term (time constant 1/kd) corrects errors.
    """
    return iy_kgm2 * (params.pitch_kd * rate_error_rps - accel_cmd_rps2)


def spin_rate_command(
    elapsed_s: float, ramp_s: float, rate_start_rps: float, rate_end_rps: float
) -> tuple[float, float]:
    """Linear rate ramp ``(w_cmd rad/s, dw_cmd/dt rad/s^2)`` from ``rate_start`` at
    ``elapsed_s = 0`` to ``rate_end`` at ``elapsed_s = ramp_s``, constant afterwards."""
    if elapsed_s >= ramp_s:
        return rate_end_rps, 0.0
    slope = (rate_end_rps - rate_start_rps) / ramp_s
    return rate_start_rps + max(elapsed_s, 0.0) * slope, slope


def spin_wheel_reference(h_nom_Nms: float, iy_kgm2: float, rate_cmd_rps: float, rate_orr_rps: float) -> float:
    """Wheel momentum (N m s) the rods dump toward in the spin modes:
    ``h_nom - Iy (w_cmd - w_orr)``, i.e. the total pitch momentum of the non-spin modes."""
    return h_nom_Nms - iy_kgm2 * (rate_cmd_rps - rate_orr_rps)


def wheel_speed_hold_torque(
    speed_rps: float, speed_ref_rps: float, wheel_inertia_kgm2: float, params: ControlParams
) -> float:
    """Wheel motor torque (N m) holding the wheel at ``speed_ref_rps``."""
    return -params.acquisition_wheel_gain_per_s * wheel_inertia_kgm2 * (speed_rps - speed_ref_rps)


def limit_wheel_torque(
    torque_Nm: float, h_Nms: float, dt_s: float, *, torque_max_Nm: float, h_max_Nms: float
) -> float:
    """Clip a wheel torque to ``+-torque_max`` and so that ``|h + torque dt| <= h_max``."""
    t = max(-torque_max_Nm, min(torque_max_Nm, torque_Nm))
    hi = (h_max_Nms - h_Nms) / dt_s
    lo = (-h_max_Nms - h_Nms) / dt_s
    return max(min(t, max(hi, 0.0)), min(lo, 0.0))


def rod_torque_demand(
    sun_body: Vec3,
    omega_body_rps: Vec3,
    l_body_Nms: Vec3,
    ix_kgm2: float,
    iz_kgm2: float,
    params: ControlParams,
) -> Vec3:
    """Desired body torque (N m) of the primary rod laws: precession + nutation damping.

    ``sun_body`` is a unit body vector; ``l_body_Nms`` the total momentum ``I w + h``
    (eq 5) in body axes.  The precession term acts on the momentum direction, which does
    not nutate, so it does not feed the nutation; the damping term brings +Y onto it.
    """
    lx, ly, lz = l_body_Nms
    l_norm = math.sqrt(lx * lx + ly * ly + lz * lz)
    sx, sy, sz = sun_body
    if l_norm > 0.0:
        ux, uy, uz = lx / l_norm, ly / l_norm, lz / l_norm
    else:
        ux, uy, uz = 0.0, 1.0, 0.0
    c = sx * ux + sy * uy + sz * uz
    px, py, pz = sx - c * ux, sy - c * uy, sz - c * uz
    if c < 0.0:  # sun behind the momentum: full-rate precession
        n = math.sqrt(px * px + py * py + pz * pz)
        if n > 0.0:
            px, py, pz = px / n, py / n, pz / n
    kp = params.precession_gain_per_s * l_norm
    kn = params.nutation_damping_gain_per_s
    return (
        kp * px - kn * ix_kgm2 * omega_body_rps[0],
        kp * py,
        kp * pz - kn * iz_kgm2 * omega_body_rps[2],
    )


def dump_torque_demand(y_error_Nms: float, gain_per_s: float, torque_max_Nm: float = math.inf) -> Vec3:
    """Pitch torque (N m) ``-gain * error`` (clipped to +-torque_max) on a pitch-momentum
    error: wheel momentum dumping (error h - h_ref) or, in sun acquisition before the wheel
    engages, the rods' pitch-rate hold (error Iy (w_y - w_y0))."""
    return (0.0, max(-torque_max_Nm, min(torque_max_Nm, -gain_per_s * y_error_Nms)), 0.0)


def rod_dipole(
    torque_body_Nm: Vec3, b_body_T: Vec3, dipole_max_Am2: float, pitch_weight: float = 1.0
) -> Vec3:
    """Rod dipole (A m^2, body) for a desired torque: weighted projection onto the plane
    normal to B, cross-product law ``mu = (B x T')/|B|^2``, per-rod saturation."""
    bx, by, bz = b_body_T
    tx, ty, tz = torque_body_Nm
    b2 = bx * bx + by * by + bz * bz
    if b2 <= 0.0:
        return (0.0, 0.0, 0.0)
    wy = 1.0 / pitch_weight
    bw = bx * bx + wy * by * by + bz * bz
    lam = (bx * tx + by * ty + bz * tz) / bw
    tx, ty, tz = tx - lam * bx, ty - lam * wy * by, tz - lam * bz
    mx = (by * tz - bz * ty) / b2
    my = (bz * tx - bx * tz) / b2
    mz = (bx * ty - by * tx) / b2
    peak = max(abs(mx), abs(my), abs(mz))
    if peak > dipole_max_Am2:
        scale = dipole_max_Am2 / peak
        mx, my, mz = mx * scale, my * scale, mz * scale
    return (mx, my, mz)


def rod_dipole_prioritised(
    primary_Nm: Vec3,
    secondary_Nm: Vec3,
    b_body_T: Vec3,
    dipole_max_Am2: float,
    pitch_weight: float = 1.0,
    gate: float = 0.0,
) -> Vec3:
    """Dipole for ``primary`` (weighted projection, saturated as a whole) plus the largest
    fraction alpha in [0, 1] of the dipole for ``secondary`` (plain cross-product law: the
    smallest roll/yaw by-product), scaled by ``max(0, 1 - gate b_y^2)``, that keeps every
    rod within saturation."""
    m1 = rod_dipole(primary_Nm, b_body_T, dipole_max_Am2, pitch_weight)
    m2 = rod_dipole(secondary_Nm, b_body_T, math.inf, 1.0)
    b2 = b_body_T[0] ** 2 + b_body_T[1] ** 2 + b_body_T[2] ** 2
    if b2 > 0.0:
        g = max(0.0, 1.0 - gate * b_body_T[1] ** 2 / b2)
        m2 = (g * m2[0], g * m2[1], g * m2[2])
    alpha = 1.0
    for a, d in zip(m1, m2, strict=True):
        if d > 0.0:
            alpha = min(alpha, (dipole_max_Am2 - a) / d)
        elif d < 0.0:
            alpha = min(alpha, (-dipole_max_Am2 - a) / d)
    alpha = max(alpha, 0.0)
    return (m1[0] + alpha * m2[0], m1[1] + alpha * m2[1], m1[2] + alpha * m2[2])
