"""docs/results.md, the bench targets (bench/targets.py, tools/targets.py) and the README.

docs/results.md is what tools/targets.py generates from bench/results/*.json; every
declared target names a figure its bench's JSON holds; ``--missed`` prints exactly the rows
the document marks miss; the README stays a newcomer's page (<= 300 lines, the two
commands, links that resolve).
"""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
RESULTS_DOC = REPO / "docs" / "results.md"


def _tool() -> ModuleType:
    """tools/targets.py, loaded by path (tools/ is a directory of scripts)."""
    spec = importlib.util.spec_from_file_location("tools_targets", REPO / "tools" / "targets.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


tool = _tool()


def _json_keys(node: Any) -> set[str]:
    """Every dict key anywhere in a JSON document."""
    if isinstance(node, dict):
        return set(node) | {k for v in node.values() for k in _json_keys(v)}
    if isinstance(node, list):
        return {k for v in node for k in _json_keys(v)}
    return set()


def _missed_rows_of_doc(text: str) -> list[tuple[str, str, str]]:
    """(bench, figure, measured) of every table row of docs/results.md marked miss."""
    rows, bench = [], ""
    for line in text.splitlines():
        if line.startswith("## "):
            bench = line[3:] if " " not in line[3:] else "no bench"
        if line.startswith("| ") and "| **miss** |" in line:
            cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            measured = "not measured" if bench == "no bench" else cells[1]
            rows.append((bench, cells[0], measured))
    return rows


def test_results_doc_is_what_the_bench_results_generate() -> None:
    assert RESULTS_DOC.read_text() == tool.document(tool.all_rows()), (
        "docs/results.md is stale: run python tools/targets.py")


def test_check_fails_with_one_line_on_a_stale_doc(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    stale = tmp_path / "results.md"
    stale.write_text(RESULTS_DOC.read_text() + "edited by hand\n")
    monkeypatch.setattr(tool, "DOC", stale)
    assert tool.main(["--check"]) == 1
    assert len(capsys.readouterr().out.strip().splitlines()) == 1
    monkeypatch.setattr(tool, "DOC", RESULTS_DOC)
    assert tool.main(["--check"]) == 0


def test_every_target_names_a_figure_its_bench_json_holds() -> None:
    for t in tool.TARGETS.values():
        if t.bench is None:
            assert t.figure is None, f"{t.key}: a figure with no bench"
            continue
        path = tool.RESULTS / f"{t.bench}.json"
        assert path.exists(), f"{t.key}: {path.name} does not exist"
        assert (REPO / "bench" / f"{t.bench}.py").exists(), f"{t.key}: no bench/{t.bench}.py"
        assert t.figure is not None, f"{t.key}: bench {t.bench} but no figure"
        doc = json.loads(path.read_text())
        hits = tool.resolve(doc, t.figure)
        numbers = [(caps, v) for caps, v in hits if tool._number(v) is not None]
        assert numbers, f"{t.key}: {t.figure} names no figure in {path.name}"
        if isinstance(t.limit, tool.Ref):
            for caps, _ in numbers:
                ref = tool.resolve(doc, t.limit.path, caps)
                assert len(ref) == 1 and tool._number(ref[0][1]) is not None, (
                    f"{t.key}: the limit {t.limit.path} {caps} is not one figure")


def test_bench_results_carry_no_target_of_their_own() -> None:
    """Targets are declared once, in bench/targets.py: no bench JSON restates one."""
    for path in sorted(tool.RESULTS.glob("*.json")):
        keys = _json_keys(json.loads(path.read_text()))
        assert not {k for k in keys if str(k).startswith("target")}, f"{path.name} declares targets"


def test_missed_prints_exactly_the_rows_marked_miss(capsys: pytest.CaptureFixture[str]) -> None:
    assert tool.main(["--missed"]) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    marked = _missed_rows_of_doc(RESULTS_DOC.read_text())
    assert len(printed) == len(marked)
    for line, (bench, figure, measured) in zip(printed, marked, strict=True):
        assert line.startswith(f"{bench}: {figure}: {measured} (target "), (line, bench, figure, measured)
    rows = tool.all_rows()
    assert len(printed) == sum(r.status == tool.MISS for r in rows)
    assert all(r.status in (tool.PASS, tool.MISS) for r in rows)


def test_missed_runs_as_the_before_stop_check_runs_it() -> None:
    done = subprocess.run([sys.executable, str(REPO / "tools" / "targets.py"), "--missed"],
                          capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("\n") == RESULTS_DOC.read_text().count("| **miss** |")


def test_figure_paths() -> None:
    doc = {"days": [{"kind": "sim", "doy": 250, "e": -0.2}, {"kind": "sim", "doy": 280, "e": 0.1},
                    {"kind": "maker", "doy": 250, "e": 0.3}],
           "rows": [{"q": "a: x (deg)", "value": 1.0, "values": [2.0, -3.0]},
                    {"q": "a: y (deg)", "value": 0.5, "values": [2.0, 3.0]}],
           "per": {"0": {"m": 0.4}, "1": {"m": 0.6}, "2": {"m": 9.0}}}
    # several bracket groups hold on the same element
    assert tool.resolve(doc, "days[kind=sim][doy=250].e") == [((), -0.2)]
    assert tool.resolve(doc, "days[kind={}][doy=250].e") == [(("sim",), -0.2), (("maker",), 0.3)]
    assert tool.resolve(doc, "days[kind=maker][doy=280].e") == []
    assert [c for c, _ in tool.resolve(doc, "per.{0|1}.m")] == [("0",), ("1",)]
    assert tool.resolve(doc, "rows[q=a: x*].values.1") == [((), -3.0)]
    assert tool.resolve(doc, "rows[q=a: {} (deg)].value") == [(("x",), 1.0), (("y",), 0.5)]


def test_targets_judge_figures() -> None:
    T, Ref = tool.Target, tool.Ref
    below = T("k", "b", "per.{0|1}.m", "<", 0.5, "deg", "issue 0", "flag {}")
    rows = tool.evaluate(below, {"per": {"0": {"m": 0.4}, "1": {"m": 0.6}}})
    assert [(r.captures, r.status) for r in rows] == [(("0",), tool.PASS), (("1",), tool.MISS)]
    assert rows[1].figure == "flag 1"
    absent = tool.evaluate(T("k", "b", "nowhere", "<", 1.0, "s", "issue 0", "x"), {"a": 1})
    assert [(r.value, r.status) for r in absent] == [(None, tool.MISS)]
    assert [r.status for r in tool.evaluate(below, None)] == [tool.MISS]
    sign = T("k", "b", "rows[q=a: {} (deg)].values.0", "opposite sign to",
             Ref("rows[q=a: {} (deg)].values.1", "theirs"), "", "issue 0", "{}")
    doc = {"rows": [{"q": "a: x (deg)", "values": [2.0, -3.0]}, {"q": "a: y (deg)", "values": [2.0, 3.0]}]}
    assert [(r.captures, r.limit, r.status) for r in tool.evaluate(sign, doc)] == [
        (("x",), -3.0, tool.PASS), (("y",), 3.0, tool.MISS)]
    assert T("k", "b", "f", "<", 1.0, "s", "s", "w", absolute=True).met(-0.5)
    assert not T("k", "b", "f", "<", 1.0, "s", "s", "w").met(float("nan"))
    assert T("k", "b", "f", "==", True, "", "s", "w").met(True)
    with pytest.raises(ValueError, match="comparison"):
        T("k", "b", "f", "~", 1.0, "s", "s", "w")


def test_readme_is_a_newcomers_page() -> None:
    text = README.read_text()
    assert len(text.splitlines()) <= 300
    assert "make demo" in text and "make test" in text
    for link in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):
        if not link.startswith("http"):
            assert (REPO / link).exists(), f"README links to {link}, which does not exist"
