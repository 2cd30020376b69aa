"""Physical parameters of the simulated SAMPEX spacecraft.

Public figures (SAMPEX_FACTS, seed 002 section 2): momentum bias with one wheel on body
+Y, three magnetic torque rods, nutation period ~120 s (seed 002 section 7).  Every number
below that is not public is **assumed** and says so; all of them stay parameters.

Consistency of the assumed values:

* nutation rate of a momentum-bias craft ``w_n ~ h / sqrt(Ix Iz)`` (seed 002 section 7,
  ~120 s period): Ix = 16.5, Iz = 17.5 kg m^2 and h = 0.89 N m s give 118.6 s (with the
  small 1-RPO body rate the exact value is within 0.1 % of that);
* wheel inertia: seed 002 section 4 says 1 rad/s of wheel-speed noise appears as
  ~1.7e-4 rad/s in w_y, i.e. ``I_whl / Iy ~ 1.7e-4``; with Iy = 19 kg m^2 that is
  I_whl ~ 3.2e-3 kg m^2, so h = 0.89 N m s is a wheel speed of ~278 rad/s (~2650 rpm);
* +Y is the major axis (Iy = 19 kg m^2: the solar-panel wings lie in the X-Z plane), so
  the 1 rpm spin about +Y is stable with energy dissipation (active nutation damping);
  spinning about a minor axis with a damper is not;
* wheel speed limit 700 rad/s (h = 2.2 N m s) and torque limit 0.02 N m (assumed);
* torque rods of 40 A m^2 in a 2-5e-5 T field give ~1e-3 N m at best; on a near
  noon-midnight orbit they need ~7000 s for the ~2 N m s of a 1 rpm spin (Iy x 0.1053
  rad/s), too slow for the 2226 s of seed 000 Table A1, so the spin modes exchange
  momentum with the wheel (ASSUMED, :mod:`.control`): the wheel goes from +278 to about
  -350 rad/s, inside the 700 rad/s limit, and the rods only hold the total momentum;
* small products of inertia make +Y a non-principal axis: "the spacecraft was not
  balanced for spinning around the Y axis" (seed 000 Appendix B).  The steady 1 rpm spin
  axis is then 1.3 deg from +Y with the spin-mode wheel momentum (-1.1 N m s), within the
  2.5 deg of seed 000 section 6 (flag 102), and 5.1 deg from +Y without a wheel (the
  2007-2012 spin, the ``reentry`` scenario), where only the principal axis can spin
  steadily (:func:`.dynamics.steady_spin_omega`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..core.errors import SimError

__all__ = ["DEFAULT_SPACECRAFT", "MU_EARTH_M3PS2", "SpacecraftParams"]

MU_EARTH_M3PS2 = 3.986004418e14
"""Earth's gravitational parameter (WGS-84), m^3/s^2."""

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class SpacecraftParams:
    """Rigid body + momentum wheel + torque rods (seed 002 eqs 4-5).

    Attributes (SI; frames: body = sampex_body):
        inertia_kgm2: (3, 3) inertia tensor of the whole craft with the wheel locked, body
            frame, kg m^2 (assumed).  Stored as nested tuples; :meth:`inertia` gives an array.
        wheel_inertia_kgm2: wheel axial inertia I_whl, kg m^2 (assumed, see module doc).
        wheel_speed_nominal_rps: nominal wheel speed (rad/s) the rods dump momentum toward;
            h = I_whl * speed along body +Y (seed 002 section 3) (assumed).
        wheel_speed_max_rps: |wheel speed| limit, rad/s (assumed).
        wheel_torque_max_Nm: |wheel motor torque| limit, N m (assumed).
        dipole_max_Am2: per-rod dipole saturation, A m^2 (assumed).
        residual_dipole_Am2: constant body residual dipole, A m^2 (assumed).
        gravity_gradient: include the gravity-gradient torque 3 mu/r^3 r_b x I r_b.
        magnetic_torque: include mu x B torques (rods and residual dipole).
        env_noise_torque_Nm: 1-sigma per-axis white (zero-order-hold per step) body
            torque standing for aerodynamic/radiation torques; seed 002 section 4 quotes
            environmental torques of ~1e-6 N m.  0 disables it.
    """

    inertia_kgm2: Matrix3 = ((16.5, 0.15, 0.0), (0.15, 19.0, 0.1), (0.0, 0.1, 17.5))
    wheel_inertia_kgm2: float = 3.2e-3
    wheel_speed_nominal_rps: float = 278.0
    wheel_speed_max_rps: float = 700.0
    wheel_torque_max_Nm: float = 0.02
    dipole_max_Am2: float = 40.0
    residual_dipole_Am2: tuple[float, float, float] = (0.05, -0.05, 0.1)
    gravity_gradient: bool = True
    magnetic_torque: bool = True
    env_noise_torque_Nm: float = 1e-6

    def __post_init__(self) -> None:
        i = np.asarray(self.inertia_kgm2, dtype=np.float64)
        if i.shape != (3, 3):
            raise SimError(f"SpacecraftParams.inertia_kgm2: expected shape (3, 3), got {i.shape}")
        if not np.allclose(i, i.T, rtol=0.0, atol=1e-12):
            raise SimError("SpacecraftParams.inertia_kgm2: must be symmetric")
        eig = np.linalg.eigvalsh(i)
        if eig[0] <= 0.0:
            raise SimError(f"SpacecraftParams.inertia_kgm2: must be positive definite, eigenvalues {eig}")
        for name in (
            "wheel_inertia_kgm2",
            "wheel_speed_max_rps",
            "wheel_torque_max_Nm",
            "dipole_max_Am2",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise SimError(f"SpacecraftParams.{name}: must be finite and > 0, got {value}")
        if abs(self.wheel_speed_nominal_rps) > self.wheel_speed_max_rps:
            raise SimError(
                "SpacecraftParams.wheel_speed_nominal_rps: |value| must not exceed "
                f"wheel_speed_max_rps ({self.wheel_speed_max_rps}), got {self.wheel_speed_nominal_rps}"
            )
        if len(self.residual_dipole_Am2) != 3:
            raise SimError(
                "SpacecraftParams.residual_dipole_Am2: expected 3 components, "
                f"got {len(self.residual_dipole_Am2)}"
            )
        if not (self.env_noise_torque_Nm >= 0.0):
            raise SimError(
                f"SpacecraftParams.env_noise_torque_Nm: must be >= 0, got {self.env_noise_torque_Nm}"
            )

    def inertia(self) -> NDArray[np.float64]:
        """Inertia tensor as a (3, 3) array, kg m^2, body frame."""
        return np.asarray(self.inertia_kgm2, dtype=np.float64)

    @property
    def wheel_momentum_nominal_Nms(self) -> float:
        """Nominal wheel momentum h = I_whl * speed along +Y, N m s."""
        return self.wheel_inertia_kgm2 * self.wheel_speed_nominal_rps

    def nutation_rate_rps(self, omega_y_rps: float = 0.0) -> float:
        """Body-frame nutation rate of the torque-free momentum-bias craft, rad/s.

        ``w_n = sqrt((h + (Iy - Iz) w_y)(h + (Iy - Ix) w_y) / (Ix Iz))`` with the diagonal
        inertias and the nominal wheel momentum (reduces to h / sqrt(Ix Iz) for w_y = 0).
        """
        i = self.inertia()
        h = self.wheel_momentum_nominal_Nms
        a = h + (i[1, 1] - i[2, 2]) * omega_y_rps
        b = h + (i[1, 1] - i[0, 0]) * omega_y_rps
        return math.sqrt(a * b / (i[0, 0] * i[2, 2]))


DEFAULT_SPACECRAFT = SpacecraftParams()
"""The assumed SAMPEX parameter set used by the named scenarios."""
