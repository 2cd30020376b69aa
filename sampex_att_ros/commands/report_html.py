"""The HTML page of ``sampex-att report``: one self-contained file, figures as embedded PNG.

Figures (matplotlib, Agg), each drawn only when its streams are in the bag:

1. attitude error against time of TRIAD (/acs/attitude), the RTSF (/rtsf/odometry) and the
   ground correction (/ground/attitude), onboard coast and eclipse shaded;
2. the modelled sun-B angle of the onboard ACS (/acs/status) with the coast gates;
3. the ground correction's Att_Flag over the span;
4. RTSF convergence (its error, log scale) and its rate corrections b (deg/h);
5. pitch of the ground product against the true pitch.

Tables: accuracy per estimator and per flag (the summary), messages published against
recorded per topic (DIR/counts.yaml, as ``sampex-att replay`` leaves it).
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_html"]

_STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}img{max-width:100%}h2{margin-top:1.6em}"""


def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _shade(ax: Any, t0: float, t: np.ndarray, mask: np.ndarray, color: str, label: str) -> None:
    if mask.any():
        ax.fill_between(
            (t - t0) / 3600.0,
            0,
            1,
            where=mask,
            step="post",
            transform=ax.get_xaxis_transform(),
            color=color,
            alpha=0.2,
            label=label,
        )


def _figures(data: dict[str, Any]) -> list[tuple[str, str]]:
    """(title, base64 PNG) of every figure the data allow."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..core.scoring import attitude_error_rad, truth_at
    from .report import true_pitch_rad

    truth, status, ground = data["truth"], data["status"], data["ground"]
    out: list[tuple[str, str]] = []
    if truth is None or len(truth) == 0:
        return out
    t0 = float(truth.t_s[0])
    coast_t = status.t_s if status is not None else truth.t_s
    coast = status.coast if status is not None else truth.acs_coast

    def err_deg(t: np.ndarray, q: np.ndarray) -> np.ndarray:
        good = np.all(np.isfinite(q), axis=1)
        e = np.full(t.shape, np.nan)
        if good.any():
            e[good] = np.degrees(attitude_error_rad(q[good], truth_at(truth.t_s, truth.q_gei_body, t[good])))
        return e

    sources = [
        ("TRIAD (/acs/attitude)", data.get("/acs/attitude")),
        ("RTSF (/rtsf/odometry)", data.get("/rtsf/odometry")),
        ("ground (/ground/attitude)", ground),
    ]
    fig, ax = plt.subplots(figsize=(11, 4))
    try:
        _shade(ax, t0, coast_t, np.asarray(coast, bool), "tab:orange", "onboard coast")
        _shade(ax, t0, truth.t_s, np.asarray(truth.in_eclipse, bool), "tab:gray", "eclipse")
        for label, rec in sources:
            if rec is not None and len(rec):
                ax.plot(
                    (rec.t_s - t0) / 3600.0,
                    np.maximum(err_deg(rec.t_s, rec.q_gei_body), 1e-3),
                    ".",
                    ms=2,
                    label=label,
                )
        ax.set_yscale("log")
        ax.set_xlabel("hours")
        ax.set_ylabel("attitude error vs truth (deg)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        fig.tight_layout()
        out.append(("Attitude error against time", _png(fig)))
    finally:
        plt.close(fig)
    if status is not None and len(status):
        fig, ax = plt.subplots(figsize=(11, 3))
        try:
            _shade(ax, t0, status.t_s, np.asarray(status.in_eclipse, bool), "tab:gray", "eclipse (PS flag)")
            ax.plot(
                (status.t_s - t0) / 3600.0, np.degrees(status.sun_b_angle_rad), "-", lw=1, label="sun-B angle"
            )
            for g, ls in ((5.0, "--"), (175.0, "--"), (40.0, ":"), (140.0, ":")):
                ax.axhline(g, color="k", ls=ls, lw=0.6)
            ax.set_ylabel("deg")
            ax.set_xlabel("hours")
            ax.legend(loc="upper right", fontsize=8)
            fig.tight_layout()
            out.append(("Modelled sun-B angle (coast gates 5/175 deg sunlit, 40/140 deg eclipse)", _png(fig)))
        finally:
            plt.close(fig)
    if ground is not None and len(ground):
        fig, ax = plt.subplots(figsize=(11, 2.6))
        try:
            ax.plot((ground.t_s - t0) / 3600.0, ground.flag, ".", ms=2)
            ax.set_yticks(sorted(set(int(f) for f in np.unique(ground.flag))))
            ax.set_ylabel("Att_Flag")
            ax.set_xlabel("hours")
            fig.tight_layout()
            out.append(("Ground correction flags over the span", _png(fig)))
        finally:
            plt.close(fig)
        true_pitch = true_pitch_rad(ground, truth, data.get("ps"))
        if true_pitch is not None:
            fig, ax = plt.subplots(figsize=(11, 3))
            try:
                th = (ground.t_s - t0) / 3600.0
                ax.plot(th, np.degrees(true_pitch), "-", lw=1, color="k", label="truth")
                ax.plot(th, np.degrees(ground.pitch_rad), ".", ms=2, label="ground product")
                ax.set_ylabel("pitch (deg)")
                ax.set_xlabel("hours")
                ax.legend(loc="upper right", fontsize=8)
                fig.tight_layout()
                out.append(("Pitch of the boresight: ground product against truth", _png(fig)))
            finally:
                plt.close(fig)
    rtsf, state = data.get("/rtsf/odometry"), data.get("rtsf_state")
    if rtsf is not None and len(rtsf) and state is not None and len(state):
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 5), sharex=True)
        try:
            a1.plot((rtsf.t_s - t0) / 3600.0, np.maximum(err_deg(rtsf.t_s, rtsf.q_gei_body), 1e-3), ".", ms=2)
            a1.set_yscale("log")
            a1.set_ylabel("RTSF error (deg)")
            a1.grid(True, which="both", alpha=0.3)
            for k, axis in enumerate("xyz"):
                a2.plot(
                    (state.t_s - t0) / 3600.0, np.degrees(state.b_rps[:, k]) * 3600.0, lw=1, label=f"b_{axis}"
                )
            a2.set_ylabel("rate correction (deg/h)")
            a2.set_xlabel("hours")
            a2.legend(loc="upper right", fontsize=8)
            fig.tight_layout()
            out.append(("RTSF convergence and its Markov rate corrections", _png(fig)))
        finally:
            plt.close(fig)
    return out


def _table(head: list[str], rows: list[list[Any]]) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def _f(v: Any) -> str:
    return "-" if v is None else f"{v:.3f}"


def write_html(
    path: Path, summary: dict[str, Any], data: dict[str, Any], counts: dict[str, Any] | None
) -> None:
    """Write the report page of ``summary`` (and the streams ``data``) to ``path``."""
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>sampex_att_ros report</title>"
        f"<style>{_STYLE}</style></head><body><h1>Replay report</h1>",
        f"<p>{html.escape(summary['bag'])}"
        + (
            f": {summary['start_utc']} to {summary['end_utc']} ({summary['span_s'] / 3600:.2f} h)"
            if "span_s" in summary
            else ""
        )
        + "</p>",
    ]
    att = summary.get("attitude") or {}
    if att:
        parts.append("<h2>Accuracy per estimator (deg, against truth)</h2>")
        parts.append(
            _table(
                ["source", "messages", "scored", "median", "p95", "max", "pitch median", "pitch p95"],
                [
                    [
                        t,
                        a["messages"],
                        a["scored"],
                        _f(a["total"]["median_deg"]),
                        _f(a["total"]["p95_deg"]),
                        _f(a["total"]["max_deg"]),
                        _f(a["pitch"]["median_deg"]),
                        _f(a["pitch"]["p95_deg"]),
                    ]
                    for t, a in att.items()
                ],
            )
        )
    flags = summary.get("ground_flags") or {}
    if flags:
        parts.append("<h2>Ground correction per Att_Flag (deg, against truth)</h2>")
        parts.append(
            _table(
                ["flag", "trusted", "records", "median", "p95", "max", "pitch median", "pitch p95"],
                [
                    [
                        k,
                        "yes" if f["trusted"] else "no",
                        f["records"],
                        _f(f["median_deg"]),
                        _f(f["p95_deg"]),
                        _f(f["max_deg"]),
                        _f(f["pitch_median_deg"]),
                        _f(f["pitch_p95_deg"]),
                    ]
                    for k, f in flags.items()
                ],
            )
        )
    for title, png in _figures(data):
        parts.append(
            f"<h2>{html.escape(title)}</h2><img alt='{html.escape(title)}' src='data:image/png;base64,{png}'>"
        )
    parts.append("<h2>Messages per topic</h2>")
    if counts:
        parts.append(
            _table(
                ["topic", "published", "recorded", "publisher"],
                [
                    [
                        t,
                        "-" if c.get("published") is None else c["published"],
                        c["recorded"],
                        c.get("publisher") or "-",
                    ]
                    for t, c in counts.items()
                ],
            )
        )
    else:
        parts.append(
            _table(
                ["topic", "type", "messages"],
                [[t, i["type"], i["count"]] for t, i in summary["topics"].items()],
            )
        )
    parts.append("</body></html>")
    path.write_text("\n".join(parts))
