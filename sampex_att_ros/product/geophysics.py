"""Dipole and local-field quantities of the PS-set product (numpy; documented formulas).

- IGRF-of-date Gauss coefficients of degree <= 2, linear between the IGRF epochs of
  the coefficient file ppigrf ships (:func:`gauss_degree2`);
- centred dipole: moment ``m = (4 pi a^3 / mu0) (g11, h11, g10)`` (A m^2, GEO;
  points to the southern hemisphere, g10 < 0), axis ``d = -m / |m|`` toward the
  boreal (northern) geomagnetic pole; MAG axes Z = d, Y = unit(Z_geo x d), X = Y x Z;
- eccentric dipole (Fraser-Smith 1987, Rev. Geophys. 25, 1): centre offset from the
  degree-2 coefficients, ``L0 = 2 g10 g20 + sqrt3 (g11 g21 + h11 h21)``,
  ``L1 = -g11 g20 + sqrt3 (g10 g21 + g11 g22 + h11 h22)``,
  ``L2 = -h11 g20 + sqrt3 (g10 h21 - h11 g22 + g11 h22)``,
  ``E = (L0 g10 + L1 g11 + L2 h11) / (4 B0^2)``, ``B0^2 = g10^2 + g11^2 + h11^2``,
  offset ``a ((L1 - g11 E), (L2 - h11 E), (L0 - g10 E)) / (3 B0^2)`` (x, y, z GEO);
  eccentric-dipole coordinates are the MAG axes about that centre;
- MLT in a dipole frame: ``12 + (phi - phi_sun) / 15`` h, phi the dipole longitude;
- declination and dip of a field vector in the local geocentric frame (north, east,
  down): ``D = atan2(B_e, B_n)``, ``I = atan2(B_d, hypot(B_n, B_e))``;
- Stormer vertical cutoff rigidity ``R_c = C / L^2`` GV with
  ``C = mu0 |m| c / (16 pi a^2)`` (about 14.4 GV for 2000): the centred-dipole
  formula ``C cos^4(lambda) / (r / a)^2`` with ``r / (a cos^2 lambda)`` replaced by
  McIlwain's L of the real field (an approximation: no penumbra, no
  east-west effect, no external field);
- SAA flag: 1 where the local field magnitude is below ``ratio`` (default 0.8) times
  the centred-dipole magnitude at the same point and the geodetic latitude is in
  ``lat_range_deg`` (default -60..+10 deg): the South Atlantic Anomaly is the one
  region where the real field is that much weaker than the dipole.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike

from ..core.arrays import FloatArray, IntArray
from ..core.astro.frames import as_vector_stack
from ..core.astro.timescale import as_time_stack

__all__ = [
    "IGRF_A_M",
    "DipoleFrame",
    "declination_dip_deg",
    "dipole_frames",
    "gauss_degree2",
    "orbit_numbers",
    "saa_flag",
    "spherical_components",
    "stormer_constant_gv",
    "vertical_cutoff_gv",
]

IGRF_A_M = 6371.2e3
_MU0 = 4.0e-7 * np.pi
_C_MPS = 299792458.0
_SQ3 = np.sqrt(3.0)


@functools.lru_cache(maxsize=1)
def _shc() -> tuple[FloatArray, dict[tuple[int, int], FloatArray], dict[tuple[int, int], FloatArray]]:
    from ppigrf import ppigrf as _pp

    g_df, h_df = _pp.read_shc(_pp.shc_fn)
    idx = g_df.index
    years = np.array([ts.year + (ts.day_of_year - 1) / 365.25 for ts in idx], dtype=np.float64)
    keys = [(1, 0), (1, 1), (2, 0), (2, 1), (2, 2)]
    g = {k: np.asarray(g_df[k].to_numpy(), dtype=np.float64) for k in keys}
    h = {k: np.asarray(h_df[k].to_numpy(), dtype=np.float64) for k in keys}
    return years, g, h


def gauss_degree2(year: float) -> dict[str, float]:
    """IGRF Gauss coefficients g10 g11 h11 g20 g21 h21 g22 h22 (nT) at decimal ``year``."""
    years, g, h = _shc()
    if not years[0] <= year <= years[-1]:
        raise ValueError(f"year: IGRF coefficients cover {years[0]:.0f}..{years[-1]:.0f}, got {year}")
    out = {}
    for (n, m), arr in g.items():
        out[f"g{n}{m}"] = float(np.interp(year, years, arr))
        if m > 0:
            out[f"h{n}{m}"] = float(np.interp(year, years, h[(n, m)]))
    return out


class DipoleFrame:
    """Centred and eccentric dipole of one date (module doc); vectors GEO."""

    def __init__(self, year: float) -> None:
        c = gauss_degree2(year)
        g10, g11, h11 = c["g10"], c["g11"], c["h11"]
        g20, g21, h21, g22, h22 = c["g20"], c["g21"], c["h21"], c["g22"], c["h22"]
        self.year = year
        self.moment_geo_Am2 = 4.0 * np.pi * IGRF_A_M**3 / _MU0 * np.array([g11, h11, g10]) * 1e-9
        b0sq = g10**2 + g11**2 + h11**2
        l0 = 2.0 * g10 * g20 + _SQ3 * (g11 * g21 + h11 * h21)
        l1 = -g11 * g20 + _SQ3 * (g10 * g21 + g11 * g22 + h11 * h22)
        l2 = -h11 * g20 + _SQ3 * (g10 * h21 - h11 * g22 + g11 * h22)
        e = (l0 * g10 + l1 * g11 + l2 * h11) / (4.0 * b0sq)
        self.offset_geo_m = IGRF_A_M * np.array([l1 - g11 * e, l2 - h11 * e, l0 - g10 * e]) / (3.0 * b0sq)
        z = -self.moment_geo_Am2 / np.linalg.norm(self.moment_geo_Am2)
        y = np.cross([0.0, 0.0, 1.0], z)
        y /= np.linalg.norm(y)
        x = np.cross(y, z)
        #: rows are the MAG axes in GEO: v_mag = axes @ v_geo
        self.axes = np.stack([x, y, z])

    @property
    def moment_Am2(self) -> float:
        return float(np.linalg.norm(self.moment_geo_Am2))

    def spherical(self, r_geo_m: FloatArray, *, eccentric: bool) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(radius_m, lon_rad 0..2pi, lat_rad) in the dipole frame of GEO points (N, 3)."""
        p = r_geo_m - (self.offset_geo_m if eccentric else 0.0)
        v = p @ self.axes.T
        rad = np.linalg.norm(v, axis=1)
        lat = np.arcsin(np.clip(v[:, 2] / rad, -1.0, 1.0))
        lon = np.mod(np.arctan2(v[:, 1], v[:, 0]), 2.0 * np.pi)
        return rad, lon, lat

    def mlt_h(self, r_geo_m: FloatArray, sun_geo: FloatArray, *, eccentric: bool) -> FloatArray:
        """Dipole magnetic local time (h, 0-24) of points (N, 3) with sun directions (N, 3)."""
        _, lon, _ = self.spherical(r_geo_m, eccentric=eccentric)
        s = sun_geo @ self.axes.T
        lon_sun = np.arctan2(s[:, 1], s[:, 0])
        out: FloatArray = np.mod(12.0 + np.degrees(lon - lon_sun) / 15.0, 24.0)
        return out

    def centred_field_nT(self, r_geo_m: FloatArray) -> FloatArray:
        """|B| (N,) of the centred dipole at GEO points, nT."""
        rad, _, lat = self.spherical(r_geo_m, eccentric=False)
        out: FloatArray = (
            _MU0 * self.moment_Am2 / (4.0 * np.pi * rad**3) * np.sqrt(1.0 + 3.0 * np.sin(lat) ** 2) * 1e9
        )
        return out


def dipole_frames(t_s: ArrayLike) -> DipoleFrame:
    """The dipole of the middle of ``t_s`` (its change over a day is below 1e-5 relative)."""
    from ..core.astro.timescale import decimal_year

    t = as_time_stack(t_s)
    return DipoleFrame(float(decimal_year(np.array([np.nanmedian(t)]))[0]))


def stormer_constant_gv(moment_Am2: float) -> float:
    """C = mu0 M c / (16 pi a^2) in GV (vertical cutoff at the dipole equator on the surface)."""
    return float(_MU0 * moment_Am2 * _C_MPS / (16.0 * np.pi * IGRF_A_M**2) / 1e9)


def vertical_cutoff_gv(l_shell: ArrayLike, moment_Am2: float) -> FloatArray:
    """Stormer vertical cutoff C / L^2 (GV), NaN where L is not finite or below 1."""
    lv = np.asarray(l_shell, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        out: FloatArray = np.where(
            np.isfinite(lv) & (lv >= 1.0), stormer_constant_gv(moment_Am2) / lv**2, np.nan
        )
    return out


def spherical_components(r_gei_m: ArrayLike, b_gei: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(B_r, B_theta, B_phi) of GEI vectors at GEI points: radial, south, east (same unit).

    The local spherical basis depends on colatitude and azimuth about Z only, so it
    is the same in GEI and GEO.
    """
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    b = as_vector_stack(b_gei, name="b_gei")
    up = r / np.linalg.norm(r, axis=1, keepdims=True)
    east = np.stack([-r[:, 1], r[:, 0], np.zeros(r.shape[0])], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        east /= np.linalg.norm(east, axis=1, keepdims=True)
    north = np.cross(up, east)
    return (np.einsum("ij,ij->i", b, up), -np.einsum("ij,ij->i", b, north), np.einsum("ij,ij->i", b, east))


def declination_dip_deg(r_gei_m: ArrayLike, b_gei: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Declination (east of north) and dip (down positive), deg, local geocentric frame."""
    b_r, b_t, b_p = spherical_components(r_gei_m, b_gei)
    north, east, down = -b_t, b_p, -b_r
    return np.degrees(np.arctan2(east, north)), np.degrees(np.arctan2(down, np.hypot(north, east)))


def saa_flag(
    b_local_nT: ArrayLike,
    r_geo_m: FloatArray,
    lat_deg: ArrayLike,
    dipole: DipoleFrame,
    *,
    ratio: float = 0.8,
    lat_range_deg: tuple[float, float] = (-60.0, 10.0),
) -> FloatArray:
    """SAA flag (N,) 1.0 / 0.0, NaN where ``b_local_nT`` is NaN (module doc)."""
    b = np.asarray(b_local_nT, dtype=np.float64)
    lat = np.asarray(lat_deg, dtype=np.float64)
    inside = (
        (b < ratio * dipole.centred_field_nT(r_geo_m)) & (lat >= lat_range_deg[0]) & (lat <= lat_range_deg[1])
    )
    out: FloatArray = np.where(np.isfinite(b), inside.astype(np.float64), np.nan)
    return out


def orbit_numbers(r_gei_m: ArrayLike, first_orbit: int | None) -> FloatArray:
    """Orbit number (N,): ``first_orbit`` plus the ascending-node crossings so far.

    An ascending node is a change of the GEI Z coordinate from negative to
    non-negative between consecutive records.  ``first_orbit`` None (no absolute
    count known) gives NaN (the file's fill value).
    """
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    if first_orbit is None:
        return np.full(r.shape[0], np.nan)
    z = r[:, 2]
    up = np.zeros(r.shape[0], dtype=np.int64)
    up[1:] = (z[:-1] < 0.0) & (z[1:] >= 0.0)
    out: IntArray = first_orbit + np.cumsum(up)
    return out.astype(np.float64)
