"""Earth shadow: fraction of the solar disc visible from the spacecraft.

Conical shadow model (Montenbruck & Gill, "Satellite Orbits", section 3.4.2):
seen from the spacecraft, the sun is a disc of angular radius
``a = asin(R_sun / |s - r|)`` and the Earth a disc of angular radius
``b = asin(R_earth / |r|)``, their centres ``c`` apart.  The visible fraction is
1 - (overlap area of the two discs) / (pi a^2), with the overlap of two circles
in the small-angle (planar) approximation.  This gives full sun, penumbra
(0 < fraction < 1) and umbra (0) with the real sun's finite size.

Earth's oblateness: with ``oblate=True`` (default) the z components of the
spacecraft and sun positions are stretched by a/b of WGS-84 before the test,
which turns the ellipsoid into a sphere of the equatorial radius (exact for the
shadow edge of a point source; the shadow of the polar regions is ~21 km
narrower than a sphere of the equatorial radius would give).  ``oblate=False``
uses a sphere of ``earth_radius_m``.  Atmospheric refraction and absorption
(which blur the edge by a few seconds at LEO) are not modelled.

The ACS-relevant flag ("in eclipse so that the sun sensor was not measuring the
sunline", seed 000 section 4) is :func:`in_eclipse`: visible fraction below a
threshold, by default 1, i.e. any part of the disc hidden (umbra or penumbra).

Shapes: positions (N, 3) m in GEI; sun unit vectors (N, 3); distances (N,) m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.ephemeris import WGS84_A_M, WGS84_F
from sampex_att_ros.core.astro.frames import as_vector_stack
from sampex_att_ros.core.astro.sun import SUN_RADIUS_M
from sampex_att_ros.core.errors import CoreError

__all__ = ["illumination", "in_eclipse"]



def _inputs(
    r_gei_m: ArrayLike, sun_gei_unit: ArrayLike, sun_distance_m: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    u = as_vector_stack(sun_gei_unit, name="sun_gei_unit")
    d = np.atleast_1d(np.asarray(sun_distance_m, dtype=np.float64))
    n = max(r.shape[0], u.shape[0], d.shape[0])
    for name, k in (("r_gei_m", r.shape[0]), ("sun_gei_unit", u.shape[0]), ("sun_distance_m", d.shape[0])):
        if k not in (1, n):
            raise CoreError(f"{name}: expected 1 or {n} rows, got {k}")
    if d.ndim != 1 or np.any(~np.isfinite(d)) or np.any(d <= 0.0):
        raise CoreError("sun_distance_m: expected positive finite distances of shape (N,)")
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    sun = np.broadcast_to(u * d[:, np.newaxis], (n, 3)).copy()
    return np.broadcast_to(r, (n, 3)).copy(), sun


def illumination(
    r_gei_m: ArrayLike,
    sun_gei_unit: ArrayLike,
    sun_distance_m: ArrayLike,
    *,
    oblate: bool = True,
    earth_radius_m: float = WGS84_A_M,
    sun_radius_m: float = SUN_RADIUS_M,
) -> FloatArray:
    """Fraction (N,) of the solar disc visible: 1 full sun, 0 umbra, between penumbra.

    ``r_gei_m`` spacecraft positions (N, 3), ``sun_gei_unit`` geocentric sun unit
    vectors (N, 3), ``sun_distance_m`` (N,) (rows of 1 broadcast).  With
    ``oblate=True`` the WGS-84 ellipsoid is mapped onto a sphere of radius
    ``earth_radius_m`` (the equatorial radius) by scaling z by a/b.
    """
    r, sun = _inputs(r_gei_m, sun_gei_unit, sun_distance_m)
    if oblate:
        k = 1.0 / (1.0 - WGS84_F)
        r[:, 2] *= k
        sun[:, 2] *= k
    to_sun = sun - r
    d_sun = np.linalg.norm(to_sun, axis=1)
    d_earth = np.linalg.norm(r, axis=1)
    if np.any(d_earth <= earth_radius_m):
        i = int(np.flatnonzero(d_earth <= earth_radius_m)[0])
        raise CoreError(f"r_gei_m: row {i} is inside the Earth (|r| = {d_earth[i]:.0f} m)")
    a = np.arcsin(np.clip(sun_radius_m / d_sun, 0.0, 1.0))
    b = np.arcsin(earth_radius_m / d_earth)
    cos_c = -np.einsum("ij,ij->i", r, to_sun) / (d_earth * d_sun)
    c = np.arccos(np.clip(cos_c, -1.0, 1.0))
    frac: FloatArray = np.ones(c.shape, dtype=np.float64)
    umbra = c <= b - a
    frac[umbra] = 0.0
    annular = c <= a - b  # Earth disc inside the sun's (never at LEO)
    frac[annular] = 1.0 - (b[annular] / a[annular]) ** 2
    part = (c < a + b) & ~umbra & ~annular
    if np.any(part):
        ap, bp, cp = a[part], b[part], c[part]
        x = (cp * cp + ap * ap - bp * bp) / (2.0 * cp)
        y = np.sqrt(np.maximum(ap * ap - x * x, 0.0))
        area = (
            ap * ap * np.arccos(np.clip(x / ap, -1.0, 1.0))
            + bp * bp * np.arccos(np.clip((cp - x) / bp, -1.0, 1.0))
            - cp * y
        )
        frac[part] = np.clip(1.0 - area / (np.pi * ap * ap), 0.0, 1.0)
    return frac


def in_eclipse(
    r_gei_m: ArrayLike,
    sun_gei_unit: ArrayLike,
    sun_distance_m: ArrayLike,
    *,
    threshold: float = 1.0,
    oblate: bool = True,
) -> NDArray[np.bool_]:
    """True (N,) where the visible fraction is below ``threshold``.

    Default threshold 1: umbra or penumbra counts as eclipse (the sun sensor
    sees a partial disc).  Use e.g. 0.5 for "sun centre hidden" or a small
    value for umbra only.
    """
    if not 0.0 < threshold <= 1.0:
        raise CoreError(f"threshold: expected 0 < threshold <= 1, got {threshold}")
    frac = illumination(r_gei_m, sun_gei_unit, sun_distance_m, oblate=oblate)
    out: NDArray[np.bool_] = frac < threshold
    return out
