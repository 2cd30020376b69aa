"""The RTSF as an estimator of the graph (``rtsf``), seed 002.

Inputs ``ps``, ``wheel``, ``mta``, ``fss``, ``tam``; outputs ``rtsf_odometry``
(/rtsf/odometry, nav_msgs/Odometry with covariances from P) and ``rtsf_state``
(/rtsf/state, sampex_att_msgs/RtsfState), one of each per measurement epoch.
Ordering ``"time"``: a synchroniser puts the samples in stamp order across the
inputs (ties in the order of :data:`~sampex_att_ros.core.rtsf.filter.INPUTS`), node
and batch alike.
"""

from __future__ import annotations

from typing import Any

from ..streams.estimator import EstimatorSpec
from ..streams.records import FssSamples, MtaSamples, PsSets, TamSamples, WheelSamples
from .config import RtsfConfig
from .filter import INPUTS, OUTPUT, RtsfFilter
from .records import RtsfStates

__all__ = ["RTSF", "RtsfEstimator"]


class RtsfEstimator:
    """:class:`RtsfFilter` under the stream-table names of its two outputs (a
    :class:`~sampex_att_ros.core.streams.estimator.RowEstimator`)."""

    def __init__(self, config: RtsfConfig) -> None:
        self.filter = RtsfFilter(config)

    @staticmethod
    def _outputs(out: dict[str, RtsfStates]) -> dict[str, Any]:
        states = out.get(OUTPUT)
        if states is None or len(states) == 0:
            return {}
        return {"rtsf_odometry": states, "rtsf_state": states}

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        return self._outputs(self.filter.process(stream, record))

    def process_row(self, stream: str, record: Any, k: int) -> None:
        self.filter.process_row(stream, record, k)

    def take(self) -> dict[str, Any]:
        return self._outputs(self.filter.take_states())

    def flush(self) -> dict[str, Any]:
        return self._outputs(self.filter.flush())

    @property
    def counters(self) -> dict[str, float]:
        return self.filter.counters

    @property
    def pending(self) -> int:
        return int(self.filter.pending)


RTSF = EstimatorSpec(
    name="rtsf",
    description="the Real-Time Sequential Filter: a gyroless EKF of the attitude and the Markov rate "
                "corrections with Euler-equation rate propagation (seed 002 section 3), FSS and TAM "
                "updates, TAM-only deterministic initialisation (section 7)",
    inputs=INPUTS,
    outputs=("rtsf_odometry", "rtsf_state"),
    config=RtsfConfig,
    build=RtsfEstimator,
    concat=lambda name, parts: RtsfStates.concat(parts),
    ordering="time",
    records={"ps": PsSets, "wheel": WheelSamples, "mta": MtaSamples, "fss": FssSamples, "tam": TamSamples},
    required=("tam",),
)
