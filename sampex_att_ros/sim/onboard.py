"""The simulated spacecraft's own attitude knowledge, inside the control loop.

The flight ACS steered by its own attitude, not by the truth (seed 000 section 2, Figure
3): the sun sensor (FSS) and magnetometer (TAM) readings against the modelled sunline
and field, TRIAD with the sunline first, and coast mode (no update) when the modelled
sun-B angle is within 5 deg of co-alignment in sunlight or 40 deg in eclipse (section
4).  "The spacecraft's attitude did not freeze in coast mode - maneuvers under way when
coast mode was entered continued to be carried out, including spinning if in that state"
(section 4): in coast the ACS propagates its last attitude with its rate estimate, so
the true attitude drifts away from what the ACS believes, and outside coast it wanders
by the TRIAD error (FSS 0.5 deg digitisation, TAM errors, seed 002 section 4).

Per onboard sample (the 1 s grid on which :mod:`.engine` draws the sensors), in the
truth loop of :mod:`.true_motion`:

1. the FSS and TAM readings of the true attitude, from noise drawn beforehand with
   generators that are copies of the ones :func:`.engine.sample_attitude_sensors` then
   uses, so the readings are those of :mod:`.sensors` (``sample_fss``, ``sample_tam``,
   ``compensate_rods``; the same arithmetic, equal to rounding), which stay the one
   definition of the sensor models.  The TAM reading contains the field of the rods in
   force at the reading (the dipole commanded at the previous step) and is compensated
   with it (seed 000 App. B);
2. the ACS solution by the rules of :class:`sampex_att_ros.core.acs.processor.AcsProcessor`,
   applied with its own functions: the held sunline's age limit
   (:func:`~sampex_att_ros.core.acs.processor.sun_hold_limit_s`), the coast gate on the
   modelled sun-B angle (:func:`~sampex_att_ros.core.acs.processor.coast_gated`, both
   evaluated for the whole grid beforehand) and the TRIAD of the attitude kit
   (:func:`sampex_att_ros.core.kit.triad.triad`, the kernel of the processor's
   ``triad_q``), one sample per step: the processor itself takes chunks (one
   ``AcsProcessor.process`` call of one sample costs ~570 us, 49 s a day; a whole
   :meth:`OnboardAcs.update` here ~19 us).  test/test_onboard_loop.py checks that the
   attitude the controller used equals the core ACS output on the same readings;
3. the rate estimate (no gyros): a second-order tracking loop on the TRIAD solutions
   (ASSUMED: the flight rate estimator is not described in the seeds).  With the
   residual ``r`` = rotation vector from the tracker's propagated attitude to the TRIAD
   one (body), ``q_f <- q_f (x) exp(2 zeta wf dt r)``, ``w <- w + wf^2 dt r``
   (:class:`OnboardEstimatorParams`), between solutions propagated with the Euler
   equations (below), so a constant rate and the wheel's own torque are followed without
   lag, unlike a low-pass of differenced solutions, whose lag (~30 s for the needed
   smoothing) destabilised the 20 s pitch loop (measured).  After a coast the tracker
   restarts from the first solution, keeping its rate;
4. the estimate the control laws use: the TRIAD attitude when there is a solution, else
   the previous estimate propagated (eq 1 of seed 002) with the rate of the Euler
   equations (eqs 4-5): the ACS's momentum estimate, held in GEI except for its own rod
   torque, less the wheel momentum, through its inertia model; the body sunline from the
   FSS when it sees the sun, else the modelled sun rotated into the body by the
   estimate; the body field from the compensated TAM reading.

Eclipse (the ACS's own flag, from the PS-set model as the ACS gating uses it) switches
the torque rods off: "during eclipses when there is no magnetic control" (seed 002
section 7); :mod:`.true_motion` applies it.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from ..core.acs.config import AcsConfig
from ..core.acs.processor import coast_gated, sun_hold_limit_s
from ..core.arrays import BoolArray, FloatArray, IntArray
from ..core.errors import SimError
from ..core.kit.quat import (
    Quat,
    Vec3,
    body_rate_between,
    propagate_body_rate,
    rot_body_to_gei,
    rot_gei_to_body,
    unit,
)
from ..core.kit.triad import sun_b_angle_rad, triad
from ..core.streams.ps_interp import interpolate_ps
from ..core.streams.records import PsSets
from .dynamics import inverse_inertia_tuple, omega_from_momentum
from .sensors import FssParams, SensorConfig, TamParams

__all__ = ["OnboardAcs", "OnboardEstimatorParams", "OnboardInputs", "onboard_inputs"]

@dataclass(frozen=True)
class OnboardEstimatorParams:
    """Rate tracker of the simulated ACS (ASSUMED: not described in the seeds).

    rate_bandwidth_rps: natural frequency wf of the tracking loop, rad/s (0.05).  The
        prediction between solutions is the Euler propagation with the wheel momentum and
        the ACS's own rod torque, which already carries the wheel's torque and the
        nutation, so the loop only corrects what is not modelled; a low bandwidth keeps
        the rate noise of the ~0.2 deg TRIAD pitch noise small, and that rate error is
        what the attitude drifts by in coast.  Measured on the noon_midnight day (24 h):
        rate error rms about +Y 0.036 / 0.012 / 0.007 deg/s and true boresight within 90
        deg of ram 5.7 / 1.2 / 0.7 % of the time for wf = 0.2 / 0.05 / 0.02 rad/s; at
        0.02 rad/s the wheel-less 1 rpm spin (``reentry``) let the sun 8 deg off +Y.
    rate_damping: damping ratio zeta of the loop (0.7).
    inertia_error: fractional errors of the ACS's own inertia model on the diagonal, the
        products kept (ASSUMED +3 / -2 / +2.5 %: a pre-launch mass-properties estimate;
        the truth is :class:`.spacecraft.SpacecraftParams`), used by its Euler propagation.
    """

    rate_bandwidth_rps: float = field(
        default=0.05,
        metadata={"unit": "rad/s", "range": "(0, 1/dt)", "description": "rate tracker bandwidth"},
    )
    rate_damping: float = field(
        default=0.7, metadata={"unit": "1", "range": "(0, 2]", "description": "rate tracker damping ratio"}
    )
    inertia_error: tuple[float, float, float] = field(
        default=(0.03, -0.02, 0.025),
        metadata={
            "unit": "1",
            "range": "(-0.5, 0.5) each",
            "description": "fractional error of the ACS's inertia model on Ixx, Iyy, Izz (ASSUMED)",
        },
    )

    def __post_init__(self) -> None:
        for name in ("rate_bandwidth_rps", "rate_damping"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise SimError(f"OnboardEstimatorParams.{name}: must be finite and > 0, got {value}")
        err = self.inertia_error
        if len(err) != 3 or not all(math.isfinite(e) and abs(e) < 0.5 for e in err):
            raise SimError(
                f"OnboardEstimatorParams.inertia_error: expected 3 values in (-0.5, 0.5), got {err}"
            )

    def model_inertia(self, inertia_kgm2: FloatArray) -> FloatArray:
        """The ACS's inertia model (3, 3) kg m^2: the diagonal of ``inertia_kgm2`` scaled by
        ``1 + inertia_error``."""
        model = np.array(inertia_kgm2, dtype=np.float64)
        model[np.diag_indices(3)] *= 1.0 + np.asarray(self.inertia_error, dtype=np.float64)
        return model


@dataclass(frozen=True)
class OnboardInputs:
    """What the simulated ACS knows besides its sensors, on the truth grid (N steps).

    Attributes (rows of steps that are not onboard samples are unused):
        is_sample: (N,) the step is an onboard sensor sample.
        sun_model_gei: (N, 3) modelled sun (unit), from the PS sets (core ps_interp).
        b_model_gei_T: (N, 3) modelled field, T, GEI (the onboard model of the PS sets).
        model_valid: (N,) PS coverage at the sample.
        ps_eclipse: (N,) eclipse by the PS sets (the ACS gating's eclipse flag).
        gated: (N,) coast gate on the modelled sun-B angle (seed 000 section 4).
        fss_noise: (N, 2) standard normal draws of the FSS alpha and beta noise.
        tam_noise: (N, 3) standard normal draws of the TAM noise.
        fss / tam: the sensor parameters.  acs: the ACS configuration (sun hold limits).
        estimator: rate estimation parameters.
    """

    is_sample: BoolArray
    sun_model_gei: FloatArray
    b_model_gei_T: FloatArray
    model_valid: BoolArray
    ps_eclipse: BoolArray
    gated: BoolArray
    fss_noise: FloatArray
    tam_noise: FloatArray
    fss: FssParams
    tam: TamParams
    acs: AcsConfig
    estimator: OnboardEstimatorParams = OnboardEstimatorParams()


def onboard_inputs(
    n_grid: int,
    i_onboard: IntArray,
    t_onboard_s: FloatArray,
    ps_all: PsSets,
    *,
    sensors: SensorConfig,
    acs: AcsConfig,
    rng_fss: np.random.Generator,
    rng_tam: np.random.Generator,
    estimator: OnboardEstimatorParams | None = None,
) -> OnboardInputs:
    """:class:`OnboardInputs` for a grid of ``n_grid`` steps with onboard samples at grid
    indices ``i_onboard`` (M,) (times ``t_onboard_s``).

    The noise is drawn from COPIES of ``rng_fss`` / ``rng_tam`` in the order
    :func:`.sensors.sample_fss` (alpha (M,), then beta (M,)) and
    :func:`.sensors.sample_tam` ((M, 3)) draw it, so the generators themselves are left
    for those functions, which then give the same readings.  The model is the PS sets
    interpolated as :class:`sampex_att_ros.core.acs.stream.AcsStream` does.
    """
    m = int(i_onboard.shape[0])
    g_fss = copy.deepcopy(rng_fss)
    g_tam = copy.deepcopy(rng_tam)
    na = g_fss.standard_normal(m)
    nb = g_fss.standard_normal(m)
    nt = g_tam.standard_normal((m, 3))
    sun_m, b_m, ecl, valid = interpolate_ps(ps_all, t_onboard_s, max_gap_s=acs.ps_max_gap_s)
    gated = coast_gated(sun_b_angle_rad(sun_m, b_m), ecl, acs)

    def grid(values: FloatArray, width: int) -> FloatArray:
        out = np.full((n_grid, width), np.nan)
        out[i_onboard] = values.reshape(m, width)
        return out

    def flags(values: BoolArray) -> BoolArray:
        out = np.zeros(n_grid, dtype=bool)
        out[i_onboard] = values
        return out

    return OnboardInputs(
        is_sample=flags(np.ones(m, dtype=bool)),
        sun_model_gei=grid(sun_m, 3),
        b_model_gei_T=grid(b_m, 3),
        model_valid=flags(valid),
        ps_eclipse=flags(ecl),
        gated=flags(np.asarray(gated, dtype=bool) & valid),
        fss_noise=grid(np.stack([na, nb], axis=1), 2),
        tam_noise=grid(nt, 3),
        fss=sensors.fss,
        tam=sensors.tam,
        acs=acs,
        estimator=estimator if estimator is not None else OnboardEstimatorParams(),
    )


def _quantize(x: float, step: float) -> float:
    """As :func:`.sensors.quantize` (numpy's round-half-even, like Python's round)."""
    return x if step <= 0.0 else round(x / step) * step


class OnboardAcs:
    """The simulated ACS's attitude knowledge, stepped by :func:`.true_motion.simulate_truth`.

    ``inertia_kgm2`` is the spacecraft's inertia; the ACS propagates with its own model of
    it (:meth:`OnboardEstimatorParams.model_inertia`).  After :meth:`update` the
    attributes the control laws read are ``q`` (attitude
    estimate, (x, y, z, w)), ``w`` (body rate estimate, rad/s), ``sun_body`` (unit body
    sunline), ``b_body`` (body field, T), ``eclipse`` (the ACS's eclipse flag) and
    ``solution`` (TRIAD solved at this step; false = coast or no sample).
    """

    __slots__ = (
        "_ab", "_bm", "_cm", "_ecl", "_fss", "_gated", "_held", "_held_t", "_hold_s", "_in",
        "_inertia", "_inv_i", "_kq", "_kw", "_l_gei", "_nf", "_nt", "_qf", "_sample", "_sm", "_tam",
        "_track", "_valid",
        "b_body", "eclipse", "q", "solution", "sun_body", "sun_measured", "w",
    )  # fmt: skip

    def __init__(
        self, inputs: OnboardInputs, q0: Quat, w0: Vec3, *, inertia_kgm2: FloatArray, h0_Nms: float
    ) -> None:
        self._in = inputs
        inertia_kgm2 = inputs.estimator.model_inertia(inertia_kgm2)
        # plain Python lists: per-step numpy indexing costs more than the arithmetic
        self._sample: list[bool] = inputs.is_sample.tolist()
        self._valid: list[bool] = inputs.model_valid.tolist()
        self._ecl: list[bool] = inputs.ps_eclipse.tolist()
        self._gated: list[bool] = inputs.gated.tolist()
        self._hold_s: list[float] = sun_hold_limit_s(inputs.ps_eclipse, inputs.acs).tolist()
        self._sm: list[list[float]] = inputs.sun_model_gei.tolist()
        self._bm: list[list[float]] = inputs.b_model_gei_T.tolist()
        self._nf: list[list[float]] = inputs.fss_noise.tolist()
        self._nt: list[list[float]] = inputs.tam_noise.tolist()
        self._inertia = tuple(float(v) for v in np.asarray(inertia_kgm2, dtype=np.float64).ravel())
        self._inv_i = inverse_inertia_tuple(inertia_kgm2)
        self._l_gei: Vec3 = rot_body_to_gei(q0, self._momentum_body(w0, h0_Nms))
        tam = inputs.tam
        self._cm = tuple(float(v) for v in tam.calibration_matrix().ravel())
        self._ab = tuple(float(v) for v in tam.coupling().ravel())
        self._fss = inputs.fss
        self._tam = tam
        est = inputs.estimator
        self._kq = 2.0 * est.rate_damping * est.rate_bandwidth_rps
        self._kw = est.rate_bandwidth_rps**2
        self._held: Vec3 | None = None
        self._held_t = -math.inf
        self._qf: Quat = q0  # the tracker's attitude
        self._track = True  # the tracker follows the solutions (false after a coast)
        self.q: Quat = q0
        self.w: Vec3 = w0
        self.sun_body: Vec3 = rot_gei_to_body(q0, (0.0, 1.0, 0.0))
        self.b_body: Vec3 = (0.0, 0.0, 0.0)
        self.eclipse = False
        self.solution = False
        self.sun_measured = False

    def _momentum_body(self, w: Vec3, h: float) -> Vec3:
        """``I w + h y`` (seed 002 eq 5), N m s, body."""
        i = self._inertia
        return (
            i[0] * w[0] + i[1] * w[1] + i[2] * w[2],
            i[3] * w[0] + i[4] * w[1] + i[5] * w[2] + h,
            i[6] * w[0] + i[7] * w[1] + i[8] * w[2],
        )

    def _read_fss(self, k: int, s_true: Vec3, illumination: float) -> Vec3 | None:
        p = self._fss
        sigma = math.radians(p.noise_deg)
        step = math.radians(p.quantum_deg)
        na, nb = self._nf[k]
        alpha = _quantize(math.atan2(s_true[0], s_true[1]) + sigma * na, step)
        beta = _quantize(math.atan2(s_true[2], s_true[1]) + sigma * nb, step)
        fov = math.radians(p.fov_half_deg)
        if not (illumination >= p.illumination_threshold and s_true[1] > 0.0
                and abs(alpha) <= fov and abs(beta) <= fov):
            return None
        return unit((math.tan(alpha), 1.0, math.tan(beta)))

    def _read_tam(self, k: int, b_true: Vec3, dipole: Vec3) -> Vec3:
        c, a, p = self._cm, self._ab, self._tam
        noise = self._nt[k]
        out = []
        for i in range(3):
            raw = (
                c[3 * i] * b_true[0] + c[3 * i + 1] * b_true[1] + c[3 * i + 2] * b_true[2]
                + p.bias_T[i]
                + a[3 * i] * dipole[0] + a[3 * i + 1] * dipole[1] + a[3 * i + 2] * dipole[2]
                + p.noise_T * noise[i]
            )
            known = (1.0 - p.rod_compensation_residual) * (
                a[3 * i] * dipole[0] + a[3 * i + 1] * dipole[1] + a[3 * i + 2] * dipole[2]
            )
            out.append(_quantize(raw, p.quantum_T) - known)
        return (out[0], out[1], out[2])

    def update(
        self, k: int, t_s: float, dt_s: float, q_true: Quat, sun_gei: Vec3, b_gei_T: Vec3,
        illumination: float, dipole_body_Am2: Vec3, h_Nms: float, torque_body_Nm: Vec3,
    ) -> None:
        """Advance to grid step ``k`` (time ``t_s``, ``dt_s`` after the previous step).

        ``q_true``, ``sun_gei``, ``b_gei_T`` and ``illumination`` are the truth the
        sensors see; ``dipole_body_Am2`` the rod dipole in force at the reading;
        ``h_Nms`` the wheel momentum now (the wheel knows its speed); ``torque_body_Nm``
        the rod torque the ACS applied over the last step by its own reckoning
        (``mu x b`` with its field reading).  Between solutions the estimate is
        propagated with the Euler equations (seed 002 eqs 1, 4, 5): the momentum held in
        GEI except for that torque, the rate ``I^-1 (A L - h y)``, so the wheel's own
        torque, which moves momentum between wheel and body, is accounted for.
        """
        self.solution = False
        self.sun_measured = False
        if k > 0:
            tx, ty, tz = rot_body_to_gei(self._qf, torque_body_Nm)
            lg = self._l_gei
            self._l_gei = (lg[0] + tx * dt_s, lg[1] + ty * dt_s, lg[2] + tz * dt_s)
            w_old = self.w
            self._qf = propagate_body_rate(self._qf, w_old, dt_s)
            self.q = propagate_body_rate(self.q, w_old, dt_s)
            self.w = omega_from_momentum(self._qf, self._l_gei, h_Nms, self._inv_i)
        if not self._sample[k]:
            return
        s_true = rot_gei_to_body(q_true, sun_gei)
        b_true = rot_gei_to_body(q_true, b_gei_T)
        sun = self._read_fss(k, s_true, illumination)
        self.b_body = self._read_tam(k, b_true, dipole_body_Am2)
        self.eclipse = self._ecl[k]
        if sun is not None:
            self._held, self._held_t = sun, t_s
            self.sun_measured = True
            sun_use: Vec3 | None = sun
        else:
            sun_use = self._held if t_s - self._held_t <= self._hold_s[k] else None
        q_sol: Quat | None = None
        valid = self._valid[k]
        if valid and sun_use is not None and not self._gated[k]:
            sm = self._sm[k]
            bm = self._bm[k]
            q_sol = triad(sun_use, self.b_body, (sm[0], sm[1], sm[2]), (bm[0], bm[1], bm[2]))
        if q_sol is None:
            self._track = False
        else:
            if self._track:
                r = body_rate_between(self._qf, q_sol, 1.0)  # rotation vector, rad
                self._qf = propagate_body_rate(self._qf, r, min(1.0, self._kq * dt_s))
                g = self._kw * dt_s
                w = self.w
                self.w = (w[0] + g * r[0], w[1] + g * r[1], w[2] + g * r[2])
            else:
                self._qf = q_sol
                self._track = True
            self._l_gei = rot_body_to_gei(self._qf, self._momentum_body(self.w, h_Nms))
            self.q = q_sol
            self.solution = True
        if sun is not None:
            self.sun_body = sun
        elif valid:
            sm = self._sm[k]
            self.sun_body = rot_gei_to_body(self.q, (sm[0], sm[1], sm[2]))
