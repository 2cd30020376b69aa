"""A simple analytic :class:`~sampex_att_ros.sim.true_motion.Environment` for tests and benchmarks.

Not SAMPEX's orbit: a circular orbit, a fixed sun and a tilted, Earth-turning centred
dipole, so that the truth laws can be exercised without the ephemeris and IGRF.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .spacecraft import MU_EARTH_M3PS2
from .true_motion import Environment

__all__ = ["analytic_environment"]


def analytic_environment(
    *,
    t0_s: float = 0.0,
    duration_s: float = 5800.0,
    dt_s: float = 1.0,
    altitude_m: float = 600e3,
    inclination_deg: float = 82.0,
    raan_deg: float = 0.0,
    sun_gei: ArrayLike = (0.0, -1.0, 0.0),
    dipole_tilt_deg: float = 11.0,
) -> Environment:
    """A simple analytic :class:`Environment` for tests and benchmarks (not SAMPEX's orbit).

    Circular orbit (argument of latitude 0 at ``t0_s``), fixed sun, field of a centred
    dipole of 7.8e22 A m^2 pointing to geographic south, tilted by ``dipole_tilt_deg`` and
    turning with the Earth (7.292e-5 rad/s about GEI +Z); always sunlit.
    """
    mu_e = MU_EARTH_M3PS2
    r0 = 6371e3 + altitude_m
    n_samples = round(duration_s / dt_s) + 1
    t = np.asarray(t0_s + dt_s * np.arange(n_samples), dtype=np.float64)
    rate = math.sqrt(mu_e / r0**3)
    u = rate * (t - t0_s)
    inc, raan = math.radians(inclination_deg), math.radians(raan_deg)
    node = np.array([math.cos(raan), math.sin(raan), 0.0])
    normal = np.array([math.sin(raan) * math.sin(inc), -math.cos(raan) * math.sin(inc), math.cos(inc)])
    along = np.cross(normal, node)
    r = r0 * (np.cos(u)[:, None] * node + np.sin(u)[:, None] * along)
    v = r0 * rate * (-np.sin(u)[:, None] * node + np.cos(u)[:, None] * along)
    tilt = math.radians(dipole_tilt_deg)
    lon = 7.292115e-5 * (t - t0_s)
    m_hat = -np.stack(
        [math.sin(tilt) * np.cos(lon), math.sin(tilt) * np.sin(lon), np.full_like(lon, math.cos(tilt))],
        axis=1,
    )
    rn = np.linalg.norm(r, axis=1, keepdims=True)
    rh = r / rn
    b = 1e-7 * 7.8e22 * (3.0 * np.sum(m_hat * rh, axis=1, keepdims=True) * rh - m_hat) / rn**3
    s = np.asarray(sun_gei, dtype=np.float64)
    s = np.broadcast_to(s / np.linalg.norm(s), (n_samples, 3)).copy()
    return Environment(t_s=t, r_gei_m=r, v_gei_mps=v, sun_gei=s, b_gei_T=b, illumination=np.ones(n_samples))
