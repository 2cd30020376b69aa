"""Mode schedule helpers of the truth simulator: transition labels and default starts.

* Labels (seed 000 Appendix A, Table A1 "full spin reached" / "spin-down complete"): a
  scheduled SPIN segment is reported as SPIN_UP until ``|w_y / w_spin - 1| <``
  :data:`TRANSITION_TOLERANCE`; a non-spin segment after a spin-type one as SPIN_DOWN
  until ``|w_y - w_orr|`` is below that fraction of the spin rate.
* PB705-like tumbling start of sun acquisition (seed 002 section 5), the steady-spin start
  and the phase of the first law's target.
* The look-ahead arcs of the ram-avoiding slew limiter, per MORR_RAM segment.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from ..core.arrays import FloatArray
from ..core.errors import ScenarioError
from .dynamics import steady_spin_omega
from .pointing_laws import VIABLE_RATE_FRACTION, PointingMode, apply_ram_avoidance, ram_viable_arcs

__all__ = [
    "NON_SPIN_MODES",
    "PB705_MOMENTUM_SUN_ANGLE_RAD",
    "PB705_OMEGA_T_RPS",
    "PB705_OMEGA_Y_RPS",
    "RAMP_MODES",
    "SPIN_MODES",
    "TRANSITION_TOLERANCE",
    "initial_phase",
    "pb705_state",
    "ram_arcs_by_segment",
    "segment_index",
    "steady_spin_start",
    "transition_done",
    "transition_label",
]

PB705_OMEGA_Y_RPS = math.radians(0.3)
PB705_OMEGA_T_RPS = math.radians(0.6)
PB705_MOMENTUM_SUN_ANGLE_RAD = math.radians(15.0)
"""Angle between the total angular momentum and the sun at the start of the PB705-like
acquisition (ASSUMED: the paper gives rates, not angles).  Seed 002 section 5 used the FSS
and the TAM from t = 0, so the sun is in the FSS field of view from the start: +Y cones
about the momentum at ``atan(I_t w_t / L_y)`` ~ 10 deg (0.6 deg/s transverse rate), so
it stays 5-25 deg from the sun, inside the +-32 deg (ASSUMED) field of view."""


def pb705_state(
    sun0: FloatArray, rng: np.random.Generator, inertia: ArrayLike, wheel_momentum_Nms: float
) -> tuple[FloatArray, FloatArray]:
    """PB705-like tumbling start (seed 002 section 5): w = (0.6 cos p, 0.3, 0.6 sin p)
    deg/s with a random phase p, the total momentum ``I w + h y`` (eq 5) at
    :data:`PB705_MOMENTUM_SUN_ANGLE_RAD` from the sun in a random direction, a random
    rotation about it.  Returns ``(q_gei_body (4,), w_body (3,) rad/s)``."""
    s = sun0 / np.linalg.norm(sun0)
    p = rng.uniform(0.0, 2.0 * math.pi)
    w0 = np.array([PB705_OMEGA_T_RPS * math.cos(p), PB705_OMEGA_Y_RPS, PB705_OMEGA_T_RPS * math.sin(p)])
    l_body = np.asarray(inertia, dtype=np.float64) @ w0 + np.array([0.0, wheel_momentum_Nms, 0.0])
    perp = np.cross(s, rng.normal(size=3))
    perp /= np.linalg.norm(perp)
    ang = PB705_MOMENTUM_SUN_ANGLE_RAD
    l_gei = math.cos(ang) * s + math.sin(ang) * perp
    align = Rotation.align_vectors([l_gei], [l_body / np.linalg.norm(l_body)])[0]
    roll = Rotation.from_rotvec(rng.uniform(0.0, 2.0 * math.pi) * l_gei)
    q0 = (roll * align).as_quat()
    return np.asarray(q0, dtype=np.float64), w0


SPIN_MODES = (PointingMode.SPIN, PointingMode.SPIN_UP, PointingMode.SPIN_DOWN)
RAMP_MODES = (PointingMode.SPIN_UP, PointingMode.SPIN_DOWN)
NON_SPIN_MODES = (PointingMode.ORR, PointingMode.MORR_RAM, PointingMode.MORR_NORAM)
TRANSITION_TOLERANCE = 0.01
"""A spin-up is achieved when ``|w_y / w_spin - 1| <`` this, a spin-down when
``|w_y - w_orr| <`` this times the full spin rate (1 %, seed 000 Table A1 columns 2, 4)."""


def transition_label(mode: PointingMode, prev: PointingMode | None) -> tuple[PointingMode, bool]:
    """Label of a new segment until its rate is achieved: a SPIN segment is SPIN_UP until
    at full spin; a non-spin segment after a spin-type one is SPIN_DOWN until at the
    non-spin rate.  Returns ``(label, pending)``."""
    if mode == PointingMode.SPIN and prev is not None:
        return PointingMode.SPIN_UP, True
    if mode in NON_SPIN_MODES and prev in SPIN_MODES:
        return PointingMode.SPIN_DOWN, True
    return mode, False


def transition_done(mode: PointingMode, wy: float, spin_rate: float, w_orr: float, spin_ref: float) -> bool:
    if mode == PointingMode.SPIN:
        return abs(wy / spin_rate - 1.0) < TRANSITION_TOLERANCE
    return abs(wy - w_orr) < TRANSITION_TOLERANCE * abs(spin_ref)


def initial_phase(
    mode: PointingMode, phi_orr: float, phi_morr: float, phi_ram: float, margin: float, ram: bool
) -> float:
    """Phase of the first law's target at the start (rad); ``ram``: the ram constraint
    applies to the segment (nearest admissible phase)."""
    phi = phi_morr if mode in (PointingMode.MORR_NORAM, PointingMode.MORR_RAM) else phi_orr
    if ram:
        return float(apply_ram_avoidance(phi, phi_ram, margin_rad=margin))
    return phi


def steady_spin_start(
    q_phase: FloatArray, inertia: ArrayLike, wheel_momentum_Nms: float, rate_rps: float
) -> tuple[FloatArray, FloatArray]:
    """Default start of a SPIN / SPIN_DOWN segment: the steady spin
    (:func:`.dynamics.steady_spin_omega`) with the wheel momentum actually on board, its
    axis (rate and momentum) on the sun; ``q_phase`` is the target attitude with +Y on the
    sun, tilted so that the spin axis takes +Y's place.  Returns ``(q (4,), w (3,) rad/s)``.
    """
    w = steady_spin_omega(inertia, wheel_momentum_Nms, rate_rps)
    tilt = Rotation.align_vectors([[0.0, 1.0, 0.0]], [w / np.linalg.norm(w)])[0]
    q = (Rotation.from_quat(q_phase) * tilt).as_quat()
    return np.asarray(q, dtype=np.float64), w


def ram_arcs_by_segment(
    seg_of: NDArray[np.int64],
    seg_ram: Sequence[bool],
    phi_ram: FloatArray,
    *,
    max_step_rad: float,
    margin_rad: float,
) -> tuple[FloatArray, FloatArray]:
    """Look-ahead arcs ``(lo, hi)`` (N,) of :func:`.pointing_laws.ram_viable_arcs` computed
    separately over each segment with the ram constraint (``seg_ram[i]`` for segment i;
    ``seg_of``: segment index per sample), at :data:`.pointing_laws.VIABLE_RATE_FRACTION` of the
    per-step limit; zeros elsewhere."""
    lo = np.zeros(phi_ram.shape[0])
    hi = np.zeros(phi_ram.shape[0])
    for i_seg in np.unique(seg_of).tolist():
        if seg_ram[i_seg]:
            sel = np.flatnonzero(seg_of == i_seg)
            lo[sel], hi[sel] = ram_viable_arcs(
                phi_ram[sel], max_step_rad=VIABLE_RATE_FRACTION * max_step_rad, margin_rad=margin_rad
            )
    return lo, hi


def segment_index(t_s: FloatArray, start_s: Sequence[float]) -> NDArray[np.int64]:
    """Index of the mode segment in force at each grid time (segments start at ``start_s``).

    Raises :class:`ScenarioError` for no segment, starts not strictly increasing, or a first
    segment that starts after the grid.
    """
    if len(start_s) == 0:
        raise ScenarioError("modes: at least one ModeSegment is required")
    starts = np.asarray(start_s, dtype=np.float64)
    if np.any(np.diff(starts) <= 0.0):
        raise ScenarioError(f"modes: start_s must be strictly increasing, got {starts.tolist()}")
    if starts[0] > t_s[0] + 1e-9:
        raise ScenarioError(
            f"modes: the first segment starts at {starts[0]} s, after the grid start {t_s[0]} s"
        )
    return np.asarray(np.searchsorted(starts, t_s + 1e-9, side="right") - 1, dtype=np.int64)
