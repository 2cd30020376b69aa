"""Sun direction against skyfield (JPL DE421), and the conical Earth-shadow model."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

from sampex_att_ros.core.astro.eclipse import illumination, in_eclipse
from sampex_att_ros.core.astro.ephemeris import WGS84_A_M, WGS84_F, propagate, synthetic_sampex_tle
from sampex_att_ros.core.astro.sun import (
    ASTRONOMICAL_UNIT_M,
    SUN_RADIUS_M,
    equation_of_equinoxes_rad,
    sun_direction_gei,
    sun_direction_tod,
    sun_distance_m,
)
from sampex_att_ros.core.astro.timescale import utc_from_ydoy
from sampex_att_ros.core.errors import CoreError, TimeError

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # skyfield-data warns that its Earth-orientation file is old
    from skyfield.api import load, load_file
    from skyfield.framelib import true_equator_and_equinox_of_date
    from skyfield.sgp4lib import TEME
    from skyfield_data import get_skyfield_data_path


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)))


@pytest.fixture(scope="module")
def skyfield_sun() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times 1992-2012 and skyfield's apparent geocentric sun (TOD, TEME, distance)."""
    rng = np.random.default_rng(2024)
    years = rng.integers(1992, 2013, 24)
    t_s = utc_from_ydoy(years, rng.integers(1, 366, 24), rng.uniform(0, 86400, 24))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ts = load.timescale(builtin=True)
        eph = load_file(os.path.join(get_skyfield_data_path(), "de421.bsp"))
        t = ts.utc(1970, 1, 1, 0, 0, t_s)
        app = eph["earth"].at(t).observe(eph["sun"]).apparent()
        tod = app.frame_xyz(true_equator_and_equinox_of_date).m.T
        teme = app.frame_xyz(TEME).m.T
        dist = app.distance().m
    return t_s, tod, teme, dist


def test_sun_direction_tod_within_0p01_deg_of_skyfield(skyfield_sun: tuple[np.ndarray, ...]) -> None:
    t_s, tod, _, _ = skyfield_sun
    err = _angle_deg(sun_direction_tod(t_s), tod)
    assert err.max() < 0.01
    np.testing.assert_allclose(np.linalg.norm(sun_direction_tod(t_s), axis=1), 1.0, atol=1e-15)


def test_sun_direction_gei_is_teme_within_0p01_deg(skyfield_sun: tuple[np.ndarray, ...]) -> None:
    t_s, tod, teme, _ = skyfield_sun
    ours = sun_direction_gei(t_s)
    assert _angle_deg(ours, teme).max() < 0.01
    # TEME differs from TOD by the equation of the equinoxes about Z (< 0.005 deg) ...
    tod_vs_teme = _angle_deg(tod, teme)
    assert 0.0 < tod_vs_teme.max() < 0.005
    eqeq = np.degrees(equation_of_equinoxes_rad(t_s))
    assert np.abs(eqeq).max() < 0.005
    # ... and our rotation reproduces skyfield's TOD -> TEME rotation in right ascension.
    ra_shift = np.degrees(np.arctan2(teme[:, 1], teme[:, 0]) - np.arctan2(tod[:, 1], tod[:, 0]))
    np.testing.assert_allclose(-eqeq, np.angle(np.exp(1j * np.radians(ra_shift)), deg=True), atol=1.5e-4)


def test_sun_distance_within_1e4_relative(skyfield_sun: tuple[np.ndarray, ...]) -> None:
    t_s, _, _, dist = skyfield_sun
    np.testing.assert_allclose(sun_distance_m(t_s), dist, rtol=1e-4)


def test_sun_at_solstice_and_equinox() -> None:
    # 2000-03-20 07:35 UTC vernal equinox; 1992-06-21 03:14 UTC June solstice
    t = utc_from_ydoy([2000, 1992], [80, 173], [7 * 3600 + 35 * 60, 3 * 3600 + 14 * 60])
    s = sun_direction_gei(t)
    dec = np.degrees(np.arcsin(s[:, 2]))
    assert dec[0] == pytest.approx(0.0, abs=0.01)
    assert s[0, 0] > 0.9999
    assert dec[1] == pytest.approx(23.44, abs=0.01)


def test_sun_rejects_dates_outside_formula_range() -> None:
    with pytest.raises(TimeError, match="decimal year"):
        sun_direction_gei(-2.3e9)  # 1897


# ------------------------------------------------------------------ eclipse

R_ORBIT_M = WGS84_A_M + 600e3
MU = 3.986004418e14
PERIOD_S = 2 * np.pi * np.sqrt(R_ORBIT_M**3 / MU)


def _circular_orbit(plane: str, dt_s: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """One period of a 600 km circular orbit containing the sun (+X) in its plane."""
    t = np.arange(0.0, PERIOD_S, dt_s)
    u = 2 * np.pi * t / PERIOD_S
    r = np.zeros((t.size, 3))
    r[:, 0] = R_ORBIT_M * np.cos(u)
    if plane == "equatorial":
        r[:, 1] = R_ORBIT_M * np.sin(u)
    else:
        r[:, 2] = R_ORBIT_M * np.sin(u)
    return t, r


def test_umbra_duration_matches_geometry() -> None:
    t, r = _circular_orbit("equatorial")
    dt_s = t[1] - t[0]
    frac = illumination(r, np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M)
    cylindrical = 2 * np.arcsin(WGS84_A_M / R_ORBIT_M) / (2 * np.pi) * PERIOD_S
    umbra = np.count_nonzero(frac == 0.0) * dt_s
    shadowed = np.count_nonzero(frac < 1.0) * dt_s
    half = np.count_nonzero(frac < 0.5) * dt_s
    # The reference: cylindrical shadow 2 asin(Re/r) / (2 pi) * T, within 2 %.
    assert umbra == pytest.approx(cylindrical, rel=0.02)
    # Finer: the conical umbra is shorter, the penumbra edge later, by the sun's
    # angular radius; half the disc is hidden where the cylinder's edge is.
    rho_sun = np.arcsin(SUN_RADIUS_M / ASTRONOMICAL_UNIT_M)
    rho_earth = np.arcsin(WGS84_A_M / R_ORBIT_M)
    assert umbra == pytest.approx(2 * (rho_earth - rho_sun) / (2 * np.pi) * PERIOD_S, abs=2 * dt_s)
    assert shadowed == pytest.approx(2 * (rho_earth + rho_sun) / (2 * np.pi) * PERIOD_S, abs=2 * dt_s)
    assert half == pytest.approx(cylindrical, abs=2 * dt_s)
    assert umbra < half < shadowed


def test_penumbra_transitions_are_monotonic() -> None:
    t, r = _circular_orbit("equatorial")
    frac = illumination(r, np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M)
    pen = np.flatnonzero((frac > 0.0) & (frac < 1.0))
    ingress = pen[t[pen] < PERIOD_S / 2]
    egress = pen[t[pen] > PERIOD_S / 2]
    assert ingress.size > 50 and egress.size > 50
    assert np.all(np.diff(frac[ingress[0] - 1 : ingress[-1] + 2]) <= 0.0)
    assert np.all(np.diff(frac[egress[0] - 1 : egress[-1] + 2]) >= 0.0)
    assert np.all(np.diff(ingress) == 1) and np.all(np.diff(egress) == 1)  # one interval each
    # eclipse flag: umbra or penumbra
    flag = in_eclipse(r, np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M)
    np.testing.assert_array_equal(flag, frac < 1.0)
    half = in_eclipse(r, np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M, threshold=0.5)
    assert np.count_nonzero(half) < np.count_nonzero(flag)


def test_oblate_earth_shortens_polar_shadow() -> None:
    t, r = _circular_orbit("polar")
    dt_s = t[1] - t[0]
    sun = np.array([1.0, 0.0, 0.0])
    sphere = np.count_nonzero(illumination(r, sun, ASTRONOMICAL_UNIT_M, oblate=False) < 0.5) * dt_s
    oblate = np.count_nonzero(illumination(r, sun, ASTRONOMICAL_UNIT_M) < 0.5) * dt_s
    # The polar orbit crosses the shadow along the Earth's short (polar) axis b:
    # the sun centre is hidden while R |sin u| < b, i.e. for 2 asin(b / R) of the orbit.
    b = WGS84_A_M * (1 - WGS84_F)
    expected = 2 * np.arcsin(b / R_ORBIT_M) / (2 * np.pi) * PERIOD_S
    assert oblate < sphere
    assert sphere == pytest.approx(
        2 * np.arcsin(WGS84_A_M / R_ORBIT_M) / (2 * np.pi) * PERIOD_S, abs=2 * dt_s
    )
    assert oblate == pytest.approx(expected, rel=1e-3)  # 'sphere' is 6.5e-3 longer


def test_sampex_orbit_eclipse_fraction_is_plausible() -> None:
    t0 = float(utc_from_ydoy(1992, 185, 0.0)[0])
    t = t0 + np.arange(0.0, 86400.0, 6.0)
    r, _ = propagate(synthetic_sampex_tle(t0), t)
    frac = illumination(r, sun_direction_gei(t), sun_distance_m(t))
    assert frac.min() >= 0.0 and frac.max() <= 1.0
    eclipsed = np.mean(frac < 1.0)
    assert 0.0 < eclipsed < 0.4  # LEO: at most ~37 % of an orbit in shadow at 600 km


def test_eclipse_input_errors() -> None:
    with pytest.raises(CoreError, match="inside the Earth"):
        illumination(np.array([1000e3, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M)
    with pytest.raises(CoreError, match="threshold"):
        in_eclipse(
            np.array([7000e3, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), ASTRONOMICAL_UNIT_M, threshold=0.0
        )
    with pytest.raises(CoreError, match="sun_distance_m"):
        illumination(np.zeros((3, 3)) + 7e6, np.array([1.0, 0.0, 0.0]), np.ones(2))
