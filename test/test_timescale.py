"""Time scales: year/day/second <-> t_s, Julian date, decimal year, GMST."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pytest
from sgp4.propagation import gstime

from sampex_att_ros.core.astro.timescale import (
    day_start,
    decimal_year,
    gmst_rad,
    julian_date,
    utc_from_ydoy,
    ydoy_from_utc,
)
from sampex_att_ros.core.errors import TimeError

UTC = dt.UTC


def _posix(*args: int) -> float:
    return dt.datetime(*args, tzinfo=UTC).timestamp()


def test_utc_from_ydoy_known_dates() -> None:
    # SAMPEX launch day 1992-07-03 is day 185 of the leap year 1992.
    t = utc_from_ydoy([1992, 1996, 2012, 1970], [185, 366, 318, 1], [0.0, 86399.5, 3600.25, 0.0])
    expected = [
        _posix(1992, 7, 3),
        _posix(1996, 12, 31) + 86399.5,
        _posix(2012, 11, 13) + 3600.25,
        0.0,
    ]
    np.testing.assert_array_equal(t, expected)


def test_ydoy_round_trip_random_times() -> None:
    rng = np.random.default_rng(3)
    t = rng.uniform(_posix(1990, 1, 1), _posix(2015, 1, 1), 2000)
    year, doy, sod = ydoy_from_utc(t)
    for k in range(0, 2000, 97):
        d = dt.datetime.fromtimestamp(t[k], tz=UTC)
        assert (year[k], doy[k]) == (d.year, d.timetuple().tm_yday)
    assert np.all((sod >= 0.0) & (sod < 86400.0))
    np.testing.assert_allclose(utc_from_ydoy(year, doy, sod), t, rtol=0, atol=1e-6)


def test_utc_from_ydoy_broadcasts_scalar_year() -> None:
    t = utc_from_ydoy(1992, 185, np.arange(3) * 6.0)
    np.testing.assert_array_equal(np.diff(t), [6.0, 6.0])


@pytest.mark.parametrize(
    ("year", "doy", "sod", "field"),
    [
        (1993, 366, 0.0, "doy"),  # 1993 is not a leap year
        (1992, 0, 0.0, "doy"),
        (1992, 10, -1.0, "sod"),
        (1992, 10, 86401.0, "sod"),
        (1992.5, 10, 0.0, "year"),
        (1850, 10, 0.0, "year"),
    ],
)
def test_utc_from_ydoy_rejects_bad_fields(year: float, doy: int, sod: float, field: str) -> None:
    with pytest.raises(TimeError, match=field):
        utc_from_ydoy(year, doy, sod)


def test_non_finite_t_s_is_rejected() -> None:
    with pytest.raises(TimeError, match="t_s"):
        julian_date([0.0, np.nan])


def test_julian_date_j2000_and_unix_epoch() -> None:
    np.testing.assert_allclose(julian_date([0.0, _posix(2000, 1, 1, 12)]), [2440587.5, 2451545.0])


def test_decimal_year_and_day_start() -> None:
    t = utc_from_ydoy([1992, 1993, 1992], [184, 1, 1], [0.0, 0.0, 43200.0])
    # 183 of the 366 days of 1992 elapsed at the start of day 184: exactly mid-year.
    np.testing.assert_allclose(decimal_year(t), [1992.5, 1993.0, 1992.0 + 0.5 / 366.0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(day_start(t + 123.0), t - np.array([0.0, 0.0, 43200.0]))


def test_gmst_vallado_example_3_5() -> None:
    # Vallado, Fundamentals of Astrodynamics and Applications, example 3-5:
    # 1992-08-20 12:14:00 UT1 -> GMST = 152.578788 deg.
    t = _posix(1992, 8, 20, 12, 14)
    assert np.degrees(gmst_rad(t)[0]) == pytest.approx(152.578788, abs=2e-6)


def test_gmst_matches_sgp4_gstime() -> None:
    rng = np.random.default_rng(11)
    t = rng.uniform(_posix(1992, 1, 1), _posix(2013, 1, 1), 50)
    ours = gmst_rad(t)
    theirs = np.array([gstime(jd) for jd in julian_date(t)])
    diff = np.angle(np.exp(1j * (ours - theirs)))
    # julian_date carries ~40 us of rounding: 3e-9 rad of Earth rotation.
    assert np.max(np.abs(diff)) < 1e-8
    assert np.all((ours >= 0.0) & (ours < 2.0 * np.pi))
