"""External torques on the body (the N of seed 002 eq 4).

* magnetic: ``N_mag = mu x B`` (seed 002 section 3) with mu = commanded rod dipole +
  residual dipole, B the true field rotated into the body;
* gravity gradient: ``N_gg = 3 mu_E / |r|^3  r_hat_b x (I r_hat_b)``;
* a white, zero-order-hold-per-step noise torque (~1e-6 N m, seed 002 section 4) stands
  for the aerodynamic and radiation-pressure torques, which are not modelled.

:class:`ExternalTorque` is the hot-loop form (plain floats); the ``*_torque`` functions are
the vectorised forms used by tests and for reporting.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray
from ..core.astro.frames import as_vector_stack
from ..core.kit.quat import Quat, Vec3, cross, rot_gei_to_body
from .spacecraft import MU_EARTH_M3PS2, SpacecraftParams

__all__ = ["ExternalTorque", "gravity_gradient_torque", "lerp3", "magnetic_torque"]


def magnetic_torque(dipole_body_Am2: ArrayLike, b_body_T: ArrayLike) -> FloatArray:
    """``mu x B`` (N m), body frame, for stacks (N, 3) A m^2 and (N, 3) T."""
    mu = as_vector_stack(dipole_body_Am2, name="dipole_body_Am2")
    b = as_vector_stack(b_body_T, name="b_body_T")
    return np.asarray(np.cross(mu, b), dtype=np.float64)


def gravity_gradient_torque(r_body_m: ArrayLike, inertia: ArrayLike) -> FloatArray:
    """``3 mu_E / r^5 (r_b x I r_b)`` (N m), body frame, for a stack of body positions (m)."""
    r = as_vector_stack(r_body_m, name="r_body_m")
    i = np.asarray(inertia, dtype=np.float64)
    rn = np.linalg.norm(r, axis=1, keepdims=True)
    return np.asarray(3.0 * MU_EARTH_M3PS2 / rn**5 * np.cross(r, r @ i.T), dtype=np.float64)


def lerp3(a: Vec3, b: Vec3, f: float) -> Vec3:
    """``a + f (b - a)``: the environment linear inside a step (``f`` its time fraction)."""
    return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]))


class ExternalTorque:
    """Body torque over one integration step, as a function of the stage attitude.

    Before each step set :meth:`set_step` with the environment at both ends of the step
    (GEI position m, GEI field T), the zero-order-hold rod dipole (body, A m^2) and noise
    torque (body, N m); the environment is interpolated linearly inside the step.
    Calling the object with ``(q, frac)`` returns the total external body torque.
    """

    __slots__ = (
        "_b0", "_b1", "_gg", "_i", "_mag", "_mu", "_noise", "_r0", "_r1", "_res",
    )  # fmt: skip

    def __init__(self, params: SpacecraftParams) -> None:
        i = params.inertia()
        self._i = tuple(float(v) for v in i.ravel())
        self._res = tuple(float(v) for v in params.residual_dipole_Am2)
        self._gg = params.gravity_gradient
        self._mag = params.magnetic_torque
        zero = (0.0, 0.0, 0.0)
        self._r0: Vec3 = zero
        self._r1: Vec3 = zero
        self._b0: Vec3 = zero
        self._b1: Vec3 = zero
        self._mu: Vec3 = zero
        self._noise: Vec3 = zero

    def set_step(self, r0: Vec3, r1: Vec3, b0: Vec3, b1: Vec3, mu_cmd: Vec3, noise: Vec3) -> None:
        """Environment at the step ends, commanded dipole and noise torque for this step."""
        self._r0, self._r1, self._b0, self._b1, self._noise = r0, r1, b0, b1, noise
        res = self._res
        self._mu = (mu_cmd[0] + res[0], mu_cmd[1] + res[1], mu_cmd[2] + res[2])

    def __call__(self, q: Quat, frac: float) -> Vec3:
        tx, ty, tz = self._noise
        if self._mag:
            mx, my, mz = cross(self._mu, rot_gei_to_body(q, lerp3(self._b0, self._b1, frac)))
            tx, ty, tz = tx + mx, ty + my, tz + mz
        if self._gg:
            r = rot_gei_to_body(q, lerp3(self._r0, self._r1, frac))
            rx, ry, rz = r
            i = self._i
            ir = (
                i[0] * rx + i[1] * ry + i[2] * rz,
                i[3] * rx + i[4] * ry + i[5] * rz,
                i[6] * rx + i[7] * ry + i[8] * rz,
            )
            r2 = rx * rx + ry * ry + rz * rz
            k = 3.0 * MU_EARTH_M3PS2 / (r2 * r2 * r2**0.5)
            gx, gy, gz = cross(r, ir)
            tx, ty, tz = tx + k * gx, ty + k * gy, tz + k * gz
        return (tx, ty, tz)
