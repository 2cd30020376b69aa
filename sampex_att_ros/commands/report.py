"""``sampex-att report DIR [--json]``: what a replay recorded, scored against truth.

Reads the bag DIR/bag (as ``sampex-att replay BAG --out DIR`` leaves it) and prints the
messages per topic and a section per registered estimator, drawn from what its registration
declares (:mod:`.report_data`): its outputs with their message counts; the fraction of a
declared coast flag and its reasons; and, when the bag holds truth (/truth/state, simulated
days), the attitude error of its declared attitude output and of the recorded AS sets
(:func:`.report_data.score`): median, 95th percentile and maximum of the total error and of
the pitch error (the rotation about the body +Y sunline axis, see
:mod:`sampex_att_ros.core.scoring`), and per value of a declared flag field (the ground
correction's Att_Flag) the error and the boresight-pitch error.  Writes DIR/report/summary.json,
DIR/report/summary.md, DIR/report/report.html and, with truth, DIR/report/<estimator>_error.png
per estimator with an attitude output (error vs time, coast periods shaded).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml  # type: ignore[import-untyped]

from ..core.errors import SampexAttError
from ..core.scoring import AttitudeScore, ErrorStats, coast_fraction
from ..io.registry import Registration
from ..io.streams import stream
from .cli import add_command
from .report_data import (
    FLAG_COLUMNS,
    ReportData,
    coast_cell,
    coast_pct,
    field,
    flag_row,
    fmt,
    read_report_data,
    score,
    score_recorded,
    true_pitch_rad,
    utc,
)
from .report_html import shade, write_html

__all__ = ["REPORT_FILES", "add_parser", "build_summary", "print_report", "render_markdown", "render_text",
           "run", "write_report"]

#: Files always written into DIR/report/ (plus <estimator>_error.png with truth).
REPORT_FILES = ("summary.json", "summary.md", "report.html")


def add_parser(sub: Any) -> None:
    p = add_command(sub, "report", __doc__, run=run,
                    help="summarise a replay directory (counts, coast, attitude error vs truth)")
    p.add_argument("dir", metavar="DIR", type=Path, help="replay output directory (holds bag/)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON instead of text")


def _counts(data: ReportData, reg: Registration) -> dict[str, int]:
    return {o.topic: data.topics[o.topic].count for o in reg.outputs if o.topic in data.topics}


def _coast(data: ReportData, reg: Registration) -> dict[str, Any] | None:
    """Samples, fraction and reasons of the declared coast flag; None without it."""
    needs = reg.report
    got = field(data, needs.coast)
    if got is None:
        return None
    record, coast = got
    coast = coast.astype(bool)
    reason = field(data, needs.reason)
    labels = dict(needs.reasons)
    by_reason = {} if reason is None else {
        labels.get(int(r), str(int(r))): int(np.count_nonzero(coast & (reason[1] == r)))
        for r in np.unique(reason[1][coast])}
    cf = coast_fraction(coast)
    return {"topic": reg.output(needs.coast.partition(".")[0]).topic, "samples": len(record),
            "coast_fraction": None if math.isnan(cf) else cf, "coast_by_reason": by_reason}


def _attitude_row(s: AttitudeScore, coast: np.ndarray) -> dict[str, Any]:
    return {
        "messages": len(s.t_s),
        "with_truth": int(np.count_nonzero(np.isfinite(s.total_rad))),
        "in_coast": int(np.count_nonzero(coast)),
        "scored": int(np.count_nonzero(s.included)),
        **{k: getattr(s, k).as_dict() for k in ("total", "roll", "pitch", "yaw")},
    }


def _by_flag(data: ReportData, reg: Registration, s: AttitudeScore) -> dict[str, Any]:
    """Per value of the declared flag of the attitude output: records, trusted (when declared),
    attitude error vs truth and |pitch error| (deg, when a pitch field is declared)."""
    needs = reg.report
    att = data.outputs[needs.attitude]
    flags = np.asarray(getattr(att, needs.flags.partition(".")[2]))
    trusted = field(data, needs.trusted)
    pitch = field(data, needs.pitch)
    pitch_true = None if pitch is None else true_pitch_rad(att.t_s, data.truth, data.ps)
    pitch_err = (np.full(len(att), np.nan) if pitch is None or pitch_true is None
                 else np.abs(pitch[1] - pitch_true))
    out: dict[str, Any] = {}
    for flag in np.unique(flags):
        sel = flags == flag
        tot = ErrorStats.from_errors(s.total_rad[sel & s.included]).as_dict()
        pe = ErrorStats.from_errors(pitch_err[sel]).as_dict()
        out[str(int(flag))] = {
            "records": int(np.count_nonzero(sel)),
            "trusted": None if trusted is None else bool(trusted[1][sel][0]),
            "scored": tot["n"],
            **{k: tot[k] for k in ("median_deg", "p95_deg", "max_deg")},
            "pitch_median_deg": pe["median_deg"],
            "pitch_p95_deg": pe["p95_deg"],
        }
    return out


def build_summary(data: ReportData) -> dict[str, Any]:
    """The summary (JSON) of ``data``: topics, span, and per registered estimator its outputs'
    counts, its coast flag's fraction and, with truth, its attitude and flag scores."""
    summary: dict[str, Any] = {
        "bag": str(data.bag),
        "topics": {t: {"type": i.msgtype, "count": i.count} for t, i in data.topics.items()},
    }
    # span of the header stamps of the streams read (the recorder's bag times may differ)
    stamps = [x.t_s for x in (data.truth, data.as_sets, *data.outputs.values()) if x is not None and len(x)]
    if stamps:
        t0, t1 = min(float(t.min()) for t in stamps), max(float(t.max()) for t in stamps)
    elif data.span_ns is not None:
        t0, t1 = (ns / 1e9 for ns in data.span_ns)
    if stamps or data.span_ns is not None:
        summary.update(start_utc=utc(t0), end_utc=utc(t1), span_s=t1 - t0)
    summary["truth"] = data.has_truth
    summary["estimators"] = {}
    attitude: dict[str, Any] = {}
    for name, reg in data.estimators.items():
        part: dict[str, Any] = {"label": reg.report.label or name, "outputs": _counts(data, reg)}
        coast = _coast(data, reg)
        if coast is not None:
            part["coast"] = coast
        scored = score(data, name)
        if scored is not None:
            attitude[reg.output(reg.report.attitude).topic] = _attitude_row(*scored)
            if reg.report.flags:
                part["flags"] = _by_flag(data, reg, scored[0])
        summary["estimators"][name] = part
    recorded = score_recorded(data)
    if recorded is not None:
        attitude[stream("as_sets").topic] = _attitude_row(recorded, np.zeros(len(recorded.t_s), bool))
    if data.has_truth:
        summary["attitude"] = attitude
    return summary


def render_text(summary: dict[str, Any]) -> str:
    """The human-readable report printed by the command."""
    lines = [f"report of {summary['bag']}"]
    if "span_s" in summary:
        lines.append(f"  {summary['start_utc']} .. {summary['end_utc']} ({summary['span_s'] / 3600.0:.2f} h)")
    width = max([len(t) for t in summary["topics"]] + [5])
    lines.append(f"  {'topic':<{width}}  {'messages':>8}")
    lines += [f"  {t:<{width}}  {i['count']:>8}" for t, i in summary["topics"].items()]
    for name, e in summary["estimators"].items():
        outs = ", ".join(f"{t} {n}" for t, n in e["outputs"].items())
        lines.append(f"{name}: " + (f"{outs} messages" if outs else "no output in the bag"))
        if (c := e.get("coast")) is not None:
            why = ", ".join(f"{k} {n}" for k, n in c["coast_by_reason"].items())
            lines.append(f"{name}: {c['samples']} {c['topic']} samples, coast {coast_pct(c)}%"
                         + (f" ({why})" if why else ""))
    if not summary["truth"]:
        lines.append("no truth in the bag (/truth/state absent): attitude not scored")
        return "\n".join(lines)
    att = summary.get("attitude", {})
    if not att:
        lines.append("truth present but no attitude estimate or /sampex/as_set to score")
        return "\n".join(lines)
    lines.append("attitude error vs truth, deg, estimates with a coast flag outside coast"
                 " (pitch = about body +Y, the sunline):")
    lines.append(f"  {'source':<16} {'sets':>6} {'scored':>6}  {'total: median':>13} {'p95':>7} {'max':>7}"
                 f"  {'pitch: median':>13} {'p95':>7} {'max':>7}")
    for topic, a in att.items():
        tot, pit = a["total"], a["pitch"]
        lines.append(
            f"  {topic:<16} {a['messages']:>6} {a['scored']:>6}  {fmt(tot['median_deg']):>13} "
            f"{fmt(tot['p95_deg']):>7} {fmt(tot['max_deg']):>7}  {fmt(pit['median_deg']):>13} "
            f"{fmt(pit['p95_deg']):>7} {fmt(pit['max_deg']):>7}"
        )
    for name, e in summary["estimators"].items():
        flags = e.get("flags")
        if not flags:
            continue
        lines.append(f"{name} ({e['label']}) by flag vs truth, deg (pitch: of particles down the boresight):")
        lines.append(_FLAG_LINE.format(*FLAG_COLUMNS[:-1], "p95"))
        lines += [_FLAG_LINE.format(*flag_row(flag, f)) for flag, f in flags.items()]
    return "\n".join(lines)


#: A line of a per-flag table of :func:`render_text`.
_FLAG_LINE = "  {:>4} {:>7} {:>7}  {:>7} {:>7} {:>7}  {:>12} {:>7}"


def render_markdown(summary: dict[str, Any]) -> str:
    """DIR/report/summary.md."""
    out = [f"# Replay report: `{summary['bag']}`", ""]
    if "span_s" in summary:
        out += [f"{summary['start_utc']} to {summary['end_utc']} ({summary['span_s'] / 3600.0:.2f} h)", ""]
    out += ["| topic | type | messages |", "|---|---|---:|"]
    out += [f"| {t} | {i['type']} | {i['count']} |" for t, i in summary["topics"].items()]
    out += ["", "| estimator | outputs (messages) | coast |", "|---|---|---|"]
    for name, e in summary["estimators"].items():
        outs = ", ".join(f"{t} {n}" for t, n in e["outputs"].items()) or "none"
        out.append(f"| {name} ({e['label']}) | {outs} | {coast_cell(e.get('coast'))} |")
    out.append("")
    if not summary["truth"]:
        out.append("No truth in the bag: attitude not scored.")
    elif summary.get("attitude"):
        out += ["Attitude error vs truth (deg), estimates with a coast flag outside coast; "
                "pitch = rotation about body +Y (the sunline).", "",
                "| source | sets | scored | median | p95 | max | rms "
                "| pitch median | pitch p95 | pitch max |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for topic, a in summary["attitude"].items():
            tot, pit = a["total"], a["pitch"]
            out.append(f"| {topic} | {a['messages']} | {a['scored']} | {fmt(tot['median_deg'])} | "
                       f"{fmt(tot['p95_deg'])} | {fmt(tot['max_deg'])} | {fmt(tot['rms_deg'])} | "
                       f"{fmt(pit['median_deg'])} | {fmt(pit['p95_deg'])} | {fmt(pit['max_deg'])} |")
    for name, e in summary["estimators"].items():
        flags = e.get("flags")
        if not flags:
            continue
        out += ["", f"{name} ({e['label']}) by flag, error vs truth (deg).", "",
                "| " + " | ".join(FLAG_COLUMNS) + " |", "|---:|---|---:|---:|---:|---:|---:|---:|"]
        out += ["| " + " | ".join(flag_row(flag, f)) + " |" for flag, f in flags.items()]
    return "\n".join(out) + "\n"


def _plot(path: Path, data: ReportData, name: str) -> bool:
    """Error of estimator ``name``'s attitude vs time, its coast shaded; False (nothing written)
    without scores."""
    scored = score(data, name)
    if scored is None or not np.any(np.isfinite(scored[0].total_rad)):
        return False
    import matplotlib  # the plotting library only when a figure is drawn (costly to import)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = scored[0]
    reg = data.estimators[name]
    flag = field(data, reg.report.coast)
    t0 = float(s.t_s[0]) if flag is None else min(float(s.t_s[0]), float(flag[0].t_s[0]))
    fig, ax = plt.subplots(figsize=(10, 4))
    try:
        if flag is not None:
            shade(ax, t0, flag[0].t_s, flag[1].astype(bool), "tab:orange", "coast", alpha=0.25)
        th = (s.t_s - t0) / 3600.0
        tiny = 1e-4  # deg: floor for the log axis
        ax.plot(th, np.maximum(np.degrees(s.total_rad), tiny), ".", ms=4, label="total")
        pitch_deg = np.degrees(np.abs(s.axes_rad[:, 1]))
        ax.plot(th, np.maximum(pitch_deg, tiny), ".", ms=4, label="|pitch| (about +Y)")
        ax.set_yscale("log")
        ax.set_xlabel(f"hours since {utc(t0)}")
        ax.set_ylabel("error vs truth (deg)")
        ax.set_title(f"{reg.output(reg.report.attitude).topic} error vs truth")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best")
        fig.tight_layout()
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)
    return True


def write_report(out_dir: Path) -> tuple[dict[str, Any], list[Path]]:
    """Build the summary of ``out_dir``/bag and write ``out_dir``/report/*; returns (summary, files)."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise SampexAttError(f"report directory {out_dir}: no such directory")
    bag_path = out_dir / "bag"
    if not bag_path.exists():
        raise SampexAttError(
            f"report directory {out_dir}: no bag at {bag_path} (run sampex-att replay first)"
        )
    data = read_report_data(bag_path)
    summary = build_summary(data)
    report_dir = out_dir / "report"
    report_dir.mkdir(exist_ok=True)
    files = [report_dir / f for f in REPORT_FILES]
    files[0].write_text(json.dumps(summary, indent=2) + "\n")
    files[1].write_text(render_markdown(summary))
    counts_file = out_dir / "counts.yaml"
    counts = (yaml.safe_load(counts_file.read_text()) or {}).get("topics") if counts_file.exists() else None
    write_html(files[2], summary, data, counts)
    for stale in report_dir.glob("*_error.png"):
        stale.unlink()  # plots of an earlier report
    for name in data.estimators:
        png = report_dir / f"{name}_error.png"
        if _plot(png, data, name):
            files.append(png)
    return summary, files


def print_report(summary: dict[str, Any], files: list[Path]) -> None:
    """What ``report`` prints of a report written (``replay`` prints it too)."""
    print(render_text(summary))
    print("wrote " + ", ".join(str(f) for f in files))


def run(args: argparse.Namespace) -> int:
    summary, files = write_report(args.dir)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print_report(summary, files)
    return 0
