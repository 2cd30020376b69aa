"""The onboard ACS's status stream (/acs/status), one row per TAM sample it accepted."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..arrays import BoolArray, FloatArray
from ..streams.records import _Stream

__all__ = ["AcsStatusSamples"]


@dataclass(frozen=True)
class AcsStatusSamples(_Stream):
    """t_s (N,) TAM time, UTC s; coast (N,); reason (N,) uint8 AcsStatus REASON_* (config.py);
    sun_b_angle_rad (N,) modelled sun-B angle; in_eclipse (N,) the PS sets' flag;
    sun_measured (N,) whether a body sunline was measured."""

    t_s: FloatArray
    coast: BoolArray
    reason: NDArray[np.uint8]
    sun_b_angle_rad: FloatArray
    in_eclipse: BoolArray
    sun_measured: BoolArray
