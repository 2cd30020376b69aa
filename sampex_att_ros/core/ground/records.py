"""The ground correction's output record (one row per 6 s record; /ground/attitude).

Flag values are the Data Center's Att_Flag (seed 000 Table 1, section 7):
0-4 non-spin, 100-103 spin, +10 inside a spin transition of Table A1 (Appendix A).
Trusted ("Trust?" column of Table 1): 0, 1, 100 and 101.  Values with +10 are not
among the table's "Yes" rows (their inputs were not what the algorithms expect), so
they are not trusted.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..arrays import BoolArray, FloatArray, IntArray
from ..streams.records import Shapes, _Stream

__all__ = [
    "FLAG_AS_RECENT",
    "FLAG_FIELD_ONLY",
    "FLAG_GROUND_TRIAD",
    "FLAG_INTERP_FIELD_OLD",
    "FLAG_INTERP_SUN_B",
    "FLAG_SPIN_GAP",
    "FLAG_SPIN_GAP_AXIS",
    "FLAG_SPIN_LONG_GAP",
    "FLAG_SPIN_UPDATE",
    "FLAG_TRANSITION",
    "TRUSTED_FLAGS",
    "GroundAttitude",
    "is_trusted",
]

FLAG_AS_RECENT = 0          # recent attitude update from the spacecraft (AS set)
FLAG_GROUND_TRIAD = 1       # ground TRIAD from the recent sunline and the field
FLAG_FIELD_ONLY = 2         # field recent, sunline (AS set) more than 1800 s old
FLAG_INTERP_FIELD_OLD = 3   # interpolated between flags <= 2: field data more than 5 s old
FLAG_INTERP_SUN_B = 4       # interpolated: recomputed solution's sun-B angle below 10 deg
FLAG_SPIN_UPDATE = 100      # spin: bracketing quaternions at most 6 s apart
FLAG_SPIN_GAP = 101         # spin: across a gap of more than 6 s and at most 1100 s
FLAG_SPIN_GAP_AXIS = 102    # as 101 with the rotation axis more than 2.5 deg off +Y
FLAG_SPIN_LONG_GAP = 103    # spin: quaternions more than 1100 s apart
FLAG_TRANSITION = 10        # added inside a spin-up/down or a partial day (Appendix A)

TRUSTED_FLAGS = frozenset({FLAG_AS_RECENT, FLAG_GROUND_TRIAD, FLAG_SPIN_UPDATE, FLAG_SPIN_GAP})


def is_trusted(flag: IntArray) -> BoolArray:
    """(N,) the "Trust?" column of seed 000 Table 1 for Att_Flag values (N,)."""
    return np.isin(np.asarray(flag), sorted(TRUSTED_FLAGS))


@dataclass(frozen=True)
class GroundAttitude(_Stream):
    """Ground-corrected attitude per record.

    t_s (N,) record time, UTC s (PS-set time on non-spin days; RS midpoint, stamp + 3 s,
    on spin days); q_gei_body (N, 4) sampex_body in gei (x, y, z, w), NaN where no
    attitude could be given; flag (N,) Att_Flag; trusted (N,); pitch_rad, zenith_rad,
    azimuth_rad (N,) of the instrument boresight (DESIGN section 3), NaN when undefined.
    """

    t_s: FloatArray
    q_gei_body: FloatArray
    flag: IntArray
    trusted: BoolArray
    pitch_rad: FloatArray
    zenith_rad: FloatArray
    azimuth_rad: FloatArray

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,)}
