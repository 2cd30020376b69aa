"""The HTML page of ``sampex-att report``: one self-contained file, figures as embedded PNG.

Every section is drawn from what each registered estimator declares
(:class:`~sampex_att_ros.io.registry.ReportNeeds`), only when its streams are in the bag:

1. attitude error against time of every estimator with an attitude output, coast (each
   declared coast flag; without one, the truth's onboard coast) and eclipse shaded;
2. per estimator: its error against truth (log scale) and each field it asks drawn
   (e.g. the onboard ACS's modelled sun-B angle, the RTSF's rate corrections b in deg/h,
   the ground correction's Att_Flag);
3. a declared boresight-pitch field against the true pitch.

Tables: each estimator's outputs and coast fraction, accuracy per estimator and per flag
value (the summary), messages published against recorded per topic (DIR/counts.yaml, as
``sampex-att replay`` leaves it).
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path
from typing import Any

import numpy as np

from .report_data import FLAG_COLUMNS, ReportData, coast_cell, field, flag_row, fmt, score, true_pitch_rad

__all__ = ["shade", "write_html"]

_STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}img{max-width:100%}h2{margin-top:1.6em}"""


def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def shade(ax: Any, t0: float, t: np.ndarray, mask: np.ndarray, color: str, label: str,
          alpha: float = 0.2) -> None:
    """Shade the spans where ``mask`` (at times ``t``, s) is set, on an axis of hours from ``t0``."""
    if mask.any():
        ax.fill_between((t - t0) / 3600.0, 0, 1, where=mask, step="post", transform=ax.get_xaxis_transform(),
                        color=color, alpha=alpha, label=label)


def _display(name: str, values: np.ndarray) -> tuple[np.ndarray, str]:
    """A field in display units by its name's unit suffix (``*_rad`` deg, ``*_rps`` deg/h) and
    its axis label."""
    v = np.asarray(values)
    if name.endswith("_rad"):
        return np.degrees(v.astype(np.float64)), f"{name[:-4]} (deg)"
    if name.endswith("_rps"):
        return np.degrees(v.astype(np.float64)) * 3600.0, f"{name[:-4]} (deg/h)"
    return v, name


def _draw_field(ax: Any, t0: float, ref: str, record: Any, values: np.ndarray) -> None:
    attr = ref.partition(".")[2]
    v, ylabel = _display(attr, values)
    th = (record.t_s - t0) / 3600.0
    style: dict[str, Any] = ({"ls": "none", "marker": ".", "ms": 2} if v.dtype.kind in "biu"
                             else {"ls": "-", "lw": 1})
    if v.ndim == 2:
        for k in range(v.shape[1]):
            ax.plot(th, v[:, k], label=f"{attr}_{'xyz'[k] if v.shape[1] == 3 else k}", **style)
        ax.legend(loc="upper right", fontsize=8)
    else:
        ax.plot(th, v.astype(np.float64), **style)
        if v.dtype.kind in "biu" and v.size:
            ax.set_yticks(sorted(set(int(x) for x in np.unique(v)))[:20])
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def _figures(data: ReportData) -> list[tuple[str, str]]:
    """(title, base64 PNG) of every figure the data allow."""
    import matplotlib  # the plotting library only when a page is drawn (costly to import)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    truth = data.truth if data.has_truth else None
    stamps = [float(x.t_s[0]) for x in (truth, *data.outputs.values()) if x is not None and len(x)]
    out: list[tuple[str, str]] = []
    if not stamps:
        return out
    t0 = float(truth.t_s[0]) if truth is not None else min(stamps)
    scores = {n: sc[0] for n in data.estimators if (sc := score(data, n)) is not None}
    coasts = [(reg.report.label or n, got) for n, reg in data.estimators.items()
              if (got := field(data, reg.report.coast)) is not None]
    tiny = 1e-3  # deg: floor for the log axes
    if scores and truth is not None:
        fig, ax = plt.subplots(figsize=(11, 4))
        try:
            for label, (record, flag) in coasts:
                shade(ax, t0, record.t_s, flag.astype(bool), "tab:orange", f"{label} coast")
            if not coasts:
                shade(ax, t0, truth.t_s, np.asarray(truth.acs_coast, bool), "tab:orange", "onboard coast")
            shade(ax, t0, truth.t_s, np.asarray(truth.in_eclipse, bool), "tab:gray", "eclipse")
            for n, s in scores.items():
                reg = data.estimators[n]
                ax.plot((s.t_s - t0) / 3600.0, np.maximum(np.degrees(s.total_rad), tiny), ".", ms=2,
                        label=f"{reg.report.label or n} ({reg.output(reg.report.attitude).topic})")
            ax.set_yscale("log")
            ax.set_xlabel("hours")
            ax.set_ylabel("attitude error vs truth (deg)")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="upper right", fontsize=8)
            fig.tight_layout()
            out.append(("Attitude error against time", _png(fig)))
        finally:
            plt.close(fig)
    for n, reg in data.estimators.items():
        label = reg.report.label or n
        plots = [(ref, got) for ref in reg.report.plots if (got := field(data, ref)) is not None]
        s_n = scores.get(n)
        panels = (s_n is not None) + len(plots)
        if panels:
            fig, axes = plt.subplots(panels, 1, figsize=(11, 1.2 + 2.2 * panels), sharex=True, squeeze=False)
            try:
                axes = axes[:, 0]
                if s_n is not None:
                    err_deg = np.maximum(np.degrees(s_n.total_rad), tiny)
                    axes[0].plot((s_n.t_s - t0) / 3600.0, err_deg, ".", ms=2)
                    axes[0].set_yscale("log")
                    axes[0].set_ylabel("error vs truth (deg)")
                    axes[0].grid(True, which="both", alpha=0.3)
                for ax, (ref, (record, values)) in zip(axes[s_n is not None:], plots, strict=True):
                    _draw_field(ax, t0, ref, record, values)
                coast = field(data, reg.report.coast)
                if coast is not None:
                    for ax in axes:
                        shade(ax, t0, coast[0].t_s, coast[1].astype(bool), "tab:orange", "coast")
                axes[-1].set_xlabel("hours")
                fig.tight_layout()
                what = ["error vs truth"] if s_n is not None else []
                what += [ref.partition(".")[2] for ref, _ in plots]
                out.append((f"{label} ({n}): {', '.join(what)}", _png(fig)))
            finally:
                plt.close(fig)
        pitch = field(data, reg.report.pitch)
        true_pitch = None if pitch is None or truth is None else true_pitch_rad(pitch[0].t_s, truth, data.ps)
        if pitch is not None and true_pitch is not None:
            fig, ax = plt.subplots(figsize=(11, 3))
            try:
                th = (pitch[0].t_s - t0) / 3600.0
                ax.plot(th, np.degrees(true_pitch), "-", lw=1, color="k", label="truth")
                ax.plot(th, np.degrees(pitch[1]), ".", ms=2, label=label)
                ax.set_ylabel("pitch (deg)")
                ax.set_xlabel("hours")
                ax.legend(loc="upper right", fontsize=8)
                fig.tight_layout()
                out.append((f"Pitch of the boresight: {label} against truth", _png(fig)))
            finally:
                plt.close(fig)
    return out


def _table(head: list[str], rows: list[list[Any]]) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def write_html(path: Path, summary: dict[str, Any], data: ReportData, counts: dict[str, Any] | None) -> None:
    """Write the report page of ``summary`` (and the streams ``data``) to ``path``."""
    span = (f": {summary['start_utc']} to {summary['end_utc']} ({summary['span_s'] / 3600:.2f} h)"
            if "span_s" in summary else "")
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>sampex_att_ros report</title>"
        f"<style>{_STYLE}</style></head><body><h1>Replay report</h1>",
        f"<p>{html.escape(summary['bag'])}{span}</p>",
        "<h2>Estimators</h2>",
    ]
    rows = [[name, e["label"], ", ".join(f"{t} {n}" for t, n in e["outputs"].items()) or "none",
             coast_cell(e.get("coast"))] for name, e in summary["estimators"].items()]
    parts.append(_table(["estimator", "label", "outputs (messages)", "coast"], rows))
    att = summary.get("attitude") or {}
    if att:
        parts.append("<h2>Accuracy per estimator (deg, against truth)</h2>")
        parts.append(_table(
            ["source", "messages", "scored", "median", "p95", "max", "pitch median", "pitch p95"],
            [[t, a["messages"], a["scored"], fmt(a["total"]["median_deg"]), fmt(a["total"]["p95_deg"]),
              fmt(a["total"]["max_deg"]), fmt(a["pitch"]["median_deg"]), fmt(a["pitch"]["p95_deg"])]
             for t, a in att.items()]))
    for name, e in summary["estimators"].items():
        flags = e.get("flags") or {}
        if flags:
            title = f"{e['label']} ({name}) per flag (deg, against truth)"
            parts.append(f"<h2>{html.escape(title)}</h2>")
            parts.append(_table(list(FLAG_COLUMNS), [flag_row(k, f) for k, f in flags.items()]))
    for title, png in _figures(data):
        parts.append(
            f"<h2>{html.escape(title)}</h2><img alt='{html.escape(title)}' src='data:image/png;base64,{png}'>"
        )
    parts.append("<h2>Messages per topic</h2>")
    if counts:
        parts.append(_table(
            ["topic", "published", "recorded", "publisher"],
            [[t, "-" if c.get("published") is None else c["published"], c["recorded"],
              c.get("publisher") or "-"] for t, c in counts.items()]))
    else:
        parts.append(_table(["topic", "type", "messages"],
                            [[t, i["type"], i["count"]] for t, i in summary["topics"].items()]))
    parts.append("</body></html>")
    path.write_text("\n".join(parts))
