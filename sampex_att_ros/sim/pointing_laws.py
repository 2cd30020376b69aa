"""Pointing laws of SAMPEX (seed 000 section 1; seed 002 section 2): target attitudes.

Every law puts body +Y (solar-panel normal, FSS boresight) on the sun and chooses one
angle, the *phase* ``phi`` of the boresight (+Z) about the sunline.  In the plane normal to
the sun ``s`` the phase is measured in the basis

    e1 = unit projection of GEI +Z (north) onto the plane,   e2 = s x e1,

so the boresight is ``z = cos(phi) e1 + sin(phi) e2`` and increasing ``phi`` is a positive
rotation about +Y (e1 is always defined: the sun stays within 23.5 deg of the equator).

Laws (all arrays are (N, 3) GEI stacks on one time grid; angles rad):

* ORR (seed 000 section 1, Figure 2): one inertial turn per orbit about the sunline, "the
  sensors are aimed upward when the spacecraft passes above one polar region and then,
  after half a rotation of the spacecraft (in an inertial frame) and half an orbit, aimed
  upward above the other polar region".  The phase is referenced to the zenith: at the
  northernmost point of the orbit (argument of latitude u = pi/2) the boresight is the
  projection of the local zenith there onto the plane normal to the sun, and it turns
  uniformly at the orbit rate from it, ``phi = phi_zen(u = pi/2) + sgn(n . s) (u - pi/2)``
  (``n`` the orbit normal), so half an orbit later it is the projection of the zenith at
  the southernmost point (the opposite of the northern one).  For a dawn-dusk orbit this is
  the projection of the local zenith at every point; for any other orbit it is its
  uniform-rate version (the literal projection is singular when the zenith passes through
  the sunline in noon-midnight orbits).  The sense flips with the sign of ``n . s``
  ("opposite sense of revolution about the sunline", seed 000 s. 1).
* Ram constraint (seed 000 section 1): "programmed into the spacecraft's Attitude Control
  Subsystem (ACS) before launch, requiring that the boresight vector ... always be pointed
  at least 90 deg away from the ram direction"; "the requirement for ram avoidance was
  dropped late in the year" 1996.  It applies to ORR and MORR_RAM while it is in force
  (:func:`ram_constraint_in_force`, :data:`RAM_CONSTRAINT_DROPPED_T_S`): the preferred
  phase is followed only through admissible phases, which makes the turns and reversals of
  the slew-limited target where the admissible half circle moves.
* MORR (seed 000 section 1, Markley et al. 1995): where ``|B| < 0.3 G`` the boresight is
  perpendicular to B (``z = +-(s x B)/|s x B|``, the sign kept continuous along each
  low-field pass, starting from the side nearest the previous boresight); elsewhere along
  ``sign(B . r) B`` projected onto the plane normal to the sun: B points down in the
  north (B . r < 0), so the boresight is antiparallel to B there and parallel to it in
  the south, i.e. "generally upward".
* MORR_RAM: as MORR, then the boresight must be >= 90 deg from the velocity; an
  inadmissible preferred phase is replaced by the nearest admissible one (exact).
* SPIN / SPIN_UP / SPIN_DOWN: +Y on the sun, the phase integrates a rate: 1 rpm
  (0.1053 rad/s, seed 000 section 6) or a linear ramp between the ORR rate and it.

A sequential slew-rate limiter (:func:`limit_phase_step`) turns a preferred phase into a
target the wheel can follow; with ram avoidance it moves only through admissible phases.
The admissible half circle turns with the ram phase, fast (~0.9 deg/s on a near
noon-midnight orbit, ~orbit rate / sin(beta)) where the velocity passes near the sunline;
a myopic limiter is then dragged along by the moving edge and breaks the slew limit.
:func:`ram_viable_arcs` is a backward (look-ahead) pass over the known ram-phase sequence:
the arc ``V_k`` of phases at sample k from which every later admissible arc can still be
reached at the slew limit, ``V_k = A_k n dilate(V_k+1, max_step)``; the limiter keeps the
target in ``V_k``, so it moves to the leading edge of the arc before the turn and never
exceeds the limit.  (Across a turn of ~180 deg the leading edge at the start is the
trailing edge at the end, so a target parked there needs almost no motion.)
"""

from __future__ import annotations

import enum
import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..core.arrays import FloatArray
from ..core.astro.frames import as_vector_stack, normalize, q_from_attitude_matrix
from ..core.errors import SimError

__all__ = [
    "LOW_FIELD_T",
    "RAM_CONSTRAINT_DROPPED_T_S",
    "SPIN_RATE_RPS",
    "VIABLE_RATE_FRACTION",
    "PhaseSlewLimiter",
    "PointingMode",
    "apply_ram_avoidance",
    "attitude_from_phase",
    "body_axis_gei",
    "body_phase",
    "boresight_angle_to_rad",
    "limit_phase_step",
    "morr_preferred_phase",
    "orr_phase",
    "phase_of",
    "ram_constraint_in_force",
    "ram_phase",
    "ram_viable_arcs",
    "sun_angle_rad",
    "sun_plane_basis",
    "wrap_pi",
]


VIABLE_RATE_FRACTION = 0.9
"""Fraction of the slew-rate limit the look-ahead arcs of MORR_RAM assume (ASSUMED): the
acceleration-limited target then has 10 % of the rate in reserve to catch up with an arc
edge that starts to move."""

SPIN_RATE_RPS = 0.1053
"""Spin-mode rate about +Y, rad/s (~1 rpm; seed 000 section 6)."""

LOW_FIELD_T = 3.0e-5
"""MORR field-magnitude threshold, 0.3 G (seed 000 section 1)."""

RAM_CONSTRAINT_DROPPED_T_S = 849398400.0
"""UTC s of 1996-12-01 00:00: the ram constraint is in force before it.  Seed 000 section 1
says only "dropped late in the year" (1996); the date is ASSUMED."""


def ram_constraint_in_force(t_s: float) -> bool:
    """True while the pre-launch ram constraint was programmed (before late 1996)."""
    return t_s < RAM_CONSTRAINT_DROPPED_T_S


class PointingMode(enum.IntEnum):
    """Pointing law in force; values equal sampex_att_msgs/TruthState MODE_*."""

    SUN_ACQUISITION = 0
    ORR = 1
    MORR_RAM = 2
    MORR_NORAM = 3
    SPIN = 4
    SPIN_UP = 5
    SPIN_DOWN = 6


def wrap_pi(a: ArrayLike) -> FloatArray:
    """Angles wrapped to [-pi, pi)."""
    return np.asarray((np.asarray(a, dtype=np.float64) + np.pi) % (2.0 * np.pi) - np.pi)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def sun_plane_basis(sun_gei: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Basis (e1, e2) of the plane normal to the sun, each (N, 3) GEI unit."""
    s = normalize(sun_gei, name="sun_gei")
    north = np.array([0.0, 0.0, 1.0])
    e1 = normalize(north - s[:, 2:3] * s, name="e1")
    return e1, np.cross(s, e1)


def phase_of(vec_gei: ArrayLike, sun_gei: ArrayLike) -> FloatArray:
    """Phase (rad) about the sunline of the projection of GEI vectors (N, 3)."""
    v = as_vector_stack(vec_gei, name="vec_gei")
    e1, e2 = sun_plane_basis(sun_gei)
    return np.asarray(np.arctan2(np.sum(v * e2, axis=1), np.sum(v * e1, axis=1)), dtype=np.float64)


def attitude_from_phase(sun_gei: ArrayLike, phi_rad: ArrayLike) -> FloatArray:
    """Target ``q_gei_body`` (N, 4): +Y on the sun, boresight +Z at phase ``phi``."""
    s = normalize(sun_gei, name="sun_gei")
    phi = np.broadcast_to(np.asarray(phi_rad, dtype=np.float64), (s.shape[0],))
    e1, e2 = sun_plane_basis(s)
    z = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    x = np.cross(s, z)
    a = np.stack([x, s, z], axis=1)  # rows: body axes in GEI = A (v_body = A v_gei)
    return q_from_attitude_matrix(a)


def body_axis_gei(q_gei_body: ArrayLike, axis: int) -> FloatArray:
    """Body axis ``axis`` (0=X, 1=Y, 2=Z) expressed in GEI, (N, 3)."""
    q = as_vector_stack(q_gei_body, name="q_gei_body", width=4)
    unit = np.zeros(3)
    unit[axis] = 1.0
    return np.asarray(Rotation.from_quat(q).apply(unit), dtype=np.float64).reshape(-1, 3)


def body_phase(q_gei_body: ArrayLike, sun_gei: ArrayLike) -> FloatArray:
    """Phase (rad) of the body boresight (+Z) about the sunline."""
    return phase_of(body_axis_gei(q_gei_body, 2), sun_gei)


def sun_angle_rad(q_gei_body: ArrayLike, sun_gei: ArrayLike) -> FloatArray:
    """Angle (rad) between body +Y and the sun (the FSS off-boresight angle)."""
    y = body_axis_gei(q_gei_body, 1)
    s = normalize(sun_gei, name="sun_gei")
    return np.asarray(np.arccos(np.clip(np.sum(y * s, axis=1), -1.0, 1.0)), dtype=np.float64)


def boresight_angle_to_rad(q_gei_body: ArrayLike, vec_gei: ArrayLike) -> FloatArray:
    """Angle (rad) between the boresight (+Z) and GEI vectors, e.g. velocity (ram) or B."""
    z = body_axis_gei(q_gei_body, 2)
    v = normalize(vec_gei, name="vec_gei")
    return np.asarray(np.arccos(np.clip(np.sum(z * v, axis=1), -1.0, 1.0)), dtype=np.float64)


def orr_phase(r_gei_m: ArrayLike, v_gei_mps: ArrayLike, sun_gei: ArrayLike) -> FloatArray:
    """ORR phase (rad, wrapped) referenced to the zenith (seed 000 Figure 2).

    ``phi = phi_zen + sgn(n . s) (u - pi/2)``: ``u`` the argument of latitude, ``n`` the
    orbit normal, ``phi_zen`` the phase of the zenith at the northernmost point of the
    orbit (the unit vector ``n x node``) projected onto the plane normal to the sun.
    """
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    v = as_vector_stack(v_gei_mps, name="v_gei_mps")
    s = normalize(sun_gei, name="sun_gei")
    if not (r.shape == v.shape == s.shape):
        raise SimError(f"orr_phase: shapes differ, r {r.shape}, v {v.shape}, sun {s.shape}")
    n = normalize(np.cross(r, v), name="orbit normal")
    node = normalize(np.cross(np.array([0.0, 0.0, 1.0]), n), name="ascending node")
    north = np.cross(n, node)  # zenith at the northernmost point (u = pi/2)
    rhat = normalize(r, name="r_gei_m")
    u = np.arctan2(np.sum(rhat * north, axis=1), np.sum(rhat * node, axis=1))
    sense = np.where(np.sum(n * s, axis=1) >= 0.0, 1.0, -1.0)
    return wrap_pi(phase_of(north, s) + sense * (u - 0.5 * np.pi))


def ram_phase(v_gei_mps: ArrayLike, sun_gei: ArrayLike) -> FloatArray:
    """Phase (rad) of the velocity's projection: the forbidden-arc centre of MORR_RAM."""
    return phase_of(v_gei_mps, sun_gei)


def apply_ram_avoidance(phi_rad: ArrayLike, phi_ram_rad: ArrayLike, *, margin_rad: float = 0.0) -> FloatArray:
    """Nearest phases with the boresight >= 90 deg (+ margin) from the ram direction.

    The admissible phases form the half circle ``|wrap(phi - phi_ram - pi)| <= pi/2 -
    margin``; inadmissible phases are moved to its nearer end.
    """
    phi = np.asarray(phi_rad, dtype=np.float64)
    centre = np.asarray(phi_ram_rad, dtype=np.float64) + np.pi
    half = 0.5 * np.pi - margin_rad
    a = np.clip(wrap_pi(phi - centre), -half, half)
    return wrap_pi(centre + a)


def morr_preferred_phase(
    r_gei_m: ArrayLike,
    sun_gei: ArrayLike,
    b_gei_T: ArrayLike,
    *,
    phi_start_rad: float,
    low_field_T: float = LOW_FIELD_T,
) -> FloatArray:
    """MORR preferred phase (rad, wrapped) before ram avoidance and slew limits.

    ``phi_start_rad`` is the phase before the first sample (it picks the side of the
    perpendicular-to-B line when the grid starts in a low-field region).
    """
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    s = normalize(sun_gei, name="sun_gei")
    b = as_vector_stack(b_gei_T, name="b_gei_T")
    if not (r.shape == b.shape == s.shape):
        raise SimError(f"morr_preferred_phase: shapes differ, r {r.shape}, b {b.shape}, sun {s.shape}")
    # Upward along the field line: B points down (B . r < 0) in the north, so there the
    # boresight goes along -B (antiparallel), in the south along +B (parallel); seed 000
    # section 1: "parallel or antiparallel depending on the hemisphere (south or north)
    # so that the look direction was generally upward".
    up = np.sign(np.sum(b * r, axis=1))
    up[up == 0.0] = 1.0
    phi = phase_of(up[:, None] * b, s)
    low = np.linalg.norm(b, axis=1) < low_field_T
    if np.any(low):
        line = phase_of(np.cross(s, b), s)
        edges = np.diff(np.concatenate([[0], low.astype(np.int8), [0]]))
        starts = np.flatnonzero(edges == 1)
        stops = np.flatnonzero(edges == -1)
        for i0, i1 in zip(starts, stops, strict=True):
            cont = 0.5 * np.unwrap(2.0 * line[i0:i1])
            before = phi_start_rad if i0 == 0 else float(phi[i0 - 1])
            k = np.round((before - cont[0]) / np.pi)
            phi[i0:i1] = cont + k * np.pi
    return wrap_pi(phi)


def ram_viable_arcs(
    phi_ram_rad: ArrayLike, *, max_step_rad: float, margin_rad: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Look-ahead of the ram-avoiding slew limiter: viable arcs ``(lo, hi)``, each (N,) rad.

    ``phi_ram_rad``: (N,) ram phase on consecutive samples of one segment;
    ``max_step_rad``: largest target step per sample.  The admissible arc at sample k is
    ``A_k = {c_k + a : |a| <= pi/2 - margin}``, ``c_k = phi_ram_k + pi``; the returned
    ``[lo_k, hi_k]`` (offsets ``a`` from ``c_k``) is the arc ``V_k`` of ``A_k`` from which
    the later arcs can all be followed at ``max_step_rad`` per sample: ``V_last = A_last``,
    ``V_k = A_k n dilate(V_k+1, max_step)`` (an intersection of two arcs whose widths add
    up to less than 2 pi, so one arc).  Where no phase of ``A_k`` can reach ``V_k+1`` the
    arc shrinks to the edge of ``A_k`` nearest to it (the target then breaks the ram
    constraint, never the slew limit).
    """
    ram = np.asarray(phi_ram_rad, dtype=np.float64)
    if ram.ndim != 1 or not np.all(np.isfinite(ram)):
        raise SimError(f"ram_viable_arcs: phi_ram_rad must be a finite (N,) array, got shape {ram.shape}")
    if not (math.isfinite(max_step_rad) and max_step_rad >= 0.0):
        raise SimError(f"ram_viable_arcs: max_step_rad must be finite and >= 0, got {max_step_rad}")
    half = 0.5 * math.pi - margin_rad
    n = ram.shape[0]
    d = wrap_pi(np.diff(ram)).tolist()  # centre motion c_k+1 - c_k
    lo = np.empty(n)
    hi = np.empty(n)
    a, b = -half, half
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            a, b = a + d[k] - max_step_rad, b + d[k] + max_step_rad
            if a > half:
                a = b = half
            elif b < -half:
                a = b = -half
            else:
                a, b = max(a, -half), min(b, half)
        lo[k] = a
        hi[k] = b
    return lo, hi


def limit_phase_step(
    phi_prev: float,
    phi_target: float,
    max_step: float,
    phi_ram: float | None = None,
    margin_rad: float = 0.0,
    viable: tuple[float, float] | None = None,
) -> float:
    """One step of the pure slew-rate limiter (no acceleration limit): move ``phi_prev``
    toward ``phi_target`` by at most ``max_step`` rad; with ``phi_ram`` toward the target
    clamped onto the admissible arc (or onto the ``viable`` arc ``(lo, hi)`` of
    :func:`ram_viable_arcs`, offsets from ``phi_ram + pi``), through admissible phases.
    The step never exceeds ``max_step``, even when ``phi_prev`` is outside the arc (it then
    moves toward it at the limit).  Returns a phase continuous with ``phi_prev``.
    """
    lim = PhaseSlewLimiter(max_step=max_step, margin_rad=margin_rad)
    lim.reset(phi_prev)
    return lim.step(phi_target, phi_ram, viable)


class PhaseSlewLimiter:
    """Sequential target-phase generator with a rate and an acceleration limit (per step).

    State: the last target phase ``phi`` (continuous, not wrapped), its last step and the
    last goal.  Each :meth:`step` takes the preferred phase (and, for MORR_RAM, the ram
    phase and the viable arc of :func:`ram_viable_arcs`), forms the goal (the preferred
    phase clamped onto the arc, reached through admissible phases) and moves toward it:
    with the goal's own step ``u`` and the distance ``d`` left after following it, the
    step is ``u + sgn(d) min(|d|, A (sqrt(1/4 + 2 |d| / A) - 1/2))`` (the largest step
    after which steps decreasing by ``A`` still stop within ``d``: the discrete form of
    braking at ``sqrt(2 A d)``, so the target arrives without overshoot), then changed by
    at most ``A = max_step_change`` from the last step and clipped to ``+-max_step``.
    With ``A = inf`` this is the plain rate limiter.  ``max_step`` = rate limit x dt,
    ``max_step_change`` = acceleration limit x dt^2.
    """

    __slots__ = ("_goal", "_step", "margin_rad", "max_step", "max_step_change", "phi")

    def __init__(
        self, *, max_step: float, max_step_change: float = math.inf, margin_rad: float = 0.0
    ) -> None:
        if not (math.isfinite(max_step) and max_step >= 0.0):
            raise SimError(f"PhaseSlewLimiter.max_step: must be finite and >= 0, got {max_step}")
        if not max_step_change > 0.0:
            raise SimError(f"PhaseSlewLimiter.max_step_change: must be > 0, got {max_step_change}")
        self.max_step = max_step
        self.max_step_change = max_step_change
        self.margin_rad = margin_rad
        self.phi = 0.0
        self._step = 0.0
        self._goal: float | None = None

    def reset(self, phi: float, step: float = 0.0) -> None:
        """Restart from target phase ``phi`` (rad) moving by ``step`` rad per step."""
        self.phi = phi
        self._step = max(-self.max_step, min(self.max_step, step))
        self._goal = None

    def step(
        self, phi_target: float, phi_ram: float | None = None, viable: tuple[float, float] | None = None
    ) -> float:
        """Advance one step toward ``phi_target``; returns the new target phase (rad)."""
        m = self.max_step
        a_lim = self.max_step_change
        if phi_ram is None:
            goal = phi_target
            e = _wrap(phi_target - self.phi)
        else:
            centre = phi_ram + math.pi
            half = 0.5 * math.pi - self.margin_rad
            lo, hi = (-half, half) if viable is None else viable
            g = max(lo, min(hi, _wrap(phi_target - centre)))
            goal = centre + g
            e = g - _wrap(self.phi - centre)
        u = 0.0 if self._goal is None else max(-m, min(m, _wrap(goal - self._goal)))
        self._goal = goal
        d = e - u
        if math.isinf(a_lim):
            s = e
        else:
            brake = a_lim * (math.sqrt(0.25 + 2.0 * abs(d) / a_lim) - 0.5)
            s = u + math.copysign(min(abs(d), brake), d)
            s = max(self._step - a_lim, min(self._step + a_lim, s))
        s = max(-m, min(m, s))
        self._step = s
        self.phi += s
        return self.phi

