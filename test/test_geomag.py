"""Geomagnetic field: IGRF truth against ppigrf and published values; the onboard model."""

from __future__ import annotations

import datetime as dt

import numpy as np
import ppigrf
import pytest

from sampex_att_ros.core.astro.ephemeris import (
    gei_from_geodetic,
    gei_to_geo,
    local_vertical_gei,
    north_east_gei,
    propagate,
    synthetic_sampex_tle,
)
from sampex_att_ros.core.astro.geomag import OnboardFieldModel, field_error_nT, igrf_gei
from sampex_att_ros.core.astro.timescale import utc_from_ydoy
from sampex_att_ros.core.errors import FieldModelError

UTC = dt.UTC


def _enu_nT(b_gei_T: np.ndarray, r_gei_m: np.ndarray) -> np.ndarray:
    """(east, north, up) nT of GEI vectors in the geodetic local frame."""
    up = local_vertical_gei(r_gei_m, geodetic=True)
    north, east = north_east_gei(r_gei_m, geodetic=True)
    return np.stack([np.einsum("ij,ij->i", b_gei_T, a) for a in (east, north, up)], axis=1) * 1e9


def _ppigrf_enu(lon_deg: float, lat_deg: float, h_km: float, when: dt.datetime) -> np.ndarray:
    be, bn, bu = ppigrf.igrf(lon_deg, lat_deg, h_km, when.replace(tzinfo=None))
    return np.array([np.asarray(be).item(), np.asarray(bn).item(), np.asarray(bu).item()])


# (lat deg, lon deg east, height km, date)
REFERENCE_POINTS = [
    (0.0, 0.0, 600.0, dt.datetime(1992, 7, 3, 12, 0, tzinfo=UTC)),
    (65.0, 85.0, 0.0, dt.datetime(2010, 7, 12, tzinfo=UTC)),
    (-70.5, -120.3, 520.0, dt.datetime(1996, 5, 8, 6, 30, tzinfo=UTC)),
    (81.0, 10.0, 690.0, dt.datetime(2004, 6, 30, 23, 59, tzinfo=UTC)),
    (-30.0, -45.0, 550.0, dt.datetime(1994, 12, 31, 18, 0, tzinfo=UTC)),  # South Atlantic anomaly
    (33.3, 179.9, 300.0, dt.datetime(2012, 11, 13, tzinfo=UTC)),  # re-entry day
    (10.0, -75.0, 650.0, dt.datetime(1995, 1, 1, 0, 0, 1, tzinfo=UTC)),  # just after an epoch
]


def test_igrf_gei_equals_ppigrf_at_reference_points() -> None:
    lat = np.radians([p[0] for p in REFERENCE_POINTS])
    lon = np.radians([p[1] for p in REFERENCE_POINTS])
    alt = np.array([p[2] for p in REFERENCE_POINTS]) * 1e3
    t = np.array([p[3].timestamp() for p in REFERENCE_POINTS])
    r = gei_from_geodetic(lat, lon, alt, t)
    ours = _enu_nT(igrf_gei(r, t), r)  # one call, many dates and epoch intervals
    for k, (la, lo, h, when) in enumerate(REFERENCE_POINTS):
        ref = _ppigrf_enu(lo, la, h, when)
        assert np.max(np.abs(ours[k] - ref)) < 1e-6 * np.linalg.norm(ref), (la, lo, h, when)


def test_igrf_gei_time_interpolation_is_exact_inside_a_day() -> None:
    # points spread over one day: each point's own date, not a day average
    when = [dt.datetime(1999, 3, 1, tzinfo=UTC) + dt.timedelta(hours=h) for h in (0.0, 7.3, 23.9)]
    t = np.array([w.timestamp() for w in when])
    lat, lon, alt = np.radians([20.0, 20.0, 20.0]), np.radians([30.0, 30.0, 30.0]), np.full(3, 600e3)
    r = gei_from_geodetic(lat, lon, alt, t)
    ours = _enu_nT(igrf_gei(r, t), r)
    for k, w in enumerate(when):
        np.testing.assert_allclose(ours[k], _ppigrf_enu(30.0, 20.0, 600.0, w), rtol=0, atol=1e-7 * 5e4)


def test_igrf_matches_published_calculator_values() -> None:
    # Total intensity F (nT) from the British Geological Survey's IGRF-13 online
    # calculator ("The IGRF Model (13th Generation)"), as quoted in the
    # PointlessWaymarks SpatialTools test suite: Mount Kosciuszko 1990-01-01
    # (lat -36.455833, lon 148.263611, 2230 m): F = 59375, X = 22292, Y = 4894,
    # Z = -54813; Rincon Peak 2001-01-01 (32.119743, -110.523021, 2580 m):
    # F = 48531.  Also the IAGA igrf13syn program at 2010-07-12, (65 N, 85 E, 0 km):
    # F = 60444.284 (test suite of the space-physics 'igrf' package).
    cases = [
        (-36.455833, 148.263611, 2230.0, dt.datetime(1990, 1, 1, tzinfo=UTC), 59375.0),
        (32.119743, -110.523021, 2580.0, dt.datetime(2001, 1, 1, tzinfo=UTC), 48531.0),
        (65.0, 85.0, 0.0, dt.datetime(2010, 7, 12, tzinfo=UTC), 60444.284),
    ]
    for la, lo, h_m, when, total in cases:
        t = when.timestamp()
        r = gei_from_geodetic(np.radians(la), np.radians(lo), h_m, t)
        b = igrf_gei(r, t)
        assert np.linalg.norm(b) * 1e9 == pytest.approx(total, abs=10.0), (la, lo, when)
    # Kosciuszko components: north, east, down (= -up)
    t = cases[0][3].timestamp()
    r = gei_from_geodetic(np.radians(cases[0][0]), np.radians(cases[0][1]), cases[0][2], t)
    e, n, u = _enu_nT(igrf_gei(r, t), r)[0]
    np.testing.assert_allclose([n, e, -u], [22292.0, 4894.0, -54813.0], atol=10.0)


def test_igrf_along_orbit_is_leo_sized_and_smooth() -> None:
    t0 = float(utc_from_ydoy(1992, 185, 0.0)[0])
    t = t0 + np.arange(0.0, 86400.0, 6.0)
    r, _ = propagate(synthetic_sampex_tle(t0), t)
    b = np.linalg.norm(igrf_gei(r, t), axis=1) * 1e9
    assert 15000.0 < b.min() < 25000.0  # South Atlantic anomaly at ~600 km
    assert 40000.0 < b.max() < 55000.0  # polar caps
    assert np.max(np.abs(np.diff(b))) < 400.0  # 6 s apart: ~45 km of track


def test_igrf_rejects_dates_outside_coefficients() -> None:
    r = np.array([7000e3, 0.0, 0.0])
    with pytest.raises(FieldModelError, match="2031-01-01"):
        igrf_gei(r, dt.datetime(2031, 1, 1, tzinfo=UTC).timestamp())
    with pytest.raises(FieldModelError, match="1899"):
        igrf_gei(r, dt.datetime(1899, 6, 1, tzinfo=UTC).timestamp())
    igrf_gei(r, dt.datetime(2030, 1, 1, tzinfo=UTC).timestamp())  # the end point itself is inside


# ----------------------------------------------------------- onboard model


@pytest.fixture(scope="module")
def orbit_1992() -> tuple[np.ndarray, np.ndarray]:
    t0 = float(utc_from_ydoy(1992, 185, 0.0)[0])
    t = t0 + np.arange(0.0, 86400.0, 30.0)
    r, _ = propagate(synthetic_sampex_tle(t0, raan_deg=100.0), t)
    return t, r


def test_onboard_at_1990_full_degree_equals_dgrf1990(orbit_1992: tuple[np.ndarray, np.ndarray]) -> None:
    _, r = orbit_1992
    t1990 = np.full(r.shape[0], dt.datetime(1990, 1, 1, tzinfo=UTC).timestamp())
    onboard = OnboardFieldModel(degree=13).field_gei(r, t1990)
    truth = igrf_gei(r, t1990)
    assert np.max(np.linalg.norm(onboard - truth, axis=1) / np.linalg.norm(truth, axis=1)) < 1e-6
    # and directly against ppigrf's geocentric routine at a few of the points
    for k in (0, 500, 2000):
        rad = np.linalg.norm(r[k])
        # GEO longitude = GEI azimuth - GMST; compare magnitudes (rotation-free)
        colat = np.degrees(np.arccos(r[k, 2] / rad))
        geo = gei_to_geo(r[k], t1990[k])[0]
        lon = np.degrees(np.arctan2(geo[1], geo[0]))
        br, bt, bp = ppigrf.igrf_gc(rad / 1e3, colat, lon, dt.datetime(1990, 1, 1))
        ref = np.sqrt(br**2 + bt**2 + bp**2).item()
        assert np.linalg.norm(onboard[k]) * 1e9 == pytest.approx(ref, rel=1e-6)


def test_onboard_degree_10_equals_13_at_1990() -> None:
    # DGRF1985 and DGRF1990 stop at degree 10
    r = np.array([[6978e3, 100e3, 2000e3]])
    t = dt.datetime(1993, 5, 1, tzinfo=UTC).timestamp()
    np.testing.assert_allclose(
        OnboardFieldModel(degree=10).field_gei(r, t), OnboardFieldModel(degree=13).field_gei(r, t), rtol=1e-12
    )


def test_onboard_error_in_1992_is_realistic(orbit_1992: tuple[np.ndarray, np.ndarray]) -> None:
    t, r = orbit_1992
    err = field_error_nT(OnboardFieldModel(), r, t)
    # 2.5 years of secular-variation error at LEO: tens of nT, peaks ~100-200 nT
    assert 5.0 < np.median(err) < 100.0
    assert 30.0 < err.max() < 300.0
    # lower degree -> larger error (degree 6 drops thousands of nT of crustal/core detail)
    err6 = field_error_nT(OnboardFieldModel(degree=6), r, t)
    assert np.median(err6) > 3 * np.median(err)


def test_onboard_drifts_from_truth_over_the_mission(orbit_1992: tuple[np.ndarray, np.ndarray]) -> None:
    _, r = orbit_1992
    meds = []
    for year in (1991, 1996, 2002):
        t = np.full(r.shape[0], dt.datetime(year, 7, 1, tzinfo=UTC).timestamp())
        meds.append(np.median(field_error_nT(OnboardFieldModel(), r, t)))
    assert meds[0] < meds[1] < meds[2]
    assert meds[2] > 100.0  # ~150 nT median by 2002


def test_onboard_secular_variation_is_the_1985_1990_rate() -> None:
    m = OnboardFieldModel()
    g90, _ = m.coefficients(1990.0)
    g95, _ = m.coefficients(1995.0)
    g85, _ = m.coefficients(1985.0)
    # first Gauss coefficient g10: DGRF1985 -29873, DGRF1990 -29775 nT
    assert g90[0] == -29775.0
    assert g85[0] == pytest.approx(-29873.0)
    assert g95[0] == pytest.approx(-29775.0 + 98.0)


def test_onboard_rejects_bad_dates_and_parameters() -> None:
    r = np.array([7000e3, 0.0, 0.0])
    with pytest.raises(FieldModelError, match=r"1980-06-01.*year 1980"):
        OnboardFieldModel().field_gei(r, dt.datetime(1980, 6, 1, tzinfo=UTC).timestamp())
    with pytest.raises(FieldModelError, match="2031"):
        OnboardFieldModel().field_gei(r, dt.datetime(2031, 6, 1, tzinfo=UTC).timestamp())
    with pytest.raises(FieldModelError, match="epoch_year"):
        OnboardFieldModel(epoch_year=1991.0)
    with pytest.raises(FieldModelError, match="epoch_year"):
        OnboardFieldModel(epoch_year=1900.0)  # no earlier epoch for its secular variation
    with pytest.raises(FieldModelError, match="degree"):
        OnboardFieldModel(degree=14)
    with pytest.raises(FieldModelError, match="radius"):
        OnboardFieldModel().field_gei(np.array([7000.0, 0.0, 0.0]), 7e8)  # km, not m
