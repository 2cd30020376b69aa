"""What ``sampex-att report`` reads of a bag, and the scores both its pages show.

:func:`read_report_data` reads the truth, the PS sets, the recorded AS sets and every output
of every registered estimator (:mod:`sampex_att_ros.io.registry`) from a bag; the report's
text (:mod:`.report`) and its HTML page (:mod:`.report_html`) draw from that
:class:`ReportData`, each estimator's section from what its registration declares
(:class:`~sampex_att_ros.io.registry.ReportNeeds`).  Fields of an output are named
``"stream.field"`` there.  Times ``t_s`` are UTC seconds; quaternions ``q_gei_body`` (N, 4)
ROS order (x, y, z, w), sampex_body in gei.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..core.ground.pointing import boresight_angles
from ..core.scoring import AttitudeScore, score_attitude, truth_at
from ..io.registry import Registration, registrations
from ..io.sources import open_source
from ..io.telemetry_bag import read_streams

__all__ = ["FLAG_COLUMNS", "ReportData", "coast_at", "coast_cell", "coast_pct", "field", "flag_row", "fmt",
           "read_report_data", "score", "score_recorded", "true_pitch_rad", "utc"]


@dataclass(frozen=True)
class ReportData:
    """A bag's topic table (``topics``: topic -> info with ``msgtype`` and ``count``), its span
    (ns, None when empty), ``truth``, ``ps``, ``as_sets`` (None when absent), every present
    estimator output by stream name (``outputs``), and the registry entries (``estimators``)."""

    bag: Path
    topics: dict[str, Any]
    span_ns: tuple[int, int] | None
    truth: Any
    ps: Any
    as_sets: Any
    outputs: dict[str, Any]
    estimators: dict[str, Registration]

    @property
    def has_truth(self) -> bool:
        return self.truth is not None and len(self.truth) > 0


def read_report_data(bag_path: Path) -> ReportData:
    """The streams of ``bag_path`` the report needs (a bag or MDF directory)."""
    estimators = registrations()
    outputs = [o.name for reg in estimators.values() for o in reg.outputs]
    with open_source(bag_path) as src:
        topics = dict(src.topics)
        span = (src.start_ns, src.end_ns) if src.message_count else None
        got = read_streams(src, ["truth", "ps", "as_sets", *outputs])
    return ReportData(bag=bag_path, topics=topics, span_ns=span, truth=got.get("truth"), ps=got.get("ps"),
                      as_sets=got.get("as_sets"), outputs={n: got[n] for n in outputs if n in got},
                      estimators=estimators)


def utc(t_s: float) -> str:
    """ISO UTC of ``t_s`` to the hundredth of a second."""
    return datetime.fromtimestamp(t_s, tz=UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")[:-4] + "Z"


def fmt(v: float | None, spec: str = ".3f") -> str:
    """``v`` formatted, ``-`` for None."""
    return "-" if v is None else format(v, spec)


def coast_pct(coast: dict[str, Any]) -> str:
    """The coast percentage of a summary's coast entry (``-`` when it has no samples)."""
    cf = coast["coast_fraction"]
    return fmt(None if cf is None else 100 * cf, ".1f")


def coast_cell(coast: dict[str, Any] | None) -> str:
    """``"12.3% of N"`` of a summary's coast entry; ``-`` without one."""
    return "-" if coast is None else f"{coast_pct(coast)}% of {coast['samples']}"


#: The columns of a per-flag table (:func:`flag_row`).
FLAG_COLUMNS = ("flag", "trusted", "records", "median", "p95", "max", "pitch median", "pitch p95")


def flag_row(flag: str, f: dict[str, Any]) -> list[str]:
    """The :data:`FLAG_COLUMNS` of one flag value of a summary (errors in deg, ``-`` for none)."""
    trusted = "-" if f["trusted"] is None else ("yes" if f["trusted"] else "no")
    errors = ("median_deg", "p95_deg", "max_deg", "pitch_median_deg", "pitch_p95_deg")
    return [flag, trusted, str(f["records"]), *(fmt(f[k]) for k in errors)]


def field(data: ReportData, ref: str) -> tuple[Any, np.ndarray] | None:
    """(record, its array) of ``"stream.field"``; None when the field is not declared or the
    stream absent or empty."""
    if not ref:
        return None
    name, _, attr = ref.partition(".")
    record = data.outputs.get(name)
    if record is None or len(record) == 0:
        return None
    return record, np.asarray(getattr(record, attr))


def coast_at(t_flag_s: np.ndarray, flag: np.ndarray, t_s: np.ndarray) -> np.ndarray:
    """(N,) the boolean ``flag`` of its latest sample at or before each of ``t_s`` (False before
    the first)."""
    if t_flag_s.size == 0:
        return np.zeros(t_s.shape, dtype=bool)
    order = np.argsort(t_flag_s, kind="stable")
    i = np.searchsorted(t_flag_s[order], t_s, side="right") - 1
    return np.where(i >= 0, np.asarray(flag, bool)[order][np.maximum(i, 0)], False)


def _score(t_s: np.ndarray, q: np.ndarray, truth: Any, exclude: np.ndarray) -> AttitudeScore:
    good = np.all(np.isfinite(q), axis=1)
    q = np.where(good[:, None], q, np.array([0.0, 0.0, 0.0, 1.0]))
    return score_attitude(t_s, q, truth.t_s, truth.q_gei_body, include=good & ~exclude)


def score(data: ReportData, name: str) -> tuple[AttitudeScore, np.ndarray] | None:
    """(score against truth, in-coast mask) of estimator ``name``'s declared attitude output;
    samples while its declared coast flag is set are not in the statistics.  None without
    truth, without an attitude declaration or without its output."""
    needs = data.estimators[name].report
    att = data.outputs.get(needs.attitude) if needs.attitude else None
    if not data.has_truth or att is None or len(att) == 0:
        return None
    flag = field(data, needs.coast)
    coast = np.zeros(len(att), bool) if flag is None else coast_at(flag[0].t_s, flag[1], att.t_s)
    return _score(att.t_s, att.q_gei_body, data.truth, coast), coast


def score_recorded(data: ReportData) -> AttitudeScore | None:
    """The recorded AS sets (/sampex/as_set) against truth, every set (the onboard ACS issues
    none in coast; their defects are what the comparison shows); None without either."""
    if not data.has_truth or data.as_sets is None or len(data.as_sets) == 0:
        return None
    return _score(data.as_sets.t_s, data.as_sets.q_gei_body, data.truth, np.zeros(len(data.as_sets), bool))


def true_pitch_rad(t_s: np.ndarray, truth: Any, ps: Any) -> np.ndarray | None:
    """(N,) the true pitch at ``t_s``: the true attitude with the PS sets' position and model
    field interpolated to those times (the product's own geometry,
    :func:`~sampex_att_ros.core.ground.pointing.boresight_angles`, boresight +Z); None
    without two PS sets."""
    if ps is None or len(ps) < 2:
        return None
    r = np.stack([np.interp(t_s, ps.t_s, ps.r_gei_m[:, k]) for k in range(3)], axis=1)
    b = np.stack([np.interp(t_s, ps.t_s, ps.b_model_gei_T[:, k]) for k in range(3)], axis=1)
    return boresight_angles(truth_at(truth.t_s, truth.q_gei_body, t_s), r, b)[0]

