"""The simulator environment: orbit, sun, illumination and the IGRF truth field.

:func:`build_environment` evaluates, on a uniform grid, the sgp4 orbit of the
scenario TLE (or of the SYNTHETIC SAMPEX TLE), the sun direction and distance,
the illumination (umbra/penumbra) and the IGRF field of date.  IGRF is
evaluated every 10 s and interpolated by a cubic spline per component
(:func:`truth_field`); against IGRF at every 1 s point over a day the spline's
error is below 0.001 nT (median 3e-5 nT), so it is exact for every purpose here
(bench/sim_speed.py measures it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline

from sampex_att_ros.core.astro.eclipse import illumination
from sampex_att_ros.core.astro.ephemeris import propagate
from sampex_att_ros.core.astro.geomag import igrf_gei
from sampex_att_ros.core.astro.sun import sun_direction_gei, sun_distance_m

from ..core.arrays import FloatArray
from .true_motion import Environment

if TYPE_CHECKING:
    from .scenarios import Scenario

__all__ = ["IGRF_COARSE_STEP_S", "build_environment", "truth_field"]


IGRF_COARSE_STEP_S = 10.0
"""Truth-field evaluation step before the cubic spline (see the module docstring)."""


def build_environment(scenario: Scenario, t_grid_s: FloatArray) -> Environment:
    """Orbit, sun, illumination and IGRF truth field on the uniform grid ``t_grid_s`` (N,)."""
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
    """IGRF of date (N, 3) T at GEI positions (N, 3) m on a uniform grid ``t_s`` (N,).

    IGRF every ``IGRF_COARSE_STEP_S`` (10 s), cubic spline in between; plain IGRF at
    every point for spans shorter than four coarse steps.
    """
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
