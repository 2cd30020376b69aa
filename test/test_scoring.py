"""Attitude scoring against truth on constructed cases (core/scoring.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.frames import rotate_body_to_gei
from sampex_att_ros.core.errors import ScoringError
from sampex_att_ros.core.scoring import (
    AXIS_NAMES,
    ErrorStats,
    attitude_error_rad,
    axis_errors_rad,
    coast_fraction,
    score_attitude,
    truth_at,
)


def _random_q(n: int, seed: int) -> np.ndarray:
    return Rotation.random(n, random_state=np.random.default_rng(seed)).as_quat()


def _perturb(q_truth: np.ndarray, rotvec_body: np.ndarray) -> np.ndarray:
    """Estimate = truth turned by ``rotvec_body`` about body axes: R_est = R_truth R(rotvec)."""
    return (Rotation.from_quat(q_truth) * Rotation.from_rotvec(rotvec_body)).as_quat()


def test_known_rotation_gives_known_total_error() -> None:
    q_truth = _random_q(50, seed=1)
    rng = np.random.default_rng(2)
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(0.0, 3.0, size=50)
    q_est = _perturb(q_truth, axes * angles[:, None])
    np.testing.assert_allclose(attitude_error_rad(q_est, q_truth), angles, atol=1e-9)
    # sign of the quaternion does not matter
    np.testing.assert_allclose(attitude_error_rad(-q_est, q_truth), angles, atol=1e-9)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_axis_errors_name_the_body_axis_and_sign(axis: int, sign: float) -> None:
    q_truth = _random_q(20, seed=3)
    rotvec = np.zeros((20, 3))
    rotvec[:, axis] = sign * np.radians(0.5)
    q_est = _perturb(q_truth, rotvec)
    err = axis_errors_rad(q_est, q_truth)
    np.testing.assert_allclose(err, rotvec, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(err, axis=1), attitude_error_rad(q_est, q_truth), atol=1e-12)


def test_pitch_error_is_rotation_about_the_sunline() -> None:
    # An estimate turned about body +Y keeps the body sunline (+Y) fixed in GEI:
    # pitch error only; the other axes' pointing moves.
    q_truth = _random_q(10, seed=4)
    q_est = _perturb(q_truth, np.tile([0.0, np.radians(2.0), 0.0], (10, 1)))
    y = np.tile([0.0, 1.0, 0.0], (10, 1))
    np.testing.assert_allclose(rotate_body_to_gei(q_est, y), rotate_body_to_gei(q_truth, y), atol=1e-12)
    err = axis_errors_rad(q_est, q_truth)
    np.testing.assert_allclose(err[:, 1], np.radians(2.0), atol=1e-12)
    np.testing.assert_allclose(err[:, [0, 2]], 0.0, atol=1e-12)


def test_nan_rows_give_nan_errors() -> None:
    q_truth = _random_q(3, seed=5)
    q_est = q_truth.copy()
    q_est[1] = np.nan
    total = attitude_error_rad(q_est, q_truth)
    assert np.isnan(total[1]) and np.all(total[[0, 2]] < 1e-7)
    axes = axis_errors_rad(q_est, q_truth)
    assert np.all(np.isnan(axes[1])) and np.all(np.abs(axes[[0, 2]]) < 1e-7)
    # one truth quaternion against a stack
    assert attitude_error_rad(q_truth, q_truth[0]).shape == (3,)


def test_truth_at_slerps_midpoints_and_hits_samples() -> None:
    t = np.array([100.0, 105.0, 110.0])
    q0 = _random_q(1, seed=6)[0]
    r0 = Rotation.from_quat(q0)
    # truth spins about body Z by 10 deg per 5 s
    q = np.array([(r0 * Rotation.from_rotvec([0.0, 0.0, np.radians(10.0 * k)])).as_quat() for k in range(3)])
    q_mid = truth_at(t, q, [102.5, 107.5, 105.0])
    want = [(r0 * Rotation.from_rotvec([0.0, 0.0, np.radians(a)])).as_quat() for a in (5.0, 15.0, 10.0)]
    np.testing.assert_allclose(attitude_error_rad(q_mid, np.array(want)), 0.0, atol=1e-9)
    # a quarter of the way: 2.5 deg from the first sample
    assert attitude_error_rad(truth_at(t, q, 101.25), q[0])[0] == pytest.approx(np.radians(2.5), abs=1e-9)


def test_truth_at_is_nan_outside_coverage() -> None:
    t = np.array([100.0, 105.0, 110.0])
    q = _random_q(3, seed=7)
    out = truth_at(t, q, [99.999, 100.0, 110.0, 110.001, np.nan])
    assert np.all(np.isnan(out[[0, 3, 4]]))
    np.testing.assert_allclose(attitude_error_rad(out[[1, 2]], q[[0, 2]]), 0.0, atol=1e-9)
    assert np.all(np.isnan(truth_at(np.zeros(0), np.zeros((0, 4)), [1.0])))


def test_truth_at_rejects_bad_truth() -> None:
    q = _random_q(3, seed=8)
    with pytest.raises(ScoringError, match="truth_t_s: expected strictly increasing"):
        truth_at([0.0, 5.0, 5.0], q, [1.0])
    with pytest.raises(ScoringError, match="truth_q_gei_body: expected 2 rows"):
        truth_at([0.0, 5.0], q, [1.0])
    bad = q.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ScoringError, match="finite"):
        truth_at([0.0, 5.0, 10.0], bad, [1.0])


def test_error_stats_ignore_nan_and_use_magnitudes() -> None:
    errors = np.radians([1.0, -2.0, 3.0, np.nan, 4.0])
    s = ErrorStats.from_errors(errors)
    d = np.array([1.0, 2.0, 3.0, 4.0])
    assert s.n == 4
    assert s.median_deg == pytest.approx(2.5)
    assert s.p95_deg == pytest.approx(np.percentile(d, 95))
    assert s.max_deg == pytest.approx(4.0)
    assert s.rms_deg == pytest.approx(math.sqrt(np.mean(d**2)))
    empty = ErrorStats.from_errors([np.nan])
    assert empty.n == 0 and math.isnan(empty.median_deg)
    assert empty.as_dict()["median_deg"] is None and s.as_dict()["n"] == 4


def test_coast_fraction() -> None:
    coast = np.array([True, False, False, True])
    assert coast_fraction(coast) == 0.5
    assert coast_fraction(coast, valid=[True, True, True, False]) == pytest.approx(1 / 3)
    assert math.isnan(coast_fraction(np.zeros(0, dtype=bool)))
    with pytest.raises(ScoringError, match="valid"):
        coast_fraction(coast, valid=[True])


def test_score_attitude_between_truth_samples_with_include_mask() -> None:
    # truth every 5 s; estimates at the midpoints, pitched by k * 0.1 deg, one NaN, one outside
    t_truth = 1000.0 + 5.0 * np.arange(11)
    q_truth = _random_q(11, seed=9)
    t_est = np.concatenate([t_truth[:-1] + 2.5, [t_truth[-1] + 1.0]])
    pitch = np.radians(0.1 * np.arange(1, 12))
    q_mid = truth_at(t_truth, q_truth, t_est[:-1])
    q_est = np.vstack([_perturb(q_mid, np.column_stack([0 * pitch[:-1], pitch[:-1], 0 * pitch[:-1]])),
                       _random_q(1, seed=10)])
    q_est[3] = np.nan
    include = np.ones(11, dtype=bool)
    include[0] = False
    s = score_attitude(t_est, q_est, t_truth, q_truth, include=include)
    want = np.degrees(pitch[[1, 2, 4, 5, 6, 7, 8, 9]])
    assert s.included.tolist() == [False, True, True, False, True, True, True, True, True, True, False]
    assert np.isnan(s.total_rad[10]) and np.isnan(s.total_rad[3])
    assert s.total.n == s.pitch.n == 8
    assert s.total.median_deg == pytest.approx(np.median(want), abs=1e-9)
    assert s.pitch.max_deg == pytest.approx(want.max(), abs=1e-9)
    assert s.roll.max_deg < 1e-7 and s.yaw.max_deg < 1e-7
    assert AXIS_NAMES == ("roll", "pitch", "yaw")
    with pytest.raises(ScoringError, match="include"):
        score_attitude(t_est, q_est, t_truth, q_truth, include=include[:3])
