"""The ground correction as an estimator of the graph (``ground_correction``), with Table A1.

:class:`~sampex_att_ros.core.ground.correction.GroundCorrection` (numpy only) needs seed
000 Table A1, which is shipped as data (config/spin_table_a1.yaml, read by
:mod:`sampex_att_ros.io.spin_table`): this module joins the two, so it is the one place
outside core that the registry names for this estimator.

Inputs: the AS sets (``as_sets``, the recorded ones, by default; ``acs_attitude``, the
regenerated ones, with ``as_source: acs_attitude``), ``tam`` (MF sets), ``ps``, ``rs``;
output ``ground_attitude`` (/ground/attitude, CorrectedAttitude), one record per PS set on
non-spin days and per RS midpoint on spin days, in time order.  Ordering ``"time"``: a
synchroniser puts the samples in stamp order across the inputs, node and batch alike.
"""

from __future__ import annotations

from typing import Any

from .core.ground.config import GroundConfig
from .core.ground.correction import OUTPUT, GroundCorrection, concat_ground
from .core.streams.estimator import EstimatorSpec
from .core.streams.records import AsSets, PsSets, RsSets, TamSamples
from .io.spin_table import load_spin_table

__all__ = ["GROUND_CORRECTION", "GroundEstimator"]


class GroundEstimator:
    """:class:`GroundCorrection` under the stream-table name of its output (a
    :class:`~sampex_att_ros.core.streams.estimator.RowEstimator`)."""

    def __init__(self, config: GroundConfig) -> None:
        table = load_spin_table() if config.algorithm == "table" else None
        self.correction = GroundCorrection(config, table)

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        out = self.correction.process(stream, record)
        return {"ground_attitude": out[OUTPUT]} if OUTPUT in out else {}

    def process_row(self, stream: str, record: Any, k: int) -> None:
        self.correction.process_row(stream, record, k)

    def take(self) -> dict[str, Any]:
        out = self.correction.take()
        return {"ground_attitude": out[OUTPUT]} if OUTPUT in out else {}

    def flush(self) -> dict[str, Any]:
        out = self.correction.flush()
        return {"ground_attitude": out[OUTPUT]} if OUTPUT in out else {}

    @property
    def counters(self) -> dict[str, float]:
        return self.correction.counters

    @property
    def pending(self) -> int:
        return int(self.correction.counters.get("pending_records", 0))


GROUND_CORRECTION = EstimatorSpec(
    name="ground_correction",
    description="the SAMPEX Data Center's ground correction: a flagged quaternion with pitch, zenith "
                "and azimuth of the boresight for every PS set (non-spin) or RS midpoint (spin), "
                "seed 000 sections 3-7 and Appendix A",
    inputs=("as_sets", "acs_attitude", "tam", "ps", "rs"),
    outputs=("ground_attitude",),
    config=GroundConfig,
    build=GroundEstimator,
    concat=lambda name, parts: concat_ground(parts),
    ordering="time",
    records={"as_sets": AsSets, "acs_attitude": AsSets, "tam": TamSamples, "ps": PsSets, "rs": RsSets},
    required=("ps",),
    select_inputs=lambda config: (config.as_source, "tam", "ps", "rs"),
)
