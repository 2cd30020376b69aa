"""A toy estimator from outside the package, with its own output stream (test_toy_estimator.py).

Everything an estimator with a new output stream needs, in one module, joined to the graph by
one registry entry (``SAMPEX_ATT_ESTIMATORS=toy=toy_estimator:TOY``): its configuration, the
estimator, its output record, the record's two converters (a standard message type), its core
:class:`EstimatorSpec` and its :class:`Registration`.  The toy turns each magnetometer sample
into the unit field direction ``u_body = b_body_T / |b_body_T|`` (sampex_body), published on
/toy/field_direction as geometry_msgs/msg/Vector3Stamped; ``negate`` flips it.

``CRASHER`` (test_main_job_bad_input.py) is the toy, whose process dies mid-run.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sampex_att_ros.core.arrays import FloatArray
from sampex_att_ros.core.config_fields import Config, param
from sampex_att_ros.core.streams.feed import EstimatorSpec
from sampex_att_ros.io.convert import BODY_FRAME, MessageBuilder
from sampex_att_ros.io.registry import OutputStream, Registration, ReportNeeds
from sampex_att_ros.io.timestamps import ns_to_t_s, stamp_ns, t_s_to_ns

TOPIC = "/toy/field_direction"
MSGTYPE = "geometry_msgs/msg/Vector3Stamped"


@dataclass(frozen=True)
class FieldDirections:
    """t_s (N,) UTC s (the TAM sample times); u_body (N, 3) unit field direction, sampex_body."""

    t_s: FloatArray
    u_body: FloatArray

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


def _join(name: str, parts: list[FieldDirections]) -> FieldDirections:
    if not parts:
        return FieldDirections(np.zeros(0), np.zeros((0, 3)))
    return FieldDirections(np.concatenate([p.t_s for p in parts]), np.concatenate([p.u_body for p in parts]))


def to_messages(record: FieldDirections, b: MessageBuilder) -> list[Any]:
    """Vector3Stamped messages (frame sampex_body), one per sample."""
    ns = t_s_to_ns(record.t_s)
    return [b.cls(header=b.header(ns[i], BODY_FRAME), vector=b.vec(record.u_body[i]))
            for i in range(len(record))]


def from_messages(msgs: Sequence[Any]) -> FieldDirections:
    """FieldDirections of Vector3Stamped messages."""
    t_ns = np.fromiter((stamp_ns(m.header.stamp) for m in msgs), dtype=np.int64, count=len(msgs))
    u = np.array([(m.vector.x, m.vector.y, m.vector.z) for m in msgs], dtype=np.float64).reshape(len(msgs), 3)
    return FieldDirections(ns_to_t_s(t_ns), u)


@dataclass(frozen=True)
class ToyConfig(Config):
    negate: bool = param(False, description="publish -u instead of u")


class Toy:
    """TAM samples in, unit field directions out (one per sample, at once)."""

    output = "toy_field"

    def __init__(self, config: ToyConfig) -> None:
        self.config = config
        self.seen = 0

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        self.seen += len(record)
        b = np.asarray(record.b_body_T, dtype=np.float64)
        u = b / np.linalg.norm(b, axis=1, keepdims=True)
        return {self.output: FieldDirections(record.t_s.copy(), -u if self.config.negate else u)}

    def flush(self) -> dict[str, Any]:
        return {}

    @property
    def counters(self) -> dict[str, float]:
        return {"tam_received": self.seen}

    @property
    def pending(self) -> int:
        return 0


TOY_SPEC = EstimatorSpec(
    name="toy", description="the unit magnetometer field direction", inputs=("tam",),
    outputs=("toy_field",), config=ToyConfig, build=Toy, concat=_join,
)

TOY = Registration(
    spec="toy_estimator:TOY_SPEC",
    outputs=(OutputStream("toy_field", TOPIC, MSGTYPE, "toy_estimator:FieldDirections",
                          "toy_estimator:to_messages", "toy_estimator:from_messages",
                          "unit magnetometer field direction, sampex_body"),),
    report=ReportNeeds(label="field direction", plots=("toy_field.u_body",)),
)


@dataclass(frozen=True)
class CrasherConfig(Config):
    crash_after: int = param(500, lo=1, description="TAM samples handled before the process dies")


class Crasher(Toy):
    """The toy, whose process dies (exit code 3, no clean-up: a crash) after ``crash_after``
    TAM samples."""

    output = "crasher_field"

    def __init__(self, config: CrasherConfig) -> None:
        super().__init__(ToyConfig())
        self.crash_after = config.crash_after

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        out = super().process(stream, record)
        if self.seen >= self.crash_after:
            os._exit(3)
        return out


CRASHER_SPEC = EstimatorSpec(
    name="crasher", description="the toy, crashing mid-run", inputs=("tam",),
    outputs=("crasher_field",), config=CrasherConfig, build=Crasher, concat=_join,
)

CRASHER = Registration(
    spec="toy_estimator:CRASHER_SPEC",
    outputs=(OutputStream("crasher_field", "/crasher/field_direction", MSGTYPE,
                          "toy_estimator:FieldDirections", "toy_estimator:to_messages",
                          "toy_estimator:from_messages", "the toy's output, until the crash"),),
)
