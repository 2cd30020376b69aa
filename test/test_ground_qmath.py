"""The scalar hot-loop helpers of the ground correction against scipy and the core TRIAD/pointing."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from sampex_att_ros.core.acs.triad import triad_q
from sampex_att_ros.core.ground import qmath
from sampex_att_ros.core.ground.pointing import boresight_angles

RNG = np.random.default_rng(20)
N = 200


def _quats() -> np.ndarray:
    q = Rotation.random(N, random_state=3).as_quat()
    near_pi = np.pi * np.eye(3)[[0, 1, 2, 0, 1]] * [[1], [1], [1], [0.9999], [1]]
    q[:5] = Rotation.from_rotvec(near_pi).as_quat()
    return np.asarray(q)


def _same_rotation(a: tuple[float, ...], b: np.ndarray, tol: float = 1e-10) -> bool:
    return bool(min(np.abs(np.array(a) - b).max(), np.abs(np.array(a) + b).max()) < tol)


def test_products_rotations_and_matrices() -> None:
    qs = _quats()
    vs = RNG.normal(size=(N, 3))
    for k in range(N - 1):
        p, q = tuple(qs[k]), tuple(qs[k + 1])
        want = (Rotation.from_quat(qs[k]) * Rotation.from_quat(qs[k + 1])).as_quat()
        assert _same_rotation(qmath.q_mul(p, q), want)
        v = tuple(vs[k])
        assert np.allclose(qmath.rot_body_to_gei(p, v), Rotation.from_quat(qs[k]).apply(vs[k]))
        assert np.allclose(qmath.rot_gei_to_body(p, v),
                           Rotation.from_quat(qs[k]).apply(vs[k], inverse=True))
        m = Rotation.from_quat(qs[k]).as_matrix()
        rows = tuple(tuple(float(x) for x in row) for row in m)
        assert _same_rotation(qmath.q_from_matrix_rows(rows), qs[k])  # type: ignore[arg-type]
        rv = Rotation.from_quat(qs[k]).as_rotvec()
        assert _same_rotation(qmath.q_exp(tuple(rv)), qs[k])
        axis, ang = qmath.q_log(p)
        assert (np.isclose(ang, np.linalg.norm(rv)) and np.allclose(np.array(axis) * ang, rv, atol=1e-8)) \
            or np.isclose(ang, np.pi)


def test_slerp_matches_scipy() -> None:
    qs = _quats()
    for k in range(5, N - 1):
        f = float(RNG.uniform())
        want = Slerp([0.0, 1.0], Rotation.from_quat(qs[k:k + 2]))([f]).as_quat()[0]
        assert _same_rotation(qmath.q_slerp(tuple(qs[k]), tuple(qs[k + 1]), f), want, 1e-9)


def test_triad_matches_the_core_triad() -> None:
    s_b, b_b, s_r, b_r = (RNG.normal(size=(N, 3)) for _ in range(4))
    want = triad_q(sun_body=s_b, b_body=b_b, sun_ref=s_r, b_ref=b_r)
    for k in range(N):
        got = qmath.triad(tuple(s_b[k]), tuple(b_b[k]), tuple(s_r[k]), tuple(b_r[k]))
        assert got is not None and _same_rotation(got, want[k], 1e-9)
    assert qmath.triad((0.0, 1.0, 0.0), (0.0, 2.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)) is None
    assert qmath.triad((0.0, 1.0, 0.0), (np.nan, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)) is None


def test_pointing_matches_boresight_angles() -> None:
    qs = _quats()
    r = RNG.normal(size=(N, 3)) * 7e6
    b = RNG.normal(size=(N, 3)) * 3e-5
    bore: tuple[float, float, float] = (0.3, 0.1, 0.95)
    want = np.stack(boresight_angles(qs, r, b, bore), axis=1)
    n = float(np.linalg.norm(bore))
    for k in range(N):
        got = qmath.boresight_angles_one(tuple(qs[k]), tuple(r[k]), tuple(b[k]),
                                         (bore[0] / n, bore[1] / n, bore[2] / n))
        assert np.allclose(got, want[k], atol=1e-10)
    assert all(np.isnan(qmath.boresight_angles_one(None, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0))))
