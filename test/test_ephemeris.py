"""Orbit: synthetic SAMPEX TLE, SGP4 propagation, GEI <-> GEO, geodetic, local axes."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from ppigrf import ppigrf as ppigrf_module
from sgp4.api import WGS72, Satrec

from sampex_att_ros.core.astro.ephemeris import (
    SAMPEX_ECCENTRICITY,
    SAMPEX_MEAN_MOTION_REV_PER_DAY,
    SAMPEX_SEMI_MAJOR_AXIS_M,
    WGS84_A_M,
    WGS84_F,
    Tle,
    gei_from_geodetic,
    gei_to_geo,
    geo_from_geodetic,
    geo_to_gei,
    geodetic_from_gei,
    geodetic_from_geo,
    in_track_offset,
    local_vertical_gei,
    north_east_gei,
    propagate,
    synthetic_sampex_tle,
    tle_checksum,
)
from sampex_att_ros.core.astro.timescale import gmst_rad, julian_date, utc_from_ydoy
from sampex_att_ros.core.errors import CoreError, EphemerisError, TleError

T0 = float(utc_from_ydoy(1992, 185, 0.0)[0])  # launch day
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)


@pytest.fixture(scope="module")
def tle() -> Tle:
    return synthetic_sampex_tle(T0 + 1234.5, raan_deg=40.0, argp_deg=90.0, mean_anomaly_deg=10.0)


@pytest.fixture(scope="module")
def day(tle: Tle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = T0 + np.arange(0.0, 86400.0, 6.0)
    r, v = propagate(tle, t)
    return t, r, v


# ----------------------------------------------------------------- TLE text


def test_synthetic_tle_is_labelled_and_well_formed(tle: Tle) -> None:
    assert "SYNTHETIC" in tle.name
    for number, line in ((1, tle.line1), (2, tle.line2)):
        assert len(line) == 69 and line[0] == str(number)
        assert int(line[68]) == tle_checksum(line)
    assert tle.line1[2:7] == tle.line2[2:7] == "22012"
    assert tle.epoch_t_s == pytest.approx(T0 + 1234.5, abs=1e-3)
    assert tle.mean_motion_rev_per_day == SAMPEX_MEAN_MOTION_REV_PER_DAY
    assert tle.eccentricity == pytest.approx(SAMPEX_ECCENTRICITY)
    sat = Satrec.twoline2rv(tle.line1, tle.line2, WGS72)
    assert np.degrees(sat.inclo) == pytest.approx(81.7)
    assert np.degrees(sat.nodeo) == pytest.approx(40.0)
    assert np.degrees(sat.argpo) == pytest.approx(90.0)
    assert np.degrees(sat.mo) == pytest.approx(10.0)
    assert sat.bstar == pytest.approx(1e-5)


def test_tle_round_trips_through_its_own_validation(tle: Tle) -> None:
    again = Tle(name="x", line1=tle.line1 + "  ", line2=tle.line2)
    assert again.line1 == tle.line1
    # a real-format element set (negative drag terms) passes: the classic ISS example
    iss = Tle(
        name="ISS",
        line1="1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
        line2="2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537",
    )
    assert iss.inclination_deg == pytest.approx(51.6416)
    assert iss.epoch_t_s == pytest.approx(utc_from_ydoy(2008, 264, 0.51782528 * 86400.0)[0], abs=1e-3)


def _replace(line: str, col: int, ch: str) -> str:
    return line[:col] + ch + line[col + 1 :]


def test_bad_checksum_names_the_line(tle: Tle) -> None:
    bad = _replace(tle.line1, 68, str((int(tle.line1[68]) + 1) % 10))
    with pytest.raises(TleError, match=r"line 1.*checksum"):
        Tle(name="bad", line1=bad, line2=tle.line2)
    # a changed digit in the body also breaks the checksum
    body = _replace(tle.line2, 10, str((int(tle.line2[10]) + 1) % 10))
    with pytest.raises(TleError, match=r"line 2.*checksum"):
        Tle(name="bad", line1=tle.line1, line2=body)


def test_wrong_length_names_the_line(tle: Tle) -> None:
    with pytest.raises(TleError, match=r"line 2.*69 characters"):
        Tle(name="short", line1=tle.line1, line2=tle.line2[:60])


def test_garbage_and_swapped_lines_are_rejected(tle: Tle) -> None:
    with pytest.raises(TleError, match="line 1"):
        Tle(name="garbage", line1="hello world", line2=tle.line2)
    with pytest.raises(TleError, match=r"line 1.*start with '1 '"):
        Tle(name="swapped", line1=tle.line2, line2=tle.line1)
    # garbage inside a field, with a valid checksum: named line and field
    junk = tle.line2[:8] + "abcdefgh" + tle.line2[16:68]
    junk += str(tle_checksum(junk))
    with pytest.raises(TleError, match=r"line 2: inclination"):
        Tle(name="junk", line1=tle.line1, line2=junk)
    junk = tle.line1[:53] + "  1e-4xy" + tle.line1[61:68]
    junk += str(tle_checksum(junk))
    with pytest.raises(TleError, match=r"line 1: B\*"):
        Tle(name="junk", line1=junk, line2=tle.line2)
    other = tle.line2[:2] + "22013" + tle.line2[7:68]
    other += str(tle_checksum(other))
    with pytest.raises(TleError, match="satellite number"):
        Tle(name="mixed", line1=tle.line1, line2=other)


# ---------------------------------------------------------------- the orbit


def test_published_perigee_apogee_from_elements() -> None:
    perigee_km = (SAMPEX_SEMI_MAJOR_AXIS_M * (1 - SAMPEX_ECCENTRICITY) - WGS84_A_M) / 1e3
    apogee_km = (SAMPEX_SEMI_MAJOR_AXIS_M * (1 + SAMPEX_ECCENTRICITY) - WGS84_A_M) / 1e3
    assert perigee_km == pytest.approx(512.0, abs=1.0)
    assert apogee_km == pytest.approx(687.0, abs=1.0)
    # a and the mean motion are the same orbit: n = sqrt(mu / a^3)
    mu = 3.986004418e14
    period_s = 2 * np.pi * np.sqrt(SAMPEX_SEMI_MAJOR_AXIS_M**3 / mu)
    assert period_s == pytest.approx(86400.0 / SAMPEX_MEAN_MOTION_REV_PER_DAY, rel=1e-3)


def test_sgp4_orbit_altitudes_match_elements(tle: Tle, day: tuple[np.ndarray, ...]) -> None:
    sat = Satrec.twoline2rv(tle.line1, tle.line2, WGS72)
    assert sat.altp * sat.radiusearthkm == pytest.approx(512.0, abs=4.0)
    assert sat.alta * sat.radiusearthkm == pytest.approx(687.0, abs=4.0)
    _, r, _ = day
    height_km = (np.linalg.norm(r, axis=1) - WGS84_A_M) / 1e3
    # The osculating radius adds J2 short-period terms, (3/4) J2 Re^2/a sin^2(i) cos(2u)
    # ~ 5 km, plus the mean-to-osculating offset: allow 10 km.
    assert height_km.min() == pytest.approx(512.0, abs=10.0)
    assert height_km.max() == pytest.approx(687.0, abs=10.0)
    assert np.mean(np.linalg.norm(r, axis=1)) == pytest.approx(SAMPEX_SEMI_MAJOR_AXIS_M, abs=10e3)


def test_sgp4_period_matches_tle_mean_motion(day: tuple[np.ndarray, ...]) -> None:
    t, r, v = day
    z = r[:, 2]
    up = np.flatnonzero((z[:-1] < 0.0) & (z[1:] >= 0.0))
    # ascending-node times by linear interpolation between samples
    t_node = t[up] - z[up] * (t[up + 1] - t[up]) / (z[up + 1] - z[up])
    nodal_period = np.mean(np.diff(t_node))
    assert nodal_period == pytest.approx(86400.0 / 14.895, rel=5e-3)
    assert len(t_node) in (14, 15)
    speed = np.linalg.norm(v, axis=1)
    assert 7.0e3 < speed.min() < speed.max() < 7.8e3
    # inclination from the angular momentum
    h = np.cross(r, v)
    inc = np.degrees(np.arccos(h[:, 2] / np.linalg.norm(h, axis=1)))
    np.testing.assert_allclose(inc, 81.7, atol=0.1)


def test_propagate_equals_single_satrec_calls(tle: Tle) -> None:
    sat = Satrec.twoline2rv(tle.line1, tle.line2, WGS72)
    t = T0 + np.array([0.0, 100.5, 4000.0, 86399.0])
    r, v = propagate(tle, t)
    for k, tk in enumerate(t):
        jd = np.floor(tk / 86400.0) + 2440587.5
        err, rk, vk = sat.sgp4(jd, (tk % 86400.0) / 86400.0)
        assert err == 0
        np.testing.assert_allclose(r[k], np.array(rk) * 1e3, atol=1e-6)
        np.testing.assert_allclose(v[k], np.array(vk) * 1e3, atol=1e-9)


def test_decay_raises_ephemeris_error_naming_time_and_code() -> None:
    tle = synthetic_sampex_tle(T0, bstar_per_earth_radius=0.05)
    t = T0 + np.arange(0.0, 200.0) * 86400.0
    with pytest.raises(EphemerisError, match=r"sgp4 error 6 .*decayed.*t_s=.*19\d\d-\d\d-\d\dT"):
        propagate(tle, t)


def test_in_track_offset_moves_along_velocity(tle: Tle) -> None:
    t = T0 + np.arange(0.0, 6000.0, 500.0)
    r, v = propagate(tle, t)
    r2, _ = in_track_offset(tle, t, offset_s=5.0)
    np.testing.assert_array_equal(r2, propagate(tle, t + 5.0)[0])
    d = r2 - r
    along = np.einsum("ij,ij->i", d, v) / np.linalg.norm(v, axis=1)
    np.testing.assert_allclose(along, 5.0 * np.linalg.norm(v, axis=1), rtol=1e-3)


# --------------------------------------------------------------- rotations


def test_gei_geo_rotation_matches_skyfield_teme_to_itrf(tle: Tle) -> None:
    sgp4lib = pytest.importorskip("skyfield.sgp4lib")
    t = T0 + np.array([0.0, 3333.0, 50000.0, 86000.0])
    r, v = propagate(tle, t)
    ours = gei_to_geo(r, t)
    jd = julian_date(t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref, _ = sgp4lib.TEME_to_ITRF(jd, r.T / 1e3, v.T / 1e3)
    np.testing.assert_allclose(ours, ref.T * 1e3, atol=1e-3)  # mm
    np.testing.assert_allclose(geo_to_gei(ours, t), r, atol=1e-6)


def test_geo_x_axis_points_at_gmst() -> None:
    t = np.array([T0, T0 + 21600.0])
    x_geo_in_gei = geo_to_gei(np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), t)
    g = gmst_rad(t)
    np.testing.assert_allclose(x_geo_in_gei, np.stack([np.cos(g), np.sin(g), 0 * g], axis=1), atol=1e-15)


# ---------------------------------------------------------------- geodetic


def test_geodetic_known_points_to_mm() -> None:
    pts = np.array(
        [
            [WGS84_A_M, 0.0, 0.0],
            [0.0, WGS84_A_M + 500e3, 0.0],
            [-WGS84_A_M, 0.0, 0.0],
            [0.0, 0.0, WGS84_B_M],
            [0.0, 0.0, -(WGS84_B_M + 600e3)],
        ]
    )
    lat, lon, alt = geodetic_from_geo(pts)
    np.testing.assert_allclose(np.degrees(lat), [0.0, 0.0, 0.0, 90.0, -90.0], atol=1e-12)
    np.testing.assert_allclose(np.degrees(lon[:3]), [0.0, 90.0, 180.0], atol=1e-12)
    assert lon[2] == pytest.approx(np.pi)  # (-pi, pi]: -pi is reported as +pi
    np.testing.assert_allclose(alt, [0.0, 500e3, 0.0, 0.0, 600e3], atol=1e-3)


def test_geodetic_round_trip_to_mm() -> None:
    rng = np.random.default_rng(7)
    n = 5000
    lat = np.arcsin(rng.uniform(-1, 1, n))
    lon = rng.uniform(-np.pi, np.pi, n)
    alt = rng.uniform(-1e3, 2000e3, n)
    lat2, lon2, alt2 = geodetic_from_geo(geo_from_geodetic(lat, lon, alt))
    np.testing.assert_allclose(alt2, alt, atol=1e-3)
    # 1e-10 rad is 0.6 mm on the surface
    np.testing.assert_allclose(lat2, lat, atol=1e-10)
    np.testing.assert_allclose(np.angle(np.exp(1j * (lon2 - lon))), 0.0, atol=1e-10)
    t = T0 + rng.uniform(0, 86400, n)
    r_gei = gei_from_geodetic(lat, lon, alt, t)
    lat3, _, alt3 = geodetic_from_gei(r_gei, t)
    np.testing.assert_allclose(alt3, alt, atol=1e-3)
    np.testing.assert_allclose(lat3, lat, atol=1e-10)


def test_geodetic_agrees_with_ppigrf_geocentric_conversion() -> None:
    # ppigrf's closed-form geodetic -> geocentric (colatitude, radius) is an
    # independent implementation of the same WGS-84 ellipsoid.
    lat_deg = np.array([-80.0, -33.3, 0.0, 12.5, 45.0, 81.7])
    h_km = np.array([600.0, 512.0, 0.0, 687.0, 10.0, 550.0])
    theta_deg, r_km, _, _ = ppigrf_module.geod2geoc(lat_deg, h_km, h_km, h_km)
    p = geo_from_geodetic(np.radians(lat_deg), 0.0, h_km * 1e3)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), r_km * 1e3, atol=1e-3)
    colat = np.degrees(np.arccos(p[:, 2] / np.linalg.norm(p, axis=1)))
    np.testing.assert_allclose(colat, theta_deg, atol=1e-9)


# --------------------------------------------------------------- local axes


def test_local_axes_are_orthonormal_and_geographic(day: tuple[np.ndarray, ...]) -> None:
    t, r, _ = day
    up = local_vertical_gei(r)
    north, east = north_east_gei(r, t)
    for a in (up, north, east):
        np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", up, north), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", up, east), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(east, north), up, atol=1e-12)  # E, N, U right-handed
    np.testing.assert_allclose(east[:, 2], 0.0, atol=1e-15)
    assert np.all(north[:, 2] > 0.0)
    # geographic east in GEO is (-sin lon, cos lon, 0)
    _, lon, _ = geodetic_from_gei(r, t)
    east_geo = gei_to_geo(east, t)
    np.testing.assert_allclose(east_geo, np.stack([-np.sin(lon), np.cos(lon), 0 * lon], axis=1), atol=1e-12)
    # ellipsoidal and radial verticals differ by the geocentric-geodetic latitude difference (< 0.2 deg)
    up_gd = local_vertical_gei(r, geodetic=True)
    ang = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", up, up_gd), -1, 1)))
    assert 0.05 < ang.max() < 0.2
    north_gd, east_gd = north_east_gei(r, geodetic=True)
    np.testing.assert_allclose(np.einsum("ij,ij->i", up_gd, north_gd), 0.0, atol=1e-12)
    np.testing.assert_allclose(east_gd, east, atol=1e-15)


def test_axes_at_a_known_point() -> None:
    north, east = north_east_gei(np.array([7000e3, 0.0, 0.0]))
    np.testing.assert_allclose(north[0], [0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(east[0], [0.0, 1.0, 0.0], atol=1e-15)


def test_time_shapes_must_match() -> None:
    with pytest.raises(CoreError, match="times"):
        gei_to_geo(np.zeros((3, 3)), np.zeros(2))
    # one time broadcasts over many vectors
    assert gei_to_geo(np.ones((4, 3)), T0).shape == (4, 3)
