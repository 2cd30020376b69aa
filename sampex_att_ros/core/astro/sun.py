"""Geocentric sun direction and distance in GEI of date (low-precision almanac).

The ACS computed "the direction of the sun in inertial coordinates (e.g., GEI)
from the time of year" (seed 000 section 2); the same low-precision formula
serves here as truth and onboard model (its error, ~0.01 deg, is far below the
0.5 deg FSS digitisation of seed 002).

Algorithm: J. Meeus, "Astronomical Algorithms" (2nd ed.), chapter 25 (low
accuracy): geometric mean longitude L0 and mean anomaly M of the sun, equation
of centre C, apparent longitude lambda = L0 + C - 0.00569 - 0.00478 sin(Omega)
(aberration and nutation in longitude), obliquity eps = eps0 + 0.00256 cos(Omega)
(eq. 22.2 and 25.8); ecliptic latitude taken as 0.  That gives the apparent
direction in the true equator and equinox of date (TOD,
:func:`sun_direction_tod`).  The project's GEI is sgp4's TEME (true equator,
mean equinox), whose X axis is the TOD X axis rotated by the equation of the
equinoxes (Delta psi cos eps, < 0.005 deg): :func:`sun_direction_gei` applies
it so that sun and orbit share one frame.  Terrestrial time is taken as UTC
(the ~60 s difference moves the sun 7e-4 deg).  Direction from the Earth's
centre (the parallax at the spacecraft is < 3e-3 deg).

Shapes: ``t_s`` (N,) s UTC since 1970 -> (N, 3) unit vectors, (N,) metres.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.timescale import as_time_stack, decimal_year, julian_centuries_j2000
from sampex_att_ros.core.errors import TimeError

__all__ = [
    "ASTRONOMICAL_UNIT_M",
    "SUN_RADIUS_M",
    "equation_of_equinoxes_rad",
    "sun_direction_gei",
    "sun_direction_tod",
    "sun_distance_m",
]


ASTRONOMICAL_UNIT_M = 149597870700.0
SUN_RADIUS_M = 695700e3  # IAU 2015 nominal solar radius
_DEG = np.pi / 180.0
_ARCSEC = _DEG / 3600.0
_VALID_YEARS = (1900.0, 2100.0)


class _SunAngles:
    """Angles of the low-precision solar theory at the times ``t_s`` (N,)."""

    def __init__(self, t_s: ArrayLike) -> None:
        t = as_time_stack(t_s)
        year = decimal_year(t)
        if np.any((year < _VALID_YEARS[0]) | (year > _VALID_YEARS[1])):
            bad = year[(year < _VALID_YEARS[0]) | (year > _VALID_YEARS[1])][0]
            raise TimeError(
                f"t_s: sun formula used for {_VALID_YEARS[0]:.0f}..{_VALID_YEARS[1]:.0f}, "
                f"got decimal year {bad:.3f}"
            )
        tc = julian_centuries_j2000(t)
        self.tc = tc
        l0 = (280.46646 + (36000.76983 + 0.0003032 * tc) * tc) * _DEG
        m = (357.52911 + (35999.05029 - 0.0001537 * tc) * tc) * _DEG
        self.ecc = 0.016708634 - (0.000042037 + 0.0000001267 * tc) * tc
        c = (
            (1.914602 - (0.004817 + 0.000014 * tc) * tc) * np.sin(m)
            + (0.019993 - 0.000101 * tc) * np.sin(2.0 * m)
            + 0.000289 * np.sin(3.0 * m)
        ) * _DEG
        self.true_anomaly = m + c
        omega = (125.04452 - 1934.136261 * tc) * _DEG
        self.apparent_longitude = l0 + c - (0.00569 + 0.00478 * np.sin(omega)) * _DEG
        eps0 = (
            23.0 + 26.0 / 60.0 + (21.448 - (46.8150 + (0.00059 - 0.001813 * tc) * tc) * tc) / 3600.0
        ) * _DEG
        self.eps0 = eps0
        self.eps = eps0 + 0.00256 * np.cos(omega) * _DEG
        # Nutation in longitude, Meeus eq. 22 (low precision, ~0.5 arcsec).
        l_moon = (218.3165 + 481267.8813 * tc) * _DEG
        self.dpsi = (
            -17.20 * np.sin(omega)
            - 1.32 * np.sin(2.0 * l0)
            - 0.23 * np.sin(2.0 * l_moon)
            + 0.21 * np.sin(2.0 * omega)
        ) * _ARCSEC


def _unit_from_longitude(lam: FloatArray, eps: FloatArray) -> FloatArray:
    out = np.empty((*lam.shape, 3))
    out[:, 0] = np.cos(lam)
    out[:, 1] = np.cos(eps) * np.sin(lam)
    out[:, 2] = np.sin(eps) * np.sin(lam)
    return out


def equation_of_equinoxes_rad(t_s: ArrayLike) -> FloatArray:
    """Equation of the equinoxes Delta psi cos(eps), rad (N,): GAST - GMST."""
    a = _SunAngles(t_s)
    out: FloatArray = a.dpsi * np.cos(a.eps0)
    return out


def sun_direction_tod(t_s: ArrayLike) -> FloatArray:
    """Apparent geocentric sun unit vector (N, 3), true equator and equinox of date."""
    a = _SunAngles(t_s)
    return _unit_from_longitude(a.apparent_longitude, a.eps)


def sun_direction_gei(t_s: ArrayLike) -> FloatArray:
    """Apparent geocentric sun unit vector (N, 3) in GEI = TEME of date.

    TOD rotated about Z so that right ascension is counted from TEME's X axis:
    RA_teme = RA_tod - (GAST - GMST).  Accurate to ~0.01 deg 1950-2050.
    """
    a = _SunAngles(t_s)
    tod = _unit_from_longitude(a.apparent_longitude, a.eps)
    eqeq = a.dpsi * np.cos(a.eps0)
    c, s = np.cos(eqeq), np.sin(eqeq)
    out = np.empty_like(tod)
    out[:, 0] = c * tod[:, 0] + s * tod[:, 1]
    out[:, 1] = -s * tod[:, 0] + c * tod[:, 1]
    out[:, 2] = tod[:, 2]
    return out


def sun_distance_m(t_s: ArrayLike) -> FloatArray:
    """Earth-sun distance (N,) in metres: R = 1.000001018 (1 - e^2) / (1 + e cos nu) AU."""
    a = _SunAngles(t_s)
    r_au = 1.000001018 * (1.0 - a.ecc**2) / (1.0 + a.ecc * np.cos(a.true_anomaly))
    out: FloatArray = r_au * ASTRONOMICAL_UNIT_M
    return out
