"""Orbit: two-line elements, SGP4 propagation, GEI <-> GEO, WGS-84 geodetic, local axes.

Frames (DESIGN section 3): ``gei`` is sgp4's TEME frame (true equator, mean
equinox of date), used as "GEI of date"; ``geo`` is the Earth-fixed frame
obtained from it by the rotation GMST (IAU-82) about Z (pseudo-Earth-fixed; polar
motion, < 15 m at the surface, is neglected).  UT1 = UTC (see ``timescale``).

The flight orbit propagator and its state-vector uplinks (seed 000 section 2)
are not public, and no historic TLE of SAMPEX was found, so the simulator flies a
SYNTHETIC element set built from the published orbit (512 x 687 km,
i = 81.7 deg, 14.895 rev/day): :func:`synthetic_sampex_tle`.

Seed 000 Appendix B corrects the end-of-mission ephemeris "via a time offset
along the orbit": with SGP4 that is ``propagate(tle, t_s + offset_s)``, which
:func:`in_track_offset` spells out.

Shapes: ``t_s`` (N,) float64 s UTC since 1970; vectors (N, 3); SI units.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from sgp4.api import SGP4_ERRORS, WGS72, Satrec, SatrecArray

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.astro.frames import as_vector_stack
from sampex_att_ros.core.astro.timescale import (
    JD_UNIX_EPOCH,
    SECONDS_PER_DAY,
    as_time_stack,
    gmst_rad,
    utc_from_ydoy,
    ydoy_from_utc,
)
from sampex_att_ros.core.errors import CoreError, EphemerisError, TleError

__all__ = [
    "SAMPEX_ECCENTRICITY",
    "SAMPEX_INCLINATION_DEG",
    "SAMPEX_MEAN_MOTION_REV_PER_DAY",
    "SAMPEX_NORAD_ID",
    "SAMPEX_SEMI_MAJOR_AXIS_M",
    "WGS84_A_M",
    "WGS84_E2",
    "WGS84_F",
    "Tle",
    "format_tle_epoch_iso",
    "gei_from_geodetic",
    "gei_to_geo",
    "geo_from_geodetic",
    "geo_to_gei",
    "geodetic_from_gei",
    "geodetic_from_geo",
    "in_track_offset",
    "local_vertical_gei",
    "north_east_gei",
    "propagate",
    "synthetic_sampex_tle",
    "tle_checksum",
]


WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
_WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
_WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)

SAMPEX_NORAD_ID = 22012
SAMPEX_SEMI_MAJOR_AXIS_M = 6977.6e3
SAMPEX_ECCENTRICITY = 0.01254
SAMPEX_INCLINATION_DEG = 81.7
SAMPEX_MEAN_MOTION_REV_PER_DAY = 14.895


# --------------------------------------------------------------------------- TLE


def tle_checksum(line: str) -> int:
    """TLE checksum of the first 68 characters: sum of digits, '-' counts 1, mod 10."""
    total = 0
    for ch in line[:68]:
        if ch.isdigit():
            total += int(ch)
        elif ch == "-":
            total += 1
    return total % 10


def _check_line(line: str, number: int) -> None:
    label = f"TLE line {number}"
    if len(line) != 69:
        raise TleError(f"{label}: expected 69 characters, got {len(line)}: {line!r}")
    if line[0] != str(number) or line[1] != " ":
        raise TleError(f"{label}: expected to start with '{number} ', got {line[:2]!r}")
    if not line[68].isdigit():
        raise TleError(f"{label}: checksum column 69 is not a digit: {line[68]!r}")
    expected = tle_checksum(line)
    if int(line[68]) != expected:
        raise TleError(f"{label}: bad checksum {line[68]}, computed {expected}")


_FLOAT_FIELDS = {
    1: (("epoch year", 18, 20), ("epoch day", 20, 32), ("first derivative of mean motion", 33, 43)),
    2: (
        ("inclination", 8, 16),
        ("right ascension of the node", 17, 25),
        ("argument of perigee", 34, 42),
        ("mean anomaly", 43, 51),
        ("mean motion", 52, 63),
    ),
}
_EXP_FIELDS = (("second derivative of mean motion", 44, 52), ("B*", 53, 61))


def _check_fields(line: str, number: int) -> None:
    """Numeric fields must parse (sgp4's own parser accepts some garbage silently)."""
    for name, lo, hi in _FLOAT_FIELDS[number]:
        text = line[lo:hi].strip()
        try:
            float(text)
        except ValueError:
            raise TleError(
                f"TLE line {number}: {name} (columns {lo + 1}-{hi}) is not a number: {line[lo:hi]!r}"
            ) from None
    if number == 1:
        for name, lo, hi in _EXP_FIELDS:
            text = line[lo:hi].strip().replace(" ", "")
            if not text or not (text.lstrip("+-")[:-2].isdigit() and text[-2] in "+-" and text[-1].isdigit()):
                raise TleError(
                    f"TLE line {number}: {name} (columns {lo + 1}-{hi}) is not of the form "
                    f"'+NNNNN-N': {line[lo:hi]!r}"
                )
    else:
        ecc = line[26:33]
        if not ecc.isdigit():
            raise TleError(f"TLE line 2: eccentricity (columns 27-33) must be 7 digits: {ecc!r}")


@dataclass(frozen=True)
class Tle:
    """A validated two-line element set (NORAD format, 69-character lines).

    Raises :class:`TleError` naming the line and the problem: wrong length, wrong
    line number, bad checksum, different satellite numbers, or fields sgp4
    cannot parse.
    """

    name: str
    line1: str
    line2: str

    def __post_init__(self) -> None:
        l1 = self.line1.rstrip()
        l2 = self.line2.rstrip()
        object.__setattr__(self, "line1", l1)
        object.__setattr__(self, "line2", l2)
        _check_line(l1, 1)
        _check_line(l2, 2)
        _check_fields(l1, 1)
        _check_fields(l2, 2)
        if l1[2:7] != l2[2:7]:
            raise TleError(f"TLE line 2: satellite number {l2[2:7]!r} differs from line 1 {l1[2:7]!r}")
        try:
            sat = Satrec.twoline2rv(l1, l2, WGS72)
        except (ValueError, IndexError) as exc:
            raise TleError(f"TLE {self.name!r}: sgp4 cannot parse the lines: {exc}") from exc
        if sat.error != 0:
            raise TleError(
                f"TLE {self.name!r}: sgp4 initialisation error {sat.error}: "
                f"{SGP4_ERRORS.get(sat.error, 'unknown')}"
            )

    @property
    def epoch_t_s(self) -> float:
        """Epoch of the element set, s UTC since 1970 (resolution 1e-8 day)."""
        yy = int(self.line1[18:20])
        year = 1900 + yy if yy >= 57 else 2000 + yy
        day = float(self.line1[20:32])
        doy = math.floor(day)
        return float(utc_from_ydoy(year, doy, (day - doy) * SECONDS_PER_DAY)[0])

    @property
    def mean_motion_rev_per_day(self) -> float:
        """Mean motion of line 2 (Kozai mean motion, rev/day)."""
        return float(self.line2[52:63])

    @property
    def eccentricity(self) -> float:
        return float("0." + self.line2[26:33])

    @property
    def inclination_deg(self) -> float:
        return float(self.line2[8:16])


def _tle_exp(value: float, *, name: str) -> str:
    """8-character TLE field of an assumed-decimal mantissa and exponent, ' 12345-3'."""
    if value == 0.0:
        return " 00000+0"
    exp = math.floor(math.log10(abs(value))) + 1
    digits = round(abs(value) / 10.0**exp * 1e5)
    if digits >= 100000:
        digits //= 10
        exp += 1
    if not -9 <= exp <= 9:
        raise CoreError(f"{name}: {value} cannot be written in a TLE field")
    sign = "-" if value < 0 else " "
    return f"{sign}{digits:05d}{'-' if exp < 0 else '+'}{abs(exp)}"


def synthetic_sampex_tle(
    epoch_t_s: float,
    *,
    raan_deg: float = 0.0,
    argp_deg: float = 0.0,
    mean_anomaly_deg: float = 0.0,
    bstar_per_earth_radius: float = 1.0e-5,
    inclination_deg: float = SAMPEX_INCLINATION_DEG,
    eccentricity: float = SAMPEX_ECCENTRICITY,
    mean_motion_rev_per_day: float = SAMPEX_MEAN_MOTION_REV_PER_DAY,
    name: str = "SAMPEX (SYNTHETIC)",
) -> Tle:
    """A SYNTHETIC SAMPEX element set with epoch ``epoch_t_s`` (s UTC since 1970).

    Not a historic TLE: it is built from the published orbit (a = 6977.6 km,
    e = 0.01254, i = 81.7 deg, 14.895 rev/day, NORAD 22012, COSPAR 1992-038A).
    The orientation (RAAN, argument of perigee, mean anomaly at epoch) and the
    drag term B* (1/Earth radii) are free parameters.  The epoch is rounded to
    the TLE's 1e-8 day (0.9 ms); read the exact one back from ``Tle.epoch_t_s``.
    """
    for label, value, lo, hi in (
        ("inclination_deg", inclination_deg, 0.0, 180.0),
        ("eccentricity", eccentricity, 0.0, 0.9999999),
        ("mean_motion_rev_per_day", mean_motion_rev_per_day, 0.5, 17.0),
    ):
        if not lo <= value <= hi:
            raise CoreError(f"{label}: expected {lo}..{hi}, got {value}")
    year_a, doy_a, sod_a = ydoy_from_utc(epoch_t_s)
    year = int(year_a[0])
    if not 1957 <= year <= 2056:
        raise CoreError(f"epoch_t_s: TLE epochs cover 1957..2056, got year {year}")
    day = float(doy_a[0]) + float(sod_a[0]) / SECONDS_PER_DAY
    epoch = f"{year % 100:02d}{day:012.8f}"
    if len(epoch) != 14:  # day rounded up to 1000.0 cannot happen (doy <= 366)
        raise CoreError(f"epoch_t_s: cannot format day {day}")
    line1 = (
        f"1 {SAMPEX_NORAD_ID:05d}U 92038A   {epoch}  .00000000  00000+0 "
        f"{_tle_exp(bstar_per_earth_radius, name='bstar_per_earth_radius')} 0  999"
    )
    ecc7 = f"{round(eccentricity * 1e7):07d}"
    line2 = (
        f"2 {SAMPEX_NORAD_ID:05d} {inclination_deg:8.4f} {raan_deg % 360.0:8.4f} {ecc7} "
        f"{argp_deg % 360.0:8.4f} {mean_anomaly_deg % 360.0:8.4f} "
        f"{mean_motion_rev_per_day:11.8f}{1:5d}"
    )
    line1 += str(tle_checksum(line1))
    line2 += str(tle_checksum(line2))
    return Tle(name=name, line1=line1, line2=line2)


@functools.lru_cache(maxsize=32)
def _satrec_array(tle: Tle) -> SatrecArray:
    return SatrecArray([Satrec.twoline2rv(tle.line1, tle.line2, WGS72)])


def format_tle_epoch_iso(t_s: float) -> str:
    """ISO-8601 UTC text of ``t_s`` to the millisecond (for messages)."""
    return str(np.datetime64(round(t_s * 1000.0), "ms")) + "Z"


def propagate(tle: Tle, t_s: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """SGP4 state at ``t_s`` (N,): ``(r_gei_m (N, 3), v_gei_mps (N, 3))`` in TEME.

    Uses ``sgp4.api.SatrecArray.sgp4`` (WGS-72 constants, as SGP4 is defined).
    TEME is the project's GEI of date.  Raises :class:`EphemerisError` naming the
    first failing time and the sgp4 error code and meaning (e.g. 6 = decayed).
    """
    t = as_time_stack(t_s)
    day = np.floor(t / SECONDS_PER_DAY)
    jd = JD_UNIX_EPOCH + day
    fr = (t - day * SECONDS_PER_DAY) / SECONDS_PER_DAY
    err, r_km, v_kmps = _satrec_array(tle).sgp4(jd, fr)
    if np.any(err):
        i = int(np.flatnonzero(err[0])[0])
        code = int(err[0, i])
        raise EphemerisError(
            f"propagate {tle.name!r}: sgp4 error {code} "
            f"({SGP4_ERRORS.get(code, 'unknown')}) at t_s={t[i]:.3f} "
            f"({format_tle_epoch_iso(float(t[i]))}), index {i} of {t.size}"
        )
    r: FloatArray = np.ascontiguousarray(r_km[0], dtype=np.float64) * 1000.0
    v: FloatArray = np.ascontiguousarray(v_kmps[0], dtype=np.float64) * 1000.0
    return r, v


def in_track_offset(tle: Tle, t_s: ArrayLike, *, offset_s: float) -> tuple[FloatArray, FloatArray]:
    """State displaced along the orbit by a time offset (seed 000 Appendix B).

    Drag mostly moves a satellite in-track, so an ephemeris error is modelled as
    a time shift along the same orbit: returns ``propagate(tle, t_s + offset_s)``
    (positive ``offset_s`` puts the spacecraft ahead of the element set).
    """
    return propagate(tle, as_time_stack(t_s) + float(offset_s))


# ------------------------------------------------------------------- rotations


def _rotate_z(v: FloatArray, angle: FloatArray) -> FloatArray:
    """Components of ``v`` in a frame rotated by ``angle`` (rad) about Z: R3(angle) v."""
    c = np.cos(angle)
    s = np.sin(angle)
    out = np.empty_like(v)
    out[:, 0] = c * v[:, 0] + s * v[:, 1]
    out[:, 1] = -s * v[:, 0] + c * v[:, 1]
    out[:, 2] = v[:, 2]
    return out


def _stack_and_times(v: ArrayLike, t_s: ArrayLike, name: str) -> tuple[FloatArray, FloatArray]:
    vec = as_vector_stack(v, name=name)
    t = as_time_stack(t_s)
    if t.size == 1 and vec.shape[0] > 1:
        t = np.full(vec.shape[0], t[0])
    if vec.shape[0] == 1 and t.size > 1:
        vec = np.repeat(vec, t.size, axis=0)
    if t.size != vec.shape[0]:
        raise CoreError(f"{name}: {vec.shape[0]} vectors but {t.size} times in t_s")
    return vec, t


def gei_to_geo(v_gei: ArrayLike, t_s: ArrayLike) -> FloatArray:
    """Rotate vectors (N, 3) from GEI (TEME) to GEO (Earth-fixed) by GMST about Z.

    For positions and directions.  Velocities need the transport term too
    (v_geo = R v_gei - omega_earth x r_geo), which this does not add.
    """
    v, t = _stack_and_times(v_gei, t_s, "v_gei")
    return _rotate_z(v, gmst_rad(t))


def geo_to_gei(v_geo: ArrayLike, t_s: ArrayLike) -> FloatArray:
    """Inverse of :func:`gei_to_geo` (rotation by -GMST about Z)."""
    v, t = _stack_and_times(v_geo, t_s, "v_geo")
    return _rotate_z(v, -gmst_rad(t))


# -------------------------------------------------------------------- geodetic


def geodetic_from_geo(r_geo_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """WGS-84 geodetic (lat_rad, lon_rad east in (-pi, pi], alt_m) of Earth-fixed points.

    Bowring's formula iterated to convergence (sub-micrometre after 3 passes for
    any point outside the core); exact at the poles and on the equator.
    """
    r = as_vector_stack(r_geo_m, name="r_geo_m")
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lon = np.where(lon <= -np.pi, np.pi, lon)
    a, b, e2, ep2 = WGS84_A_M, _WGS84_B_M, WGS84_E2, _WGS84_EP2
    beta = np.arctan2(a * z, b * p)
    lat = np.arctan2(z + ep2 * b * np.sin(beta) ** 3, p - e2 * a * np.cos(beta) ** 3)
    for _ in range(4):
        beta = np.arctan2((1.0 - WGS84_F) * np.sin(lat), np.cos(lat))
        lat = np.arctan2(z + ep2 * b * np.sin(beta) ** 3, p - e2 * a * np.cos(beta) ** 3)
    sl = np.sin(lat)
    alt = p * np.cos(lat) + z * sl - a * np.sqrt(1.0 - e2 * sl * sl)
    return lat, lon, alt


def geo_from_geodetic(lat_rad: ArrayLike, lon_rad: ArrayLike, alt_m: ArrayLike) -> FloatArray:
    """Earth-fixed position (N, 3) m of WGS-84 geodetic latitude, east longitude, height."""
    lat, lon, alt = (np.atleast_1d(np.asarray(x, dtype=np.float64)) for x in (lat_rad, lon_rad, alt_m))
    lat, lon, alt = np.broadcast_arrays(lat, lon, alt)
    sl, cl = np.sin(lat), np.cos(lat)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sl * sl)
    out = np.empty((*lat.shape, 3))
    out[:, 0] = (n + alt) * cl * np.cos(lon)
    out[:, 1] = (n + alt) * cl * np.sin(lon)
    out[:, 2] = (n * (1.0 - WGS84_E2) + alt) * sl
    return out


def geodetic_from_gei(r_gei_m: ArrayLike, t_s: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """WGS-84 geodetic (lat_rad, lon_rad east in (-pi, pi], alt_m), each (N,), of GEI points."""
    return geodetic_from_geo(gei_to_geo(r_gei_m, t_s))


def gei_from_geodetic(lat_rad: ArrayLike, lon_rad: ArrayLike, alt_m: ArrayLike, t_s: ArrayLike) -> FloatArray:
    """GEI (TEME) position (N, 3) m of WGS-84 geodetic coordinates at ``t_s``."""
    return geo_to_gei(geo_from_geodetic(lat_rad, lon_rad, alt_m), t_s)


# ------------------------------------------------------------------ local axes


def local_vertical_gei(r_gei_m: ArrayLike, *, geodetic: bool = False) -> FloatArray:
    """Unit local vertical (N, 3) in GEI at positions ``r_gei_m`` (N, 3).

    Default: radial outward (geocentric zenith; DESIGN section 3 "zenith").
    ``geodetic=True``: the outward WGS-84 ellipsoid normal.  Neither depends on
    the time, since GEI and GEO share the Z axis.
    """
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    if not geodetic:
        out: FloatArray = r / np.linalg.norm(r, axis=1, keepdims=True)
        return out
    lat, _, _ = geodetic_from_geo(r)  # latitude is invariant under rotation about Z
    p = np.hypot(r[:, 0], r[:, 1])
    cos_az = np.divide(r[:, 0], p, out=np.ones_like(p), where=p > 0)
    sin_az = np.divide(r[:, 1], p, out=np.zeros_like(p), where=p > 0)
    up = np.empty_like(r)
    up[:, 0] = np.cos(lat) * cos_az
    up[:, 1] = np.cos(lat) * sin_az
    up[:, 2] = np.sin(lat)
    return up


def north_east_gei(
    r_gei_m: ArrayLike, t_s: ArrayLike | None = None, *, geodetic: bool = False
) -> tuple[FloatArray, FloatArray]:
    """Unit geographic (north, east), each (N, 3) in GEI, at positions ``r_gei_m``.

    East = Z x r / |Z x r|; north = up x east, with up from
    :func:`local_vertical_gei` (radial by default, so north is horizontal in the
    plane normal to the radius; ``geodetic=True`` gives the ellipsoidal frame).
    ``t_s`` is accepted for symmetry with the other GEI functions but not
    needed: Earth rotation is about Z, which leaves these axes unchanged.
    Undefined (NaN) exactly on the Z axis.
    """
    del t_s
    r = as_vector_stack(r_gei_m, name="r_gei_m")
    up = local_vertical_gei(r, geodetic=geodetic)
    east = np.zeros_like(r)
    east[:, 0] = -r[:, 1]
    east[:, 1] = r[:, 0]
    p = np.hypot(r[:, 0], r[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        east = east / p[:, np.newaxis]
    north: FloatArray = np.cross(up, east)
    return north, east
