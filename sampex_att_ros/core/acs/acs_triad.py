"""The onboard ACS as an estimator of the graph (``acs_triad``): TRIAD with coast gating.

Inputs ``ps``, ``fss``, ``tam`` (PS sets, FSS samples, MF sets); outputs
``acs_attitude`` (the AS sets it issues, seed 000 section 3) and ``acs_status`` (one
row per accepted TAM sample: coast, reason, sun-B angle, PS eclipse flag, whether the
sunline was measured).  Ordering ``"stream"``: :class:`~sampex_att_ros.core.acs.stream.AcsStream`
synchronises the three streams itself, so any interleaving gives the same outputs.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from ..streams.feed import EstimatorSpec
from ..streams.records import AsSets
from .config import AcsConfig
from .processor import AcsOutput
from .records import AcsStatusSamples
from .stream import AcsStream

__all__ = ["ACS_TRIAD", "AcsEstimator", "acs_outputs", "acs_status_samples"]


def acs_status_samples(out: AcsOutput) -> AcsStatusSamples:
    """The /acs/status rows of an ACS output (its fields of those names; rows of dropped TAM samples
    skipped)."""
    live = ~out.dropped
    return AcsStatusSamples(**{f.name: getattr(out, f.name)[live] for f in fields(AcsStatusSamples)})


def acs_outputs(out: AcsOutput) -> dict[str, Any]:
    """``{"acs_attitude": AsSets, "acs_status": AcsStatusSamples}`` of an ACS output ({} if empty)."""
    if len(out) == 0:
        return {}
    return {"acs_attitude": out.as_sets(), "acs_status": acs_status_samples(out)}


class AcsEstimator:
    """:class:`AcsStream` behind the estimator interface (see core/streams/feed.py)."""

    def __init__(self, config: AcsConfig) -> None:
        self.stream = AcsStream(config)

    def process(self, stream: str, record: Any) -> dict[str, Any]:
        if stream == "ps":
            return acs_outputs(self.stream.add_ps(record))
        if stream == "fss":
            return acs_outputs(self.stream.add_fss(record))
        return acs_outputs(self.stream.add_tam(record))

    def flush(self) -> dict[str, Any]:
        return acs_outputs(self.stream.flush())

    @property
    def counters(self) -> dict[str, float]:
        return self.stream.counters

    @property
    def pending(self) -> int:
        return self.stream.pending


def _concat(name: str, parts: list[Any]) -> Any:
    if name == "acs_attitude":
        return AsSets.concat(parts)
    return AcsStatusSamples.concat(parts)


ACS_TRIAD = EstimatorSpec(
    name="acs_triad",
    description="the onboard ACS: TRIAD from the FSS sunline and the TAM field against the modelled sun "
                "and field, coast gating and AS-set emission (seed 000 sections 2-4)",
    inputs=("ps", "fss", "tam"),
    outputs=("acs_attitude", "acs_status"),
    config=AcsConfig,
    build=AcsEstimator,
    concat=_concat,
    ordering="stream",
    required=("tam",),
)

