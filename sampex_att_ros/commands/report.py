"""``sampex-att report DIR [--json]``: what a replay recorded, scored against truth.

Reads the bag DIR/bag (as ``sampex-att replay BAG --out DIR`` leaves it) and
prints the messages per topic, the ACS coast fraction (/acs/status) and, when
the bag holds truth (/truth/state, simulated days), the attitude error of the
regenerated AS sets (/acs/attitude) and of the recorded ones (/sampex/as_set),
each scored at its own stamp against Slerp-interpolated truth: median, 95th
percentile and maximum of the total error and of the pitch error (the rotation
about the body +Y sunline axis, see :mod:`sampex_att_ros.core.scoring`).
Regenerated sets are scored outside coast (the /acs/status sample in force at
the stamp); recorded sets all (the onboard ACS issues none in coast, and their
defects, e.g. bad quaternions, are what the comparison shows).  Writes
DIR/report/summary.json, DIR/report/summary.md and, with truth,
DIR/report/acs_error.png (error vs time, coast periods shaded).
"""

from __future__ import annotations

import argparse
import json
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SampexAttError

__all__ = [
    "REPORT_FILES",
    "add_parser",
    "build_summary",
    "render_markdown",
    "render_text",
    "run",
    "write_report",
]

#: Files written into DIR/report/.
REPORT_FILES = ("summary.json", "summary.md", "report.html", "acs_error.png")

_SCORED_TOPICS = ("/acs/attitude", "/rtsf/odometry", "/sampex/as_set")
_REASONS = {1: "sun-B sunlit", 2: "sun-B eclipse", 3: "no sun", 4: "bad input", 5: "no ephemeris"}


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p: argparse.ArgumentParser = sub.add_parser(
        "report",
        help="summarise a replay directory (counts, coast, attitude error vs truth)",
        description="Summarise DIR/bag (as sampex-att replay leaves it): messages per topic, ACS coast "
        "fraction and, with truth, the AS-set attitude error; writes DIR/report/.",
    )
    p.add_argument("dir", metavar="DIR", type=Path, help="replay output directory (holds bag/)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON instead of text")
    p.set_defaults(run=run)
    return p


def _utc(t_s: float) -> str:
    return datetime.fromtimestamp(t_s, tz=UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")[:-4] + "Z"


def _read(bag_path: Path) -> dict[str, Any]:
    """Topic table and the streams the report needs (absent ones None)."""
    from ..io.sources import open_source
    from ..io.telemetry_bag import read_streams

    with open_source(bag_path) as src:
        topics = src.topics
        span = (src.start_ns, src.end_ns) if src.message_count else None
        streams = read_streams(src, ["truth", "as_sets", "acs_attitude", "acs_status", "ground_attitude",
                                     "ps", "rtsf_odometry", "rtsf_state"])
    return {
        "topics": topics,
        "span_ns": span,
        "truth": streams.get("truth"),
        "/sampex/as_set": streams.get("as_sets"),
        "/acs/attitude": streams.get("acs_attitude"),
        "/rtsf/odometry": streams.get("rtsf_odometry"),
        "rtsf_state": streams.get("rtsf_state"),
        "status": streams.get("acs_status"),
        "ground": streams.get("ground_attitude"),
        "ps": streams.get("ps"),
    }


def _coast_at(status: Any, t_s: np.ndarray) -> np.ndarray:
    """Coast flag of the latest /acs/status sample at or before each time (False before the first)."""
    if status is None or len(status) == 0:
        return np.zeros(t_s.shape, dtype=bool)
    order = np.argsort(status.t_s, kind="stable")
    i = np.searchsorted(status.t_s[order], t_s, side="right") - 1
    return np.where(i >= 0, status.coast[order][np.maximum(i, 0)], False)


def build_summary(bag_path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """(summary dict for JSON, data for the plot) of the bag at ``bag_path``."""
    from ..core.scoring import coast_fraction, score_attitude

    data = _read(bag_path)
    summary: dict[str, Any] = {
        "bag": str(bag_path),
        "topics": {t: {"type": i.msgtype, "count": i.count} for t, i in data["topics"].items()},
    }
    # span of the header stamps of the streams read (the recorder's bag times may differ)
    stamps = [x.t_s for k in ("truth", "status", *_SCORED_TOPICS) if (x := data[k]) is not None and len(x)]
    if stamps:
        t0, t1 = min(float(t.min()) for t in stamps), max(float(t.max()) for t in stamps)
    elif data["span_ns"] is not None:
        t0, t1 = (ns / 1e9 for ns in data["span_ns"])
    if stamps or data["span_ns"] is not None:
        summary.update(start_utc=_utc(t0), end_utc=_utc(t1), span_s=t1 - t0)
    status = data["status"]
    if status is not None:
        reasons = {_REASONS.get(int(r), str(int(r))):
                   int(np.count_nonzero(status.coast & (status.reason == r)))
                   for r in np.unique(status.reason[status.coast])}
        cf = coast_fraction(status.coast)
        summary["acs_status"] = {"samples": len(status), "coast_fraction": None if math.isnan(cf) else cf,
                                 "coast_by_reason": reasons}
    truth = data["truth"]
    summary["truth"] = truth is not None and len(truth) > 0
    scores: dict[str, Any] = {}
    if summary["truth"]:
        summary["attitude"] = {}
        for topic in _SCORED_TOPICS:
            sets = data[topic]
            if sets is None:
                continue
            # the recorded AS sets were issued by the onboard ACS, never in its coast:
            # only the regenerated ones are checked against the recorded /acs/status
            coast = _coast_at(status, sets.t_s) if topic == "/acs/attitude" else np.zeros(len(sets), bool)
            s = score_attitude(sets.t_s, sets.q_gei_body, truth.t_s, truth.q_gei_body, include=~coast)
            scores[topic] = s
            summary["attitude"][topic] = {
                "messages": len(sets),
                "with_truth": int(np.count_nonzero(np.isfinite(s.total_rad))),
                "in_coast": int(np.count_nonzero(coast)),
                "scored": int(np.count_nonzero(s.included)),
                **{k: getattr(s, k).as_dict() for k in ("total", "roll", "pitch", "yaw")},
            }
        ground = data["ground"]
        if ground is not None and len(ground):
            summary["ground_flags"] = _ground_by_flag(ground, truth, data["ps"])
    return summary, {"status": status, "scores": scores, "data": data}


def true_pitch_rad(ground: Any, truth: Any, ps: Any) -> np.ndarray | None:
    """(N,) the true pitch at the ground records: the true attitude with the PS sets' position
    and model field interpolated to the record times (the product's own geometry,
    :func:`~sampex_att_ros.core.ground.pointing.boresight_angles`); None without PS sets."""
    from ..core.ground.pointing import boresight_angles
    from ..core.scoring import truth_at

    if ps is None or len(ps) < 2:
        return None
    r = np.stack([np.interp(ground.t_s, ps.t_s, ps.r_gei_m[:, k]) for k in range(3)], axis=1)
    b = np.stack([np.interp(ground.t_s, ps.t_s, ps.b_model_gei_T[:, k]) for k in range(3)], axis=1)
    return boresight_angles(truth_at(truth.t_s, truth.q_gei_body, ground.t_s), r, b)[0]


def _ground_by_flag(ground: Any, truth: Any, ps: Any) -> dict[str, Any]:
    """Per Att_Flag: records, attitude error vs truth and |pitch error| (deg) of /ground/attitude.

    The truth pitch uses the same geometry (:func:`~sampex_att_ros.core.ground.pointing.boresight_angles`,
    boresight +Z) with the true attitude and the PS sets' position and model field
    interpolated to the record time.
    """
    from ..core.scoring import score_attitude

    out: dict[str, Any] = {}
    good = np.all(np.isfinite(ground.q_gei_body), axis=1)
    q = np.where(good[:, None], ground.q_gei_body, np.array([0.0, 0.0, 0.0, 1.0]))
    s = score_attitude(ground.t_s, q, truth.t_s, truth.q_gei_body, include=good)
    pitch_true = true_pitch_rad(ground, truth, ps)
    pitch_err = np.full(len(ground), np.nan) if pitch_true is None else np.abs(ground.pitch_rad - pitch_true)
    for flag in np.unique(ground.flag):
        sel = ground.flag == flag
        tot = np.degrees(s.total_rad[sel & s.included])
        pe = np.degrees(pitch_err[sel])
        pe = pe[np.isfinite(pe)]
        out[str(int(flag))] = {
            "records": int(np.count_nonzero(sel)),
            "trusted": bool(ground.trusted[sel][0]),
            "scored": int(tot.size),
            "median_deg": float(np.median(tot)) if tot.size else None,
            "p95_deg": float(np.percentile(tot, 95)) if tot.size else None,
            "max_deg": float(tot.max()) if tot.size else None,
            "pitch_median_deg": float(np.median(pe)) if pe.size else None,
            "pitch_p95_deg": float(np.percentile(pe, 95)) if pe.size else None,
        }
    return out


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "-" if v is None else format(v, spec)


def render_text(summary: dict[str, Any]) -> str:
    """The human-readable report printed by the command."""
    lines = [f"report of {summary['bag']}"]
    if "span_s" in summary:
        lines.append(f"  {summary['start_utc']} .. {summary['end_utc']} ({summary['span_s'] / 3600.0:.2f} h)")
    width = max([len(t) for t in summary["topics"]] + [5])
    lines.append(f"  {'topic':<{width}}  {'messages':>8}")
    lines += [f"  {t:<{width}}  {i['count']:>8}" for t, i in summary["topics"].items()]
    st = summary.get("acs_status")
    if st is None:
        lines.append("acs: no /acs/status in the bag")
    else:
        why = ", ".join(f"{k} {n}" for k, n in st["coast_by_reason"].items())
        cf = st["coast_fraction"]
        pct = _fmt(None if cf is None else 100 * cf, ".1f")
        lines.append(f"acs: {st['samples']} status samples, coast {pct}%" + (f" ({why})" if why else ""))
    if not summary["truth"]:
        lines.append("no truth in the bag (/truth/state absent): attitude not scored")
        return "\n".join(lines)
    att = summary.get("attitude", {})
    if not att:
        lines.append("truth present but no /acs/attitude or /sampex/as_set to score")
        return "\n".join(lines)
    lines.append("attitude error vs truth, deg, /acs/attitude outside coast"
                 " (pitch = about body +Y, the sunline):")
    lines.append(f"  {'source':<15} {'sets':>6} {'scored':>6}  {'total: median':>13} {'p95':>7} {'max':>7}"
                 f"  {'pitch: median':>13} {'p95':>7} {'max':>7}")
    for topic, a in att.items():
        tot, pit = a["total"], a["pitch"]
        lines.append(
            f"  {topic:<15} {a['messages']:>6} {a['scored']:>6}  {_fmt(tot['median_deg']):>13} "
            f"{_fmt(tot['p95_deg']):>7} {_fmt(tot['max_deg']):>7}  {_fmt(pit['median_deg']):>13} "
            f"{_fmt(pit['p95_deg']):>7} {_fmt(pit['max_deg']):>7}"
        )
    flags = summary.get("ground_flags")
    if flags:
        lines.append("/ground/attitude by Att_Flag vs truth, deg (pitch: of particles down the boresight):")
        lines.append(f"  {'flag':>4} {'trusted':>7} {'records':>7}  {'median':>7} {'p95':>7} {'max':>7}"
                     f"  {'pitch median':>12} {'p95':>7}")
        for flag, f in flags.items():
            lines.append(f"  {flag:>4} {'yes' if f['trusted'] else 'no':>7} {f['records']:>7}  "
                         f"{_fmt(f['median_deg']):>7} {_fmt(f['p95_deg']):>7} {_fmt(f['max_deg']):>7}  "
                         f"{_fmt(f['pitch_median_deg']):>12} {_fmt(f['pitch_p95_deg']):>7}")
    return "\n".join(lines)


def render_markdown(summary: dict[str, Any]) -> str:
    """DIR/report/summary.md."""
    out = [f"# Replay report: `{summary['bag']}`", ""]
    if "span_s" in summary:
        out += [f"{summary['start_utc']} to {summary['end_utc']} ({summary['span_s'] / 3600.0:.2f} h)", ""]
    out += ["| topic | type | messages |", "|---|---|---:|"]
    out += [f"| {t} | {i['type']} | {i['count']} |" for t, i in summary["topics"].items()]
    st = summary.get("acs_status")
    if st is not None:
        cf = st["coast_fraction"]
        out += ["", f"ACS: {st['samples']} status samples, coast "
                f"{_fmt(None if cf is None else 100 * cf, '.1f')}%."]
    out.append("")
    if not summary["truth"]:
        out.append("No truth in the bag: attitude not scored.")
    elif summary.get("attitude"):
        out += ["Attitude error vs truth (deg) of the AS sets, /acs/attitude outside coast; "
                "pitch = rotation about body +Y (the sunline).", "",
                "| source | sets | scored | median | p95 | max | rms "
                "| pitch median | pitch p95 | pitch max |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for topic, a in summary["attitude"].items():
            tot, pit = a["total"], a["pitch"]
            out.append(f"| {topic} | {a['messages']} | {a['scored']} | {_fmt(tot['median_deg'])} | "
                       f"{_fmt(tot['p95_deg'])} | {_fmt(tot['max_deg'])} | {_fmt(tot['rms_deg'])} | "
                       f"{_fmt(pit['median_deg'])} | {_fmt(pit['p95_deg'])} | {_fmt(pit['max_deg'])} |")
    flags = summary.get("ground_flags")
    if flags:
        out += ["", "Ground correction (/ground/attitude) by Att_Flag, error vs truth (deg).", "",
                "| flag | trusted | records | median | p95 | max | pitch median | pitch p95 |",
                "|---:|---|---:|---:|---:|---:|---:|---:|"]
        out += [f"| {flag} | {'yes' if f['trusted'] else 'no'} | {f['records']} | {_fmt(f['median_deg'])} | "
                f"{_fmt(f['p95_deg'])} | {_fmt(f['max_deg'])} | {_fmt(f['pitch_median_deg'])} | "
                f"{_fmt(f['pitch_p95_deg'])} |" for flag, f in flags.items()]
    return "\n".join(out) + "\n"


def _plot(path: Path, plot: dict[str, Any]) -> bool:
    """Error of /acs/attitude vs time, coast shaded; False (nothing written) without scores."""
    s = plot["scores"].get("/acs/attitude")
    if s is None or not np.any(np.isfinite(s.total_rad)):
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    status = plot["status"]
    t0 = float(s.t_s[0]) if status is None or len(status) == 0 else min(float(s.t_s[0]), float(status.t_s[0]))
    fig, ax = plt.subplots(figsize=(10, 4))
    try:
        if status is not None and np.any(status.coast):
            ax.fill_between((status.t_s - t0) / 3600.0, 0, 1, where=status.coast, step="post",
                            transform=ax.get_xaxis_transform(), color="tab:orange", alpha=0.25, label="coast")
        th = (s.t_s - t0) / 3600.0
        tiny = 1e-4  # deg: floor for the log axis
        ax.plot(th, np.maximum(np.degrees(s.total_rad), tiny), ".", ms=4, label="total")
        pitch_deg = np.degrees(np.abs(s.axes_rad[:, 1]))
        ax.plot(th, np.maximum(pitch_deg, tiny), ".", ms=4, label="|pitch| (about +Y)")
        ax.set_yscale("log")
        ax.set_xlabel(f"hours since {_utc(t0)}")
        ax.set_ylabel("error vs truth (deg)")
        ax.set_title("/acs/attitude error vs truth")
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
    summary, plot = build_summary(bag_path)
    report_dir = out_dir / "report"
    report_dir.mkdir(exist_ok=True)
    files = [report_dir / "summary.json", report_dir / "summary.md", report_dir / "report.html"]
    files[0].write_text(json.dumps(summary, indent=2) + "\n")
    files[1].write_text(render_markdown(summary))
    from .report_html import write_html

    counts_file = out_dir / "counts.yaml"
    counts = None
    if counts_file.exists():
        import yaml  # type: ignore[import-untyped]

        counts = (yaml.safe_load(counts_file.read_text()) or {}).get("topics")
    write_html(files[2], summary, plot["data"], counts)
    png = report_dir / "acs_error.png"
    if _plot(png, plot):
        files.append(png)
    elif png.exists():
        png.unlink()  # a stale plot of an earlier report
    return summary, files


def run(args: argparse.Namespace) -> int:
    summary, files = write_report(args.dir)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(render_text(summary))
        print("wrote " + ", ".join(str(f) for f in files))
    return 0
