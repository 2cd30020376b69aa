"""The attitude kit (core/kit) against textbook formulas computed independently (scipy's
Rotation and Slerp, numpy's cross products and matrix algebra)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from sampex_att_ros.core.kit import quat as kq
from sampex_att_ros.core.kit.triad import sun_b_angle_rad, triad, triad_matrix, triad_q, triad_rotation

RNG = np.random.default_rng(20)
N = 200


def _quats() -> np.ndarray:
    """N unit quaternions (x, y, z, w), the first five rotations of (nearly) 180 deg."""
    q = Rotation.random(N, random_state=3).as_quat()
    near_pi = np.pi * np.eye(3)[[0, 1, 2, 0, 1]] * [[1], [1], [1], [0.9999], [1]]
    q[:5] = Rotation.from_rotvec(near_pi).as_quat()
    return np.asarray(q)


def _t3(v: np.ndarray) -> kq.Vec3:
    x, y, z = v.tolist()
    return (x, y, z)


def _t4(q: np.ndarray) -> kq.Quat:
    x, y, z, w = q.tolist()
    return (x, y, z, w)


def _same_rotation(a: tuple[float, ...] | None, b: np.ndarray, tol: float = 1e-10) -> bool:
    """``a`` and ``b`` are the same rotation (q or -q)."""
    assert a is not None
    return bool(min(np.abs(np.array(a) - b).max(), np.abs(np.array(a) + b).max()) < tol)


def test_vector_algebra() -> None:
    for _ in range(50):
        a, b = RNG.normal(size=3), RNG.normal(size=3)
        assert np.isclose(kq.dot(_t3(a), _t3(b)), float(a @ b))
        np.testing.assert_allclose(kq.cross(_t3(a), _t3(b)), np.cross(a, b), atol=1e-15)
        np.testing.assert_allclose(kq.unit(_t3(a)), a / np.linalg.norm(a), atol=1e-15)
        cos = float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
        assert np.isclose(kq.angle(_t3(a), _t3(b)), math.acos(cos), atol=1e-12)
    assert kq.unit((0.0, 0.0, 0.0)) is None
    assert kq.unit((math.nan, 1.0, 0.0)) is None
    assert kq.angle((1.0, 0.0, 0.0), (1.0, 1e-12, 0.0)) == pytest.approx(1e-12, rel=1e-6)


def test_products_rotations_and_matrices() -> None:
    qs = _quats()
    vs = RNG.normal(size=(N, 3))
    for k in range(N - 1):
        p, q = _t4(qs[k]), _t4(qs[k + 1])
        r = Rotation.from_quat(qs[k])
        assert _same_rotation(kq.q_mul(p, q), (r * Rotation.from_quat(qs[k + 1])).as_quat())
        assert _same_rotation(kq.q_conj(p), r.inv().as_quat())
        v = _t3(vs[k])
        np.testing.assert_allclose(kq.rot_body_to_gei(p, v), r.apply(vs[k]), atol=1e-14)
        np.testing.assert_allclose(kq.rot_gei_to_body(p, v), r.apply(vs[k], inverse=True), atol=1e-14)
        np.testing.assert_allclose(np.reshape(kq.matrix_from_q(p), (3, 3)), r.as_matrix(), atol=1e-15)
        m = r.as_matrix().ravel().tolist()
        got = kq.q_from_matrix((m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]))
        assert _same_rotation(got, qs[k]) and got[3] >= 0.0
        rv = r.as_rotvec()
        assert _same_rotation(kq.q_exp(_t3(rv)), qs[k])
        axis, ang = kq.q_log(p)
        assert (np.isclose(ang, np.linalg.norm(rv)) and np.allclose(np.array(axis) * ang, rv, atol=1e-8)) \
            or np.isclose(ang, np.pi)
    assert kq.q_log((0.0, 0.0, 0.0, 1.0)) == ((0.0, 0.0, 0.0), 0.0)
    small = (1e-10, -2e-10, 3e-10)
    assert _same_rotation(kq.q_exp(small), Rotation.from_rotvec(small).as_quat(), 1e-18)


def test_norm() -> None:
    q = kq.q_norm((0.2, -0.4, 0.1, -2.0))
    ref = np.array([0.2, -0.4, 0.1, -2.0]) / -np.linalg.norm([0.2, -0.4, 0.1, -2.0])
    assert q is not None and q[3] > 0.0
    np.testing.assert_allclose(q, ref, atol=1e-16)
    assert kq.q_norm((0.0, 0.0, 0.0, 0.0)) is None
    assert kq.q_norm((math.inf, 0.0, 0.0, 1.0)) is None


def test_body_rate_propagation_is_eq_1() -> None:
    """``q(t + dt) = q(t) exp(w dt)`` (a constant body rate), and its inverse."""
    qs = _quats()
    for k in range(20):
        w = RNG.normal(size=3) * 1e-2
        q0 = _t4(qs[k])
        q1 = kq.propagate_body_rate(q0, _t3(w), 5.0)
        want = (Rotation.from_quat(qs[k]) * Rotation.from_rotvec(w * 5.0)).as_quat()
        assert _same_rotation(q1, want, 1e-14)
        np.testing.assert_allclose(kq.body_rate_between(q0, q1, 5.0), w, atol=1e-12)
    assert kq.propagate_body_rate((0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), 5.0) == (0.0, 0.0, 0.0, 1.0)
    assert kq.body_rate_between(q0, q0, 5.0) == (0.0, 0.0, 0.0)


def test_slerp_matches_scipy() -> None:
    qs = _quats()
    for k in range(5, N - 1):
        f = float(RNG.uniform())
        want = Slerp([0.0, 1.0], Rotation.from_quat(qs[k:k + 2]))([f]).as_quat()[0]
        assert _same_rotation(kq.q_slerp(_t4(qs[k]), _t4(qs[k + 1]), f), want, 1e-9)
    p = _t4(qs[7])
    near = kq.propagate_body_rate(p, (1e-5, 0.0, 0.0), 1.0)
    want = Slerp([0.0, 1.0], Rotation.from_quat([p, near]))([0.3]).as_quat()[0]
    assert _same_rotation(kq.q_slerp(p, near, 0.3), want, 1e-12)


def _textbook_triad(sb: np.ndarray, bb: np.ndarray, sr: np.ndarray, br: np.ndarray) -> np.ndarray:
    """``A = [t1 t2 t3][r1 r2 r3]^T`` of the normalised vectors, with numpy."""
    def frame(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        t1 = a / np.linalg.norm(a)
        t2 = np.cross(a, b)
        t2 /= np.linalg.norm(t2)
        return np.column_stack([t1, t2, np.cross(t1, t2)])

    return np.asarray(frame(sb, bb) @ frame(sr, br).T)


def test_triad_is_the_textbook_triad() -> None:
    s_b, b_b, s_r, b_r = (RNG.normal(size=(N, 3)) for _ in range(4))
    a = triad_matrix(sun_body=s_b, b_body=b_b, sun_ref=s_r, b_ref=b_r)
    q = triad_q(sun_body=s_b, b_body=b_b, sun_ref=s_r, b_ref=b_r)
    for k in range(N):
        want = _textbook_triad(s_b[k], b_b[k], s_r[k], b_r[k])
        np.testing.assert_allclose(a[k], want, atol=1e-12)
        rot = triad_rotation(_t3(s_b[k]), _t3(b_b[k]), _t3(s_r[k]), _t3(b_r[k]))
        assert rot is not None
        np.testing.assert_allclose(np.reshape(rot, (3, 3)), want.T, atol=1e-12)
        one = triad(_t3(s_b[k]), _t3(b_b[k]), _t3(s_r[k]), _t3(b_r[k]))
        assert one is not None and one == tuple(q[k].tolist())
        assert _same_rotation(one, Rotation.from_matrix(want.T).as_quat(), 1e-9) and one[3] >= 0.0
    # a (3,) row broadcasts against a stack
    qb = triad_q(sun_body=s_b[0], b_body=b_b, sun_ref=s_r[0], b_ref=b_r)
    assert qb.shape == (N, 4) and np.all(np.isfinite(qb))


def test_triad_degenerate() -> None:
    y, x = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
    assert triad(y, (0.0, 2.0, 0.0), x, y) is None  # sunline parallel to the field
    assert triad(y, (math.nan, 0.0, 1.0), x, y) is None
    assert triad(y, x, (0.0, 0.0, 0.0), y) is None
    q = triad_q(sun_body=[y, y], b_body=[(0.0, -3.0, 0.0), x], sun_ref=[x, x], b_ref=[y, y])
    assert np.all(np.isnan(q[0])) and np.all(np.isfinite(q[1]))
    with pytest.raises(ValueError, match="lengths differ"):
        triad_q(sun_body=np.ones((2, 3)), b_body=np.ones((3, 3)), sun_ref=x, b_ref=y)


def test_sun_b_angle() -> None:
    s, b = RNG.normal(size=(N, 3)), RNG.normal(size=(N, 3))
    cos = np.einsum("ij,ij->i", s, b) / (np.linalg.norm(s, axis=1) * np.linalg.norm(b, axis=1))
    np.testing.assert_allclose(sun_b_angle_rad(s, b), np.arccos(cos), atol=1e-12)
    assert np.isnan(sun_b_angle_rad([0.0, 0.0, 0.0], [1.0, 0.0, 0.0])[0])
