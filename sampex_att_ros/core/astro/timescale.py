"""Time scales: UTC seconds since 1970, mission year/day/second, Julian date, GMST.

``t_s`` is float64 seconds UTC since 1970-01-01 00:00 (POSIX time: every day has
86,400 s, so a leap second is not representable; a second of day in
[86400, 86401) folds onto the first second of the next day).  Mission time in
files is year / day-of-year / second-of-day, as in seed 000 section 3 (PS sets
"first at 0-5 s of day, then every 6 s").

UT1 is taken equal to UTC (|UT1 - UTC| < 0.9 s, i.e. < 4e-3 deg of Earth
rotation); this is the convention used with sgp4's TEME frame here.

All functions are vectorised: scalars or arrays in, float64/int64 arrays out.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sampex_att_ros.core.arrays import FloatArray, IntArray
from sampex_att_ros.core.errors import TimeError

__all__ = [
    "JD_UNIX_EPOCH",
    "SECONDS_PER_DAY",
    "as_time_stack",
    "day_start",
    "decimal_year",
    "gmst_rad",
    "julian_centuries_j2000",
    "julian_date",
    "utc_from_ydoy",
    "ydoy_from_utc",
]


SECONDS_PER_DAY = 86400.0
JD_UNIX_EPOCH = 2440587.5
"""Julian date of 1970-01-01 00:00 UTC."""
_JD_J2000 = 2451545.0


def as_time_stack(t_s: ArrayLike, *, name: str = "t_s") -> FloatArray:
    """Return ``t_s`` as a finite float64 array of shape (N,) (a scalar gives N = 1)."""
    arr = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    if arr.ndim != 1:
        raise TimeError(f"{name}: expected shape (N,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise TimeError(f"{name}: non-finite value at index {bad}")
    return arr


def _days_from_civil_year(year: IntArray) -> IntArray:
    """Days from 1970-01-01 to January 1 of ``year`` (proleptic Gregorian)."""
    y = (year - 1970).astype("timedelta64[Y]")
    days: IntArray = (np.datetime64("1970", "Y") + y).astype("datetime64[D]").astype(np.int64)
    return days


def _is_leap(year: IntArray) -> NDArray[np.bool_]:
    leap: NDArray[np.bool_] = ((year % 4 == 0) & (year % 100 != 0)) | (year % 400 == 0)
    return leap


def utc_from_ydoy(year: ArrayLike, doy: ArrayLike, sod: ArrayLike) -> FloatArray:
    """``t_s`` (N,) from year, day of year (1 = January 1) and UTC second of day.

    Inputs broadcast together.  Raises :class:`TimeError` naming the field for a
    non-integer year/day, a day outside 1..365/366 or a second outside [0, 86401).
    """
    y_f = np.atleast_1d(np.asarray(year, dtype=np.float64))
    d_f = np.atleast_1d(np.asarray(doy, dtype=np.float64))
    s = np.atleast_1d(np.asarray(sod, dtype=np.float64))
    y_f, d_f, s = np.broadcast_arrays(y_f, d_f, s)
    for name, v in (("year", y_f), ("doy", d_f)):
        if not np.all(np.isfinite(v)) or np.any(v != np.round(v)):
            raise TimeError(f"{name}: expected integers, got {v[~(v == np.round(v))][:3]}")
    y = y_f.astype(np.int64)
    d = d_f.astype(np.int64)
    if np.any((y < 1900) | (y > 2099)):
        raise TimeError(f"year: expected 1900..2099, got {y[(y < 1900) | (y > 2099)][:3]}")
    ndays = np.where(_is_leap(y), 366, 365)
    bad_d = (d < 1) | (d > ndays)
    if np.any(bad_d):
        i = int(np.flatnonzero(bad_d)[0])
        raise TimeError(f"doy: expected 1..{ndays[i]} for year {y[i]}, got {d[i]}")
    bad_s = ~np.isfinite(s) | (s < 0.0) | (s >= SECONDS_PER_DAY + 1.0)
    if np.any(bad_s):
        i = int(np.flatnonzero(bad_s)[0])
        raise TimeError(f"sod: expected 0 <= sod < 86401, got {s[i]}")
    days = _days_from_civil_year(y) + (d - 1)
    out: FloatArray = days.astype(np.float64) * SECONDS_PER_DAY + s
    return out


def ydoy_from_utc(t_s: ArrayLike) -> tuple[IntArray, IntArray, FloatArray]:
    """(year, day of year, second of day) arrays of shape (N,) for ``t_s`` (N,)."""
    t = as_time_stack(t_s)
    day_index = np.floor(t / SECONDS_PER_DAY).astype(np.int64)
    sod = t - day_index.astype(np.float64) * SECONDS_PER_DAY
    dt64 = day_index.astype("datetime64[D]")
    year = dt64.astype("datetime64[Y]").astype(np.int64) + 1970
    doy = day_index - _days_from_civil_year(year) + 1
    return year, doy, sod


def day_start(t_s: ArrayLike) -> FloatArray:
    """``t_s`` of 00:00 UTC of the day containing each ``t_s`` (N,)."""
    t = as_time_stack(t_s)
    out: FloatArray = np.floor(t / SECONDS_PER_DAY) * SECONDS_PER_DAY
    return out


def julian_date(t_s: ArrayLike) -> FloatArray:
    """Julian date (UTC) of ``t_s``, shape (N,).

    Resolution is ~40 microseconds near 2000 (float64 of ~2.45e6 days); use
    :func:`julian_centuries_j2000` or split dates where that matters.
    """
    t = as_time_stack(t_s)
    out: FloatArray = JD_UNIX_EPOCH + t / SECONDS_PER_DAY
    return out


def julian_centuries_j2000(t_s: ArrayLike) -> FloatArray:
    """Julian centuries of 36,525 days from J2000.0 (JD 2451545.0), UTC, shape (N,).

    Computed from ``t_s`` directly (no loss of precision through the Julian date).
    """
    t = as_time_stack(t_s)
    out: FloatArray = (t / SECONDS_PER_DAY - (_JD_J2000 - JD_UNIX_EPOCH)) / 36525.0
    return out


def decimal_year(t_s: ArrayLike) -> FloatArray:
    """Decimal year, e.g. 1992.5 is mid-year: year + elapsed fraction of that year."""
    t = as_time_stack(t_s)
    year, _, _ = ydoy_from_utc(t)
    start = _days_from_civil_year(year).astype(np.float64) * SECONDS_PER_DAY
    length = np.where(_is_leap(year), 366.0, 365.0) * SECONDS_PER_DAY
    out: FloatArray = year.astype(np.float64) + (t - start) / length
    return out


def gmst_rad(t_s: ArrayLike) -> FloatArray:
    """Greenwich mean sidereal time (IAU-82), rad in [0, 2 pi), shape (N,).

    GMST = 67310.54841 s + (876600 h + 8640184.812866 s) T + 0.093104 s T^2
    - 6.2e-6 s T^3 with T in Julian centuries of UT1 from J2000 (Vallado,
    "Fundamentals of Astrodynamics", eq. 3-47), UT1 = UTC.  This is the angle
    of the rotation TEME -> PEF used with sgp4 (it equals ``sgp4``'s ``gstime``).
    """
    t = as_time_stack(t_s)
    tu = julian_centuries_j2000(t)
    # Split the large linear term: 876600 h * T = 36525 d * T = days since J2000,
    # i.e. a whole number of turns plus the fraction of the day.
    days = t / SECONDS_PER_DAY - (_JD_J2000 - JD_UNIX_EPOCH)
    frac_day = days - np.floor(days)
    sec = 67310.54841 + frac_day * SECONDS_PER_DAY + (8640184.812866 + (0.093104 - 6.2e-6 * tu) * tu) * tu
    out: FloatArray = np.mod(sec * (2.0 * np.pi / SECONDS_PER_DAY), 2.0 * np.pi)
    return out
