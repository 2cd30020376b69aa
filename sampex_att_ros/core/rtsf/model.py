"""Reference forms of the RTSF's model (seed 002 section 3): eq 2's Omega, eq 3's [w x],
eq 18's F, eqs 1-2 as a right-hand side, the TAM calibration matrix.

The filter's step functions (propagation, Phi and Q_d, the measurement models, the Kalman
update) are compiled in the attitude kit, :mod:`sampex_att_ros.core.kit.ekf`, which states
the conventions (``q = q_gei_body``, ``A(q) = R(q)^T``, the error state of eqs 12-16).  The
forms here are the textbook matrices those closed forms are tested against
(``test/test_rtsf_model.py``: Phi against ``expm(F dt)``, the kinematics against eq 2).
"""

from __future__ import annotations

import numpy as np

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.kit.quat import q_dot

__all__ = ["error_dynamics_matrix", "kinematics_rhs", "omega_matrix", "skew", "tam_calibration_matrix"]


def skew(v: FloatArray) -> FloatArray:
    """``[v x]`` of eq 3, (3, 3)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def omega_matrix(w: FloatArray) -> FloatArray:
    """``Omega(w)`` of eq 2, (4, 4), acting on (x, y, z, w) quaternions."""
    m = np.zeros((4, 4))
    m[:3, :3] = -skew(w)
    m[:3, 3] = w
    m[3, :3] = -w
    return m


def kinematics_rhs(q: FloatArray, omega_body_rps: FloatArray) -> FloatArray:
    """``dq/dt = 1/2 Omega(omega) q`` (eqs 1-2), (4,)."""
    x, y, z, w = q.tolist()
    wx, wy, wz = omega_body_rps.tolist()
    return np.array(q_dot((x, y, z, w), (wx, wy, wz)))


def error_dynamics_matrix(omega_body_rps: FloatArray, tau_s: float) -> FloatArray:
    """``F(omega_hat)`` of eq 18, (6, 6): ``[[-[w x], I], [0, -I/tau]]``."""
    f = np.zeros((6, 6))
    f[:3, :3] = -skew(omega_body_rps)
    f[:3, 3:] = np.eye(3)
    f[3:, 3:] = -np.eye(3) / tau_s
    return f


def tam_calibration_matrix(cal: FloatArray) -> FloatArray:
    """``D = S + [m x]`` (3, 3) from the calibration states ``cal`` (12,)
    (:data:`sampex_att_ros.core.kit.ekf.TAM_CAL_STATES`)."""
    sxx, syy, szz, sxy, sxz, syz, mx, my, mz = cal[3:12].tolist()
    return np.array([[sxx, sxy - mz, sxz + my],
                     [sxy + mz, syy, syz - mx],
                     [sxz - my, syz + mx, szz]])
