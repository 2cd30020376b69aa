"""TRIAD, Davenport and QUEST against the independent ``ahrs`` implementations.

Convention facts checked here (ahrs 0.4.0): ``TRIAD(w1, w2, v1, v2).A`` is the
reference-to-body matrix (our ``A``, v_body = A v_gei); ahrs quaternions are
(w, x, y, z); ahrs' TRIAD quaternion is the one whose *active* rotation matrix
is A, i.e. the conjugate of our ``q_gei_body``; its QUEST and Davenport follow
Shuster (A(q) with vector-first q), i.e. our ``q_gei_body`` reordered, and take
their reference vectors from ``g_q`` / ``m_q``, overwritten here with the
modelled sunline and field.
"""

from __future__ import annotations

import numpy as np
import pytest
from ahrs.filters import QUEST, TRIAD, Davenport
from scipy.spatial.transform import Rotation

from sampex_att_ros.core.astro.frames import attitude_matrix, rotation_angle_rad
from sampex_att_ros.core.kit.triad import (
    davenport_q,
    quest_q,
    sun_b_angle_rad,
    triad_matrix,
    triad_q,
)

N_CASES = 1000


def _cases(seed: int, n: int = N_CASES) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    rot = Rotation.random(n, random_state=rng)
    sun_ref = rng.normal(size=(n, 3))
    sun_ref /= np.linalg.norm(sun_ref, axis=1, keepdims=True)
    b_ref = rng.normal(size=(n, 3)) * 3e-5
    # measurements with some noise so the second vector is not exactly consistent
    sun_body = rot.apply(sun_ref, inverse=True) + rng.normal(scale=1e-3, size=(n, 3))
    b_body = rot.apply(b_ref, inverse=True) + rng.normal(scale=1e-7, size=(n, 3))
    return {"sun_body": sun_body, "b_body": b_body, "sun_ref": sun_ref, "b_ref": b_ref,
            "q_true": rot.as_quat()}


def _wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    return np.asarray([q[1], q[2], q[3], q[0]])


def _same_rotation(q_a: np.ndarray, q_b: np.ndarray, tol: float) -> None:
    """Quaternions equal up to sign, element-wise to ``tol``."""
    q_a = np.atleast_2d(q_a)
    q_b = np.atleast_2d(q_b)
    sign = np.sign(np.sum(q_a * q_b, axis=1))[:, None]
    np.testing.assert_allclose(q_a, sign * q_b, atol=tol, rtol=0)


def test_triad_matches_ahrs_matrix_and_quaternion_on_1000_cases() -> None:
    c = _cases(20240601)
    a = triad_matrix(sun_body=c["sun_body"], b_body=c["b_body"], sun_ref=c["sun_ref"], b_ref=c["b_ref"])
    q = triad_q(sun_body=c["sun_body"], b_body=c["b_body"], sun_ref=c["sun_ref"], b_ref=c["b_ref"])
    assert a.shape == (N_CASES, 3, 3) and q.shape == (N_CASES, 4)
    for i in range(N_CASES):
        # ahrs 0.4.0 normalises all four vectors (w1, w2 in estimate(), v1, v2 when set), so the
        # raw field in tesla goes in as it is.
        ref = TRIAD(w1=c["sun_body"][i], w2=c["b_body"][i], v1=c["sun_ref"][i], v2=c["b_ref"][i])
        np.testing.assert_allclose(a[i], ref.A, atol=1e-9, rtol=0)
        q_ahrs = ref.estimate(w1=c["sun_body"][i], w2=c["b_body"][i], representation="quaternion")
        # ahrs (w, x, y, z) of the active rotation A = conjugate of our q_gei_body
        conj = _wxyz_to_xyzw(q_ahrs) * np.array([-1.0, -1.0, -1.0, 1.0])
        _same_rotation(q[i], conj, 1e-9)


def test_quaternion_convention_conversion_explicitly() -> None:
    # body +Y along GEI +X: a -90 deg rotation about Z maps body Y to GEI X.
    q_gei_body = Rotation.from_rotvec([0.0, 0.0, -np.pi / 2]).as_quat()
    sun_ref, b_ref = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 2e-5])
    a_true = attitude_matrix(q_gei_body)[0]
    sun_body, b_body = a_true @ sun_ref, a_true @ b_ref
    np.testing.assert_allclose(sun_body, [0.0, 1.0, 0.0], atol=1e-15)
    q = triad_q(sun_body=sun_body, b_body=b_body, sun_ref=sun_ref, b_ref=b_ref)[0]
    _same_rotation(q, q_gei_body, 1e-15)
    assert q[3] >= 0.0
    # ahrs TRIAD: .A equals our A; its (w, x, y, z) quaternion is the conjugate of q_gei_body.
    tri = TRIAD(w1=sun_body, w2=b_body, v1=sun_ref, v2=b_ref / np.linalg.norm(b_ref))
    np.testing.assert_allclose(tri.A, a_true, atol=1e-15)
    q_w = tri.estimate(w1=sun_body, w2=b_body, representation="quaternion")
    _same_rotation(_wxyz_to_xyzw(q_w), q_gei_body * np.array([-1, -1, -1, 1]), 1e-12)
    # ahrs Davenport: (w, x, y, z) of q_gei_body itself (Shuster), after overwriting g_q / m_q.
    dav = Davenport()
    dav.g_q, dav.m_q = sun_ref, b_ref / np.linalg.norm(b_ref)
    _same_rotation(_wxyz_to_xyzw(dav.estimate(acc=sun_body, mag=b_body / 2e-5)), q_gei_body, 1e-12)


def test_davenport_and_quest_match_ahrs() -> None:
    c = _cases(7, n=200)
    qd = davenport_q(sun_body=c["sun_body"], b_body=c["b_body"], sun_ref=c["sun_ref"], b_ref=c["b_ref"],
                     weights=(0.7, 0.3))
    qq = quest_q(sun_body=c["sun_body"], b_body=c["b_body"], sun_ref=c["sun_ref"], b_ref=c["b_ref"],
                 weights=(0.7, 0.3))
    for i in range(200):
        sb = c["sun_body"][i] / np.linalg.norm(c["sun_body"][i])
        bb = c["b_body"][i] / np.linalg.norm(c["b_body"][i])
        br = c["b_ref"][i] / np.linalg.norm(c["b_ref"][i])
        dav = Davenport(weights=np.array([0.7, 0.3]))
        dav.g_q, dav.m_q = c["sun_ref"][i], br
        _same_rotation(qd[i], _wxyz_to_xyzw(dav.estimate(acc=sb, mag=bb)), 1e-9)
        que = QUEST(weights=np.array([0.7, 0.3]))
        que.g_q, que.m_q = c["sun_ref"][i], br
        _same_rotation(qq[i], _wxyz_to_xyzw(que.estimate(acc=sb, mag=bb)), 1e-8)


def test_all_three_agree_with_truth_on_noise_free_data() -> None:
    rng = np.random.default_rng(99)
    n = 1000
    rot = Rotation.random(n, random_state=rng)
    # include attitudes near 180 deg, where QUEST needs its sequential rotation
    rot = Rotation.concatenate([rot, Rotation.from_rotvec(np.tile([0.0, np.pi - 1e-9, 0.0], (5, 1)))])
    sun_ref = rng.normal(size=(n + 5, 3))
    b_ref = rng.normal(size=(n + 5, 3))
    kw = {"sun_body": rot.apply(sun_ref, inverse=True), "b_body": rot.apply(b_ref, inverse=True),
          "sun_ref": sun_ref, "b_ref": b_ref}
    q_true = rot.as_quat()
    for fn in (triad_q, davenport_q, quest_q):
        err = rotation_angle_rad(fn(**kw), q_true)
        assert np.max(err) < 1e-9, fn.__name__


def test_triad_aligns_the_sunline_exactly_and_field_only_in_projection() -> None:
    c = _cases(3, n=50)
    a = triad_matrix(sun_body=c["sun_body"], b_body=c["b_body"], sun_ref=c["sun_ref"], b_ref=c["b_ref"])
    s_b = c["sun_body"] / np.linalg.norm(c["sun_body"], axis=1, keepdims=True)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", a, c["sun_ref"]), s_b, atol=1e-12)
    # the field residual is non-zero (noisy data): TRIAD does not force the second vector
    b_b = c["b_body"] / np.linalg.norm(c["b_body"], axis=1, keepdims=True)
    b_r = c["b_ref"] / np.linalg.norm(c["b_ref"], axis=1, keepdims=True)
    assert np.max(np.linalg.norm(np.einsum("nij,nj->ni", a, b_r) - b_b, axis=1)) > 1e-4


@pytest.mark.parametrize(
    "bad",
    [
        {"sun_body": [np.nan, 1.0, 0.0]},
        {"b_body": [0.0, 0.0, 0.0]},
        {"b_ref": [1.0, 0.0, 0.0]},  # parallel to the reference sunline
        {"b_body": [0.0, 2.0, 0.0]},  # parallel to the measured sunline
    ],
)
def test_degenerate_rows_are_nan_and_others_unaffected(bad: dict[str, list[float]]) -> None:
    base = {"sun_body": np.array([[0.0, 1.0, 0.0]] * 3), "b_body": np.array([[1.0, 0.0, 0.0]] * 3),
            "sun_ref": np.array([[1.0, 0.0, 0.0]] * 3), "b_ref": np.array([[0.0, 0.0, 1.0]] * 3)}
    key, value = next(iter(bad.items()))
    base[key][1] = value
    for fn in (triad_q, davenport_q, quest_q):
        q = fn(**base)
        assert np.all(np.isnan(q[1])), fn.__name__
        assert np.all(np.isfinite(q[[0, 2]])), fn.__name__


def test_sun_b_angle() -> None:
    s = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])
    b = np.array([[0.0, 3e-5, 0.0], [-1e-5, 0.0, 0.0], [0.0, 1.0, 1.0], [1.0, 0.0, 0.0]])
    ang = sun_b_angle_rad(s, b)
    np.testing.assert_allclose(ang[:3], [np.pi / 2, np.pi, np.pi / 4], atol=1e-15)
    assert np.isnan(ang[3])
    # tiny angles keep their precision (atan2 form, not acos)
    tiny = sun_b_angle_rad([1.0, 0.0, 0.0], [1.0, 1e-9, 0.0])
    np.testing.assert_allclose(tiny, [1e-9], rtol=1e-9)
