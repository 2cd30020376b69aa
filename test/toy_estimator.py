"""A toy estimator outside the package (for test_toy_estimator.py): copies the recorded AS
sets to /acs/attitude, every quaternion sign-flipped by a configuration switch."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from sampex_att_ros.core.config import Config, param
from sampex_att_ros.core.streams.feed import EstimatorSpec
from sampex_att_ros.core.streams.records import AsSets, concat_records


@dataclass(frozen=True)
class ToyConfig(Config):
    negate: bool = param(False, description="publish -q instead of q (the same rotation)")


class Toy:
    def __init__(self, config: ToyConfig) -> None:
        self.config = config
        self.seen = 0

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        self.seen += len(record)
        q = -record.q_gei_body if self.config.negate else record.q_gei_body
        return {"acs_attitude": AsSets(t_s=record.t_s.copy(), q_gei_body=np.array(q))}

    def flush(self) -> dict[str, Any]:
        return {}

    @property
    def counters(self) -> dict[str, float]:
        return {"as_sets_received": self.seen}

    @property
    def pending(self) -> int:
        return 0


TOY = EstimatorSpec(
    name="toy", description="a pass-through of the recorded AS sets", inputs=("as_sets",),
    outputs=("acs_attitude",), config=ToyConfig, build=Toy,
    concat=lambda name, parts: concat_records(AsSets, parts or [AsSets(np.zeros(0), np.zeros((0, 4)))]),
)


@dataclass(frozen=True)
class CrasherConfig(Config):
    crash_after: int = param(500, lo=1, description="AS sets handled before the process dies")


class Crasher(Toy):
    """The toy, whose process dies (exit code 3, no clean-up: a crash) after ``crash_after``
    AS sets."""

    def __init__(self, config: CrasherConfig) -> None:
        super().__init__(ToyConfig())
        self.crash_after = config.crash_after

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        out = super().process(stream, record)
        if self.seen >= self.crash_after:
            os._exit(3)
        return out


CRASHER = EstimatorSpec(
    name="crasher", description="the toy, crashing mid-run", inputs=("as_sets",),
    outputs=("acs_attitude",), config=CrasherConfig, build=Crasher, concat=TOY.concat,
)
