"""`sampex-att report DIR`: counts, coast fraction and error vs truth, checked independently.

Bags are built without ROS: a simulated span run through the batch ACS
(pipeline/process.py, what the acs_triad node gives on a replay), a span without
truth, and a constructed bag whose attitude errors are known by design.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sampex_att_ros.commands.cli import main
from sampex_att_ros.core.acs.records import AcsStatusSamples
from sampex_att_ros.core.streams.records import AsSets
from sampex_att_ros.core.streams.truth import TruthSamples
from sampex_att_ros.io.bags import open_bag_writer
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.streams import stream, topic_types
from sampex_att_ros.io.telemetry_bag import write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams
from sampex_att_ros.io.timestamps import stamp_ns
from sampex_att_ros.pipeline.process import process_bag
from sampex_att_ros.sim.engine import simulate
from sampex_att_ros.sim.scenarios import load_scenario

SCENARIO = "coalignment"  # coast periods within the first quarter hour
HOURS = 0.25


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def _hand_errors_deg(q_est: np.ndarray, q_truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Total angle and pitch (about body Y) of dq = conj(q_truth) (x) q_est, by hand (x, y, z, w)."""
    x1, y1, z1, w1 = (-q_truth[:, 0], -q_truth[:, 1], -q_truth[:, 2], q_truth[:, 3])
    x2, y2, z2, w2 = q_est.T
    w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    v = np.column_stack([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
    v *= np.sign(w)[:, None]
    angle = 2.0 * np.arctan2(np.linalg.norm(v, axis=1), np.abs(w))
    pitch = angle * v[:, 1] / np.linalg.norm(v, axis=1)
    return np.degrees(angle), np.degrees(np.abs(pitch))


def _row(text: str, topic: str) -> list[float]:
    """Numbers of the error-table line of ``topic``: sets, scored, 3 total, 3 pitch."""
    line = next(ln for ln in text.splitlines() if ln.strip().startswith(topic) and len(ln.split()) == 9)
    return [float(x) for x in line.split()[1:]]


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    tmp = tmp_path_factory.mktemp("report")
    day = simulate(load_scenario(SCENARIO), hours=HOURS)
    write_telemetry_bag(tmp / "in", TelemetryStreams.from_sim_day(day))
    with open_source(tmp / "in") as src:
        res = process_bag(src, tmp / "run" / "bag")
    code, out, err = run_cli("report", str(tmp / "run"))
    assert code == 0, err
    return {"dir": tmp / "run", "day": day, "res": res, "stdout": out}


def test_counts_and_coast_fraction_match_the_batch_run(simulated: dict[str, Any]) -> None:
    out, res = simulated["stdout"], simulated["res"]
    for topic, n in res.counts.items():
        assert re.search(rf"^\s+{re.escape(topic)}\s+{n}$", out, re.M), topic
    coast = float(np.mean(res.outputs["acs_triad"]["acs_status"].coast))
    assert 0.05 < coast < 0.95  # the scenario coasts: the fraction is a real check
    m = re.search(r"acs_triad: (\d+) /acs/status samples, coast ([\d.]+)%", out)
    assert m is not None, out
    assert int(m.group(1)) == len(res.outputs["acs_triad"]["acs_status"])
    assert float(m.group(2)) == pytest.approx(100 * coast, abs=0.05)
    summary = json.loads((simulated["dir"] / "report" / "summary.json").read_text())
    assert summary["estimators"]["acs_triad"]["coast"]["coast_fraction"] == pytest.approx(coast, abs=1e-12)
    assert summary["topics"]["/acs/attitude"]["count"] == len(res.outputs["acs_triad"]["acs_attitude"])


def test_error_figures_match_an_independent_computation(simulated: dict[str, Any]) -> None:
    outputs, truth = simulated["res"].outputs["acs_triad"], simulated["day"].truth
    att, status = outputs["acs_attitude"], outputs["acs_status"]
    t, q = att.t_s, att.q_gei_body
    # AS sets are stamped with TAM times, which lie on the 5 s truth grid here: no interpolation
    idx = np.searchsorted(truth.t_s, t)
    assert np.all(truth.t_s[idx] == t)
    assert not np.any(status.coast[np.isin(status.t_s, t)])
    total, pitch = _hand_errors_deg(q, truth.q_gei_body[idx])
    row = _row(simulated["stdout"], "/acs/attitude")
    assert row[:2] == [len(t), len(t)]
    want = [np.median(total), np.percentile(total, 95), total.max(),
            np.median(pitch), np.percentile(pitch, 95), pitch.max()]
    np.testing.assert_allclose(row[2:], want, atol=5.1e-4)
    a = json.loads((simulated["dir"] / "report" / "summary.json").read_text())["attitude"]["/acs/attitude"]
    got = [a["total"]["median_deg"], a["total"]["p95_deg"], a["total"]["max_deg"],
           a["pitch"]["median_deg"], a["pitch"]["p95_deg"], a["pitch"]["max_deg"]]
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-9)
    # the recorded onboard AS sets are scored too
    rec = simulated["day"].as_sets
    assert _row(simulated["stdout"], "/sampex/as_set")[:2] == [len(rec), len(rec)]


def test_report_files(simulated: dict[str, Any]) -> None:
    rep = simulated["dir"] / "report"
    for name in ("acs_triad", "rtsf", "ground_correction"):
        assert (rep / f"{name}_error.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (rep / "summary.md").read_text()
    assert "| /acs/attitude |" in md and "/truth/state" in md
    page = (rep / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("data:image/png;base64,") >= 3
    assert "Accuracy per estimator" in page and "ground (ground_correction) per flag" in page
    code, out, _ = run_cli("report", str(simulated["dir"]), "--json")
    assert code == 0 and json.loads(out)["truth"] is True


def _constructed_bag(path: Path) -> dict[str, Any]:
    """Truth every 5 s; AS sets at midpoints pitched by known angles; large errors only in coast."""
    n = 40
    t_truth = 7.0e8 + 5.0 * np.arange(n)
    # truth turns about body Z by 1 deg per sample from a seeded random start
    r0 = Rotation.random(random_state=np.random.default_rng(11))
    q_truth = (r0 * Rotation.from_rotvec(np.outer(np.arange(n), [0.0, 0.0, np.radians(1.0)]))).as_quat()
    zeros, f = np.zeros(n), np.zeros(n, dtype=bool)
    truth = TruthSamples(t_s=t_truth, q_gei_body=q_truth, omega_body_rps=np.zeros((n, 3)),
                         wheel_speed_rps=zeros, mode=np.zeros(n, np.int64), in_eclipse=f,
                         illumination=np.ones(n), acs_coast=f, sun_b_angle_rad=zeros,
                         b_true_gei_T=np.ones((n, 3)))
    t_as = t_truth[:-1] + 2.5
    k = np.arange(n - 1)
    pitch = np.radians(0.01 * (k + 1)) * np.where(k % 2, -1.0, 1.0)
    coast_as = k >= 30
    pitch[coast_as] = np.radians(10.0)  # must be left out of the statistics
    mid = r0 * Rotation.from_rotvec(np.outer(k + 0.5, [0.0, 0.0, np.radians(1.0)]))
    q_as = (mid * Rotation.from_rotvec(np.outer(pitch, [0.0, 1.0, 0.0]))).as_quat()
    status = AcsStatusSamples(t_s=t_as, coast=coast_as, reason=coast_as.astype(np.uint8),
                                 sun_b_angle_rad=np.zeros(n - 1), in_eclipse=np.zeros(n - 1, bool),
                              sun_measured=~coast_as)
    msgs = [("/truth/state", m) for m in stream("truth").to_messages(truth)]
    regenerated = AsSets(t_s=t_as, q_gei_body=q_as)
    msgs += [("/acs/attitude", m) for m in stream("acs_attitude").to_messages(regenerated)]
    msgs += [("/acs/status", m) for m in stream("acs_status").to_messages(status)]
    with open_bag_writer(path) as bag:
        for topic in ("/truth/state", "/acs/attitude", "/acs/status"):
            bag.add_topic(topic, topic_types()[topic])
        for topic, m in sorted(msgs, key=lambda tm: stamp_ns(tm[1].header.stamp)):
            bag.write(topic, stamp_ns(m.header.stamp), m)
    return {"pitch_deg": np.abs(np.degrees(pitch[~coast_as])), "n": n - 1, "n_coast": int(coast_as.sum())}


def test_constructed_errors_and_coast_exclusion(tmp_path: Path) -> None:
    built = _constructed_bag(tmp_path / "bag")
    code, out, err = run_cli("report", str(tmp_path), "--json")
    assert code == 0, err
    s = json.loads(out)
    a = s["attitude"]["/acs/attitude"]
    want = built["pitch_deg"]
    assert (a["messages"], a["in_coast"], a["scored"]) == (built["n"], built["n_coast"], want.size)
    assert a["total"]["median_deg"] == pytest.approx(np.median(want), abs=1e-9)
    assert a["total"]["max_deg"] == pytest.approx(want.max(), abs=1e-9)
    assert a["pitch"]["p95_deg"] == pytest.approx(np.percentile(want, 95), abs=1e-9)
    assert a["roll"]["max_deg"] < 1e-6 and a["yaw"]["max_deg"] < 1e-6
    coast = s["estimators"]["acs_triad"]["coast"]
    assert coast["coast_fraction"] == pytest.approx(built["n_coast"] / built["n"])
    assert "/sampex/as_set" not in s["attitude"]


def test_bag_without_truth(tmp_path: Path, simulated: dict[str, Any]) -> None:
    day = simulated["day"]
    write_telemetry_bag(tmp_path / "in", TelemetryStreams(fss=day.fss, tam=day.tam, ps=day.ps))
    with open_source(tmp_path / "in") as src:
        process_bag(src, tmp_path / "run" / "bag")
    code, out, err = run_cli("report", str(tmp_path / "run"))
    assert code == 0, err
    assert "no truth in the bag" in out
    assert re.search(rf"^\s+/sampex/tam\s+{len(day.tam)}$", out, re.M)
    rep = tmp_path / "run" / "report"
    assert json.loads((rep / "summary.json").read_text())["truth"] is False
    assert not list(rep.glob("*_error.png"))


def test_missing_dir_or_bag_exits_2_naming_the_path(tmp_path: Path) -> None:
    code, _, err = run_cli("report", str(tmp_path / "nope"))
    assert code == 2 and str(tmp_path / "nope") in err
    code, _, err = run_cli("report", str(tmp_path))
    assert code == 2 and str(tmp_path / "bag") in err


def test_ground_rows_by_flag(simulated: dict[str, Any]) -> None:
    ground = simulated["res"].outputs["ground_correction"]["ground_attitude"]
    summary = json.loads((simulated["dir"] / "report" / "summary.json").read_text())
    flags = summary["estimators"]["ground_correction"]["flags"]
    assert sum(f["records"] for f in flags.values()) == len(ground)
    for flag, f in flags.items():
        assert f["records"] == int(np.count_nonzero(ground.flag == int(flag)))
        assert f["trusted"] == (int(flag) in (0, 1, 100, 101))
    assert "ground_correction (ground) by flag" in simulated["stdout"]
