"""Sensor models: measured noise statistics equal the configured ones (seed 002 section 4)."""

from __future__ import annotations

import numpy as np
import pytest

from sampex_att_ros.core.frames import fss_angles
from sampex_att_ros.sim.sensors import (
    FssParams,
    MtaParams,
    TamParams,
    WheelParams,
    sample_fss,
    sample_mta,
    sample_tam,
    sample_wheel,
)

N = 20000


def _sun(n: int, alpha_deg: float = 3.0, beta_deg: float = -2.0) -> np.ndarray:
    s = np.array([np.tan(np.deg2rad(alpha_deg)), 1.0, np.tan(np.deg2rad(beta_deg))])
    return np.tile(s / np.linalg.norm(s), (n, 1))


def test_fss_noise_std_matches_configuration() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(N, dtype=float)
    p = FssParams(noise_deg=0.3, quantum_deg=0.0)
    out = sample_fss(t, _sun(N), np.ones(N), params=p, rng=rng)
    a0, b0 = fss_angles(_sun(1))
    for got, ref in ((out.alpha_rad, a0[0]), (out.beta_rad, b0[0])):
        err = np.rad2deg(got - ref)
        assert abs(np.std(err) / 0.3 - 1.0) < 0.03
        assert abs(np.mean(err)) < 0.01
    assert out.sun_present.all()


def test_fss_digitisation_step_is_visible() -> None:
    rng = np.random.default_rng(2)
    t = np.arange(2000, dtype=float)
    out = sample_fss(t, _sun(2000, alpha_deg=3.24), np.ones(2000), params=FssParams(), rng=rng)
    steps = np.rad2deg(out.alpha_rad) / 0.5
    assert np.allclose(steps, np.round(steps), atol=1e-9)
    assert set(np.unique(np.round(steps)).tolist()) <= {5.0, 6.0, 7.0}
    assert np.unique(out.alpha_rad).size >= 2  # noise dithers across steps
    # quantisation error of a uniform digitiser: std = step / sqrt(12)
    rng = np.random.default_rng(3)
    s = np.stack([np.tan(rng.uniform(-0.3, 0.3, N)), np.ones(N), np.zeros(N)], axis=1)
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    q = sample_fss(np.arange(N, dtype=float), s, np.ones(N), params=FssParams(noise_deg=0.0), rng=rng)
    err = np.rad2deg(q.alpha_rad - fss_angles(s)[0])
    assert abs(np.std(err) / (0.5 / np.sqrt(12.0)) - 1.0) < 0.03
    assert np.max(np.abs(err)) <= 0.25 + 1e-9


def test_fss_reports_no_sun_in_eclipse_and_outside_fov() -> None:
    rng = np.random.default_rng(4)
    sun = np.vstack([_sun(1), _sun(1), _sun(1, alpha_deg=40.0), [[0.0, -1.0, 0.0]]])
    out = sample_fss(np.arange(4.0), sun, np.array([1.0, 0.2, 1.0, 1.0]), params=FssParams(), rng=rng)
    assert out.sun_present.tolist() == [True, False, False, False]
    assert np.all(out.sun_body[1:] == 0.0)
    assert np.isclose(np.linalg.norm(out.sun_body[0]), 1.0)


def test_tam_noise_digitisation_and_rod_contamination() -> None:
    rng = np.random.default_rng(5)
    b = np.tile([2.0e-5, -1.0e-5, 3.0e-5], (N, 1))
    m = np.zeros((N, 3))
    p = TamParams(noise_T=1e-7, quantum_T=0.0)
    out = sample_tam(np.arange(N, dtype=float), b, m, params=p, rng=rng)
    std = np.std(out.b_body_T - b, axis=0)
    assert np.all(np.abs(std / 1e-7 - 1.0) < 0.03)
    # digitisation: 0.3 mG steps
    q = sample_tam(np.arange(100.0), b[:100], m[:100], params=TamParams(), rng=rng)
    steps = q.b_body_T / 3e-8
    assert np.allclose(steps, np.round(steps), atol=1e-6)
    # rod contamination: a linear map of the dipole; the onboard compensation removes it
    dip = np.tile([10.0, -20.0, 5.0], (N, 1))
    raw = sample_tam(np.arange(N, dtype=float), b, dip, params=p, rng=rng)
    assert np.allclose(np.mean(raw.b_body_T - b, axis=0), 5e-9 * dip[0], atol=3e-9)
    comp = sample_tam(np.arange(N, dtype=float), b, dip, params=p, rng=rng, compensated=True)
    assert np.allclose(np.mean(comp.b_body_T - b, axis=0), 0.0, atol=3e-9)


def test_wheel_and_mta() -> None:
    rng = np.random.default_rng(6)
    w = np.full(N, 278.0)
    out = sample_wheel(np.arange(N, dtype=float), w, params=WheelParams(), rng=rng)
    assert abs(np.std(out.speed_rps - w) / 1.0 - 1.0) < 0.03
    dip = rng.normal(size=(10, 3))
    mta = sample_mta(np.arange(10.0), dip, params=MtaParams())
    assert np.array_equal(mta.dipole_body_Am2, dip)


def test_bad_parameters_are_named() -> None:
    with pytest.raises(ValueError, match="fov_half_deg"):
        FssParams(fov_half_deg=95.0)
    with pytest.raises(ValueError, match="noise_T"):
        TamParams(noise_T=-1.0)
