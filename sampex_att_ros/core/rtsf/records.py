"""The RTSF output record: one row per measurement epoch (seed 002 section 3).

Rows follow ``sampex_att_msgs/RtsfState`` and the /rtsf/odometry message:

- ``t_s`` (N,) seconds UTC;
- ``q_gei_body`` (N, 4) (x, y, z, w), sampex_body in gei, after the update;
- ``omega_body_rps`` (N, 3) rad/s, body, the corrected rate omega(+) (eq 8);
- ``b_rps`` (N, 3) rad/s, body, the rate correction b(+) (eqs 9-10, 17);
- ``covariance`` (N, 6, 6) P(+) of the error state x = (alpha, Delta b) (eq 13),
  rad^2, rad^2/s and rad^2/s^2 blocks;
- ``sun_angle_rad`` (N,) angle between predicted and measured sun vectors before
  the update (section 4), NaN without an FSS measurement;
- ``nis`` (N,) sum of the normalised innovations squared of the updates applied
  at the epoch, NaN if none; ``nis_dof`` (N,) their degrees of freedom;
- ``mode`` (N,) uint8, ``RtsfState.MODE_*`` (:data:`MODE_FSS_TAM`, ...).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from sampex_att_ros.core.arrays import FloatArray, IntArray
from sampex_att_ros.core.streams.records import Shapes, _Stream

__all__ = [
    "MODE_FSS_TAM",
    "MODE_INITIALISING",
    "MODE_PROPAGATING",
    "MODE_TAM_ONLY",
    "RtsfOdometry",
    "RtsfStateSamples",
    "RtsfStates",
]

# sampex_att_msgs/RtsfState MODE_* numbers.
MODE_INITIALISING = 0   #: waiting for an initial state (TRIAD pair, DA solution)
MODE_FSS_TAM = 1        #: an FSS update was applied at this epoch (and TAM if usable)
MODE_TAM_ONLY = 2       #: only the TAM update was applied
MODE_PROPAGATING = 3    #: no usable or accepted measurement; propagation only


@dataclass(frozen=True)
class RtsfStates(_Stream):
    """RTSF states after each measurement epoch (module doc for fields and units)."""

    t_s: FloatArray
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    b_rps: FloatArray
    covariance: FloatArray
    sun_angle_rad: FloatArray
    nis: FloatArray
    nis_dof: IntArray
    mode: NDArray[np.uint8]

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,), "omega_body_rps": (3,), "b_rps": (3,),
                                   "covariance": (6, 6)}


@dataclass(frozen=True)
class RtsfOdometry(_Stream):
    """/rtsf/odometry read back: t_s (N,); q_gei_body (N, 4); omega_body_rps (N, 3);
    attitude_cov_gei_rad2 (N, 3, 3), the attitude-error block of P turned into gei (the
    covariance of rotations about the gei axes); rate_cov_body_rps2 (N, 3, 3), the b block
    of P (the uncertainty of the corrected rate, body)."""

    t_s: FloatArray
    q_gei_body: FloatArray
    omega_body_rps: FloatArray
    attitude_cov_gei_rad2: FloatArray
    rate_cov_body_rps2: FloatArray

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,), "omega_body_rps": (3,),
                                   "attitude_cov_gei_rad2": (3, 3), "rate_cov_body_rps2": (3, 3)}


@dataclass(frozen=True)
class RtsfStateSamples(_Stream):
    """/rtsf/state read back: t_s (N,); omega_body_rps, b_rps (N, 3); covariance_diagonal
    (N, 6) of P; sun_angle_rad, nis (N,); mode (N,) uint8."""

    t_s: FloatArray
    omega_body_rps: FloatArray
    b_rps: FloatArray
    covariance_diagonal: FloatArray
    sun_angle_rad: FloatArray
    nis: FloatArray
    mode: NDArray[np.uint8]

    trailing: ClassVar[Shapes] = {"omega_body_rps": (3,), "b_rps": (3,), "covariance_diagonal": (6,)}
