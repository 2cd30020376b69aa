"""`sampex-att simulate` end to end on a short span, and the shipped default bag."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_telemetry_bag import RECORD_FIELDS, assert_same_record

from sampex_att_ros.commands.cli import main
from sampex_att_ros.io.mdf import read_mdf
from sampex_att_ros.io.telemetry_bag import read_telemetry_bag
from sampex_att_ros.io.telemetry_streams import STREAM_TOPICS
from sampex_att_ros.sim.scenarios import scenario_names

SCENARIO = "orr_nominal"
HOURS = 0.25
DEFAULT_BAG = Path(__file__).resolve().parents[1] / "bags" / "default.mcap"
KIND_TELEMETRY_GAP, KIND_MF_GAP, KIND_COAST = 0, 1, 5


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    tmp = tmp_path_factory.mktemp("simulate")
    bag, mdf = tmp / "bag", tmp / "mdf"
    code, out, err = run_cli(
        "simulate", "--scenario", SCENARIO, "--out", str(bag), "--hours", str(HOURS), "--mdf", str(mdf)
    )
    assert code == 0, err
    return {"bag": bag, "mdf": mdf, "stdout": out, "streams": read_telemetry_bag(bag)}


def _gap_loss(events: tuple[Any, ...], kinds: tuple[int, ...], period_s: float) -> int:
    return sum(int(np.ceil((e.end_s - e.start_s) / period_s)) + 1 for e in events if e.kind in kinds)


def test_every_stream_written_with_cadences(simulated: dict[str, Any]) -> None:
    s = simulated["streams"]
    for f in (*RECORD_FIELDS, "truth"):
        assert getattr(s, f) is not None and len(getattr(s, f)) > 0, f
    span = HOURS * 3600.0
    cadences = {"ps": 6.0, "fss": 5.0, "wheel": 5.0, "mta": 5.0, "tam": 5.0, "truth": 5.0}
    for f, period in cadences.items():
        t = getattr(s, f).t_s
        assert np.all(np.diff(t) > 0), f
        assert np.median(np.diff(t)) == pytest.approx(period, abs=1e-6), f
        kinds = (KIND_TELEMETRY_GAP, KIND_MF_GAP) if f == "tam" else (KIND_TELEMETRY_GAP,)
        loss = 0 if f == "truth" else _gap_loss(s.events, kinds, period)
        assert span / period - 1 - loss <= len(t) <= span / period + 1, f
    # RS sets: 6 s accumulations stamped by a jittering clock
    assert abs(len(s.rs) - span / 6.0) <= 2 + _gap_loss(s.events, (KIND_TELEMETRY_GAP,), 6.0)
    assert np.median(np.diff(s.rs.t_s)) == pytest.approx(6.0, abs=0.5)
    # all inside the simulated span
    t0 = min(getattr(s, f).t_s[0] for f in RECORD_FIELDS)
    t1 = max(getattr(s, f).t_s[-1] for f in RECORD_FIELDS)
    assert t1 - t0 <= span + 6.0


def test_summary_lists_counts_and_coast_fraction(simulated: dict[str, Any]) -> None:
    out = simulated["stdout"]
    s = simulated["streams"]
    for topic in ("/sampex/ephemeris", "/sampex/tam", "/truth/state"):
        field = next(k for k, v in STREAM_TOPICS.items() if v == topic)
        assert f"{topic}" in out and f" {len(getattr(s, field))}\n" in out
    assert "coast fraction:" in out and "elapsed:" in out


def test_bag_equals_engine_output(simulated: dict[str, Any]) -> None:
    from sampex_att_ros.sim.engine import simulate
    from sampex_att_ros.sim.scenarios import load_scenario

    day = simulate(load_scenario(SCENARIO), hours=HOURS)
    s = simulated["streams"]
    for f in RECORD_FIELDS:
        assert_same_record(getattr(day, f), getattr(s, f), f)
    assert_same_record(day.truth, s.truth, "truth")
    # events come back in start-time order (bag time = event start)
    expected = sorted(day.events, key=lambda e: e.start_s)
    assert [(e.kind, e.start_s, e.end_s, e.detail) for e in s.events] == [
        (e.kind, e.start_s, e.end_s, e.detail) for e in expected
    ]


def test_mdf_tables_hold_the_same_sets(simulated: dict[str, Any]) -> None:
    back = read_mdf(simulated["mdf"])
    for f in RECORD_FIELDS:
        assert_same_record(getattr(simulated["streams"], f), getattr(back, f), f)
    assert any(p.name.startswith("PS_") for p in simulated["mdf"].iterdir())


def test_existing_output_refused_nothing_written(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    bag.mkdir()
    code, _, err = run_cli("simulate", "--scenario", SCENARIO, "--out", str(bag), "--hours", "0.05")
    assert code == 2 and str(bag) in err and "already exists" in err
    assert list(bag.iterdir()) == []
    mdf = tmp_path / "mdf"
    mdf.mkdir()
    (mdf / "PS_1992190.txt").write_text("x")
    new_bag = tmp_path / "new_bag"
    code, _, err = run_cli(
        "simulate", "--scenario", SCENARIO, "--out", str(new_bag), "--hours", "0.05", "--mdf", str(mdf)
    )
    assert code == 2 and str(mdf) in err and "MDF directory" in err
    assert not new_bag.exists()


def test_bad_mdf_directory_refused_before_anything_is_written(tmp_path: Path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("x")
    cases = {
        afile: "is not a directory",  # an existing regular file
        afile / "mdf": "cannot create",  # under a regular file: mkdir fails
    }
    for i, (mdf, words) in enumerate(cases.items()):
        bag = tmp_path / f"bag{i}"
        code, _, err = run_cli(
            "simulate", "--scenario", SCENARIO, "--out", str(bag), "--hours", "0.05", "--mdf", str(mdf)
        )
        assert code == 2, err
        assert f"MDF directory {mdf}" in err and words in err, err
        assert not bag.exists()
    assert afile.read_text() == "x"


def test_failed_mdf_write_removes_the_bag_and_the_new_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sampex_att_ros.pipeline.simulate as simulate_module
    from sampex_att_ros.core.errors import MdfError

    def broken(directory: Path, streams: object) -> list[Path]:
        raise MdfError(f"MDF directory {directory}: disk full")

    monkeypatch.setattr(simulate_module, "write_mdf", broken)
    bag, mdf = tmp_path / "bag", tmp_path / "new" / "mdf"
    code, _, err = run_cli(
        "simulate", "--scenario", SCENARIO, "--out", str(bag), "--hours", "0.05", "--mdf", str(mdf)
    )
    assert code == 2 and "disk full" in err
    assert not bag.exists() and not (tmp_path / "new").exists()


def test_sqlite3_storage(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    code, _, err = run_cli(
        "simulate", "--scenario", SCENARIO, "--out", str(bag), "--hours", "0.05", "--storage", "sqlite3"
    )
    assert code == 0, err
    assert any(p.suffix == ".db3" for p in bag.iterdir())
    s = read_telemetry_bag(bag)
    assert len(s.ps) == pytest.approx(0.05 * 3600 / 6.0, abs=1) and s.truth is not None


def test_unknown_scenario_lists_known_names(tmp_path: Path) -> None:
    code, _, err = run_cli("simulate", "--scenario", "no_such_scenario", "--out", str(tmp_path / "b"))
    assert code == 2 and "no_such_scenario" in err
    for name in scenario_names():
        assert name in err
    assert not (tmp_path / "b").exists()


def test_list_prints_scenarios() -> None:
    code, out, _ = run_cli("simulate", "--list")
    assert code == 0
    assert [ln.split()[0] for ln in out.splitlines()] == scenario_names()


def test_shipped_default_bag_holds_every_stream_and_a_coast_period() -> None:
    s = read_telemetry_bag(DEFAULT_BAG)
    for f in (*RECORD_FIELDS, "truth"):
        assert getattr(s, f) is not None and len(getattr(s, f)) > 0, f
    assert s.truth.acs_coast.any() and not s.truth.acs_coast.all()
    assert any(e.kind == KIND_COAST for e in s.events)
    assert DEFAULT_BAG.stat().st_size < 5_000_000
