"""A toy estimator with its own new output stream, added from outside the package (its module
test/toy_estimator.py and one registry entry through the environment variable, nothing else),
runs in ``sampex-att process``, as a node over DDS (the generic estimator node with the
player and the recorder, under ``sampex-att replay``), in the launch file's graph, and shows
in ``sampex-att report``: the "Adding an estimator" section of docs/ARCHITECTURE.md."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import os
import subprocess
import sys
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ros_helpers import REPO, ros_env
from toy_estimator import MSGTYPE, TOPIC, TOY

from sampex_att_ros.commands.cli import main
from sampex_att_ros.core.errors import EstimatorLoadError
from sampex_att_ros.core.streams.records import AsSets, TamSamples
from sampex_att_ros.io.registry import BUILTIN, ENV_VAR, Registration, ReportNeeds
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.streams import stream
from sampex_att_ros.io.telemetry_bag import read_streams, write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams

HERE = Path(__file__).resolve().parent
T0 = 710_553_600.0
N = 40
ENTRY = "toy=toy_estimator:TOY"


def _env() -> dict[str, str]:
    env = ros_env()
    env[ENV_VAR] = ENTRY
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env["PYTHONPATH"]])
    return env


def _cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sampex_att_ros", *args], env=env, cwd=str(REPO),
                          capture_output=True, text=True, timeout=240, check=False)


def _run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """The toy registered in this process (test/ is on sys.path: toy_estimator imports)."""
    monkeypatch.setenv(ENV_VAR, ENTRY)


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    rng = np.random.default_rng(7)
    q = rng.normal(size=(N, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = T0 + 6.0 * np.arange(N)
    path = tmp_path_factory.mktemp("toy") / "in"
    write_telemetry_bag(path, TelemetryStreams(
        as_sets=AsSets(t_s=t, q_gei_body=q), tam=TamSamples(t_s=t + 1.0, b_body_T=rng.normal(size=(N, 3)))))
    return path


def _read(path: Path, name: str) -> Any:
    with open_source(path) as src:
        return read_streams(src, [name])[name]


def _expected(bag: Path, sign: float) -> tuple[np.ndarray, np.ndarray]:
    tam = _read(bag, "tam")
    return tam.t_s, sign * tam.b_body_T / np.linalg.norm(tam.b_body_T, axis=1, keepdims=True)


def test_the_toy_stream_is_a_row_of_the_stream_table(registered: None) -> None:
    s = stream("toy_field")
    assert (s.topic, s.msgtype, s.role, s.record.__name__) == (TOPIC, MSGTYPE, "estimate", "FieldDirections")


def test_process_runs_the_toy(registered: None, bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "p" / "bag"
    code, _, err = _run_cli("process", str(bag), "--out", str(out), "--estimators", "toy",
                            "--set", "toy.negate=true")
    assert code == 0, err
    got = _read(out, "toy_field")
    t, u = _expected(bag, -1.0)
    np.testing.assert_array_equal(got.t_s, t)
    np.testing.assert_allclose(got.u_body, u, rtol=0, atol=1e-15)


def test_the_report_shows_the_toy(registered: None, bag: Path, tmp_path: Path) -> None:
    code, _, err = _run_cli("process", str(bag), "--out", str(tmp_path / "bag"), "--estimators", "toy")
    assert code == 0, err
    code, out, err = _run_cli("report", str(tmp_path))
    assert code == 0, err
    assert f"toy: {TOPIC} {N} messages" in out
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert summary["estimators"]["toy"] == {"label": "field direction", "outputs": {TOPIC: N}}
    page = (tmp_path / "report" / "report.html").read_text()
    assert "field direction (toy): u_body" in page and TOPIC in page


def test_the_launch_file_starts_the_toy_as_the_generic_estimator_node(
        registered: None, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """graph.launch.py's node list, with stand-ins for the launch packages (not installed here)."""
    made: list[dict[str, Any]] = []

    class LaunchConfiguration:
        def __init__(self, name: str) -> None:
            self.name = name

        def perform(self, context: dict[str, str]) -> str:
            return context[self.name]

    def module(name: str, **attrs: Any) -> types.ModuleType:
        m = types.ModuleType(name)
        m.__dict__.update(attrs)
        return m

    def anything(*args: Any, **kwargs: Any) -> tuple[Any, ...]:
        return args

    stand_ins = {
        "launch": module("launch", LaunchDescription=list),
        "launch.actions": module("launch.actions", DeclareLaunchArgument=anything, OpaqueFunction=anything,
                                 RegisterEventHandler=anything),
        "launch.event_handlers": module("launch.event_handlers", OnProcessExit=anything),
        "launch.substitutions": module("launch.substitutions", LaunchConfiguration=LaunchConfiguration),
        "launch_ros": module("launch_ros"),
        "launch_ros.actions": module("launch_ros.actions", Node=lambda **kw: made.append(kw)),
        "ament_index_python.packages": module("ament_index_python.packages",
                                              get_package_share_directory=lambda pkg: str(REPO)),
    }
    for name, m in stand_ins.items():
        monkeypatch.setitem(sys.modules, name, m)
    spec = importlib.util.spec_from_file_location("graph_launch", REPO / "launch" / "graph.launch.py")
    assert spec is not None and spec.loader is not None
    launch_file = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch_file)
    launch_file._graph({"namespace": "", "rate": "0", "output": str(tmp_path / "out"), "bag": "in"})
    by_name = {n["name"]: n for n in made}
    assert list(by_name) == ["recorder", *BUILTIN, "toy", "player"]
    assert (by_name["toy"]["executable"], by_name["toy"]["arguments"]) == ("estimator", ["toy"])
    assert "toy" in by_name["player"]["parameters"][-1]["wait_for"]


def test_a_registration_names_only_fields_of_its_outputs() -> None:
    with pytest.raises(EstimatorLoadError, match=r"'toy_state\.u_body' is not 'output\.field'"):
        Registration(spec=TOY.spec, outputs=TOY.outputs, report=ReportNeeds(plots=("toy_state.u_body",)))
    with pytest.raises(EstimatorLoadError, match="attitude output 'toy_state' is not declared"):
        Registration(spec=TOY.spec, outputs=TOY.outputs, report=ReportNeeds(attitude="toy_state"))


def test_unregistered_or_broken_estimators_are_errors(bag: Path, tmp_path: Path) -> None:
    env = ros_env()
    proc = _cli(env, "process", str(bag), "--out", str(tmp_path / "x"), "--estimators", "toy")
    assert proc.returncode == 2 and "estimator 'toy': not registered" in proc.stderr, proc.stderr
    env[ENV_VAR] = "toy=no_such_module:TOY"
    proc = _cli(env, "process", str(bag), "--out", str(tmp_path / "y"))
    assert proc.returncode == 2 and "cannot import module no_such_module" in proc.stderr, proc.stderr
    assert proc.stderr.count("\n") == 1
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


@pytest.mark.ros
def test_replay_runs_the_toy_as_a_node_over_dds(registered: None, bag: Path, tmp_path: Path) -> None:
    """The player, the generic estimator node running the toy, and the recorder, on a DDS domain of
    their own: the recording holds the toy's stream as ``process`` writes it, and the report
    replay writes shows it."""
    out = tmp_path / "r"
    proc = _cli(_env(), "replay", str(bag), "--out", str(out), "--nodes", "player,toy,recorder")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert TOPIC in proc.stdout
    got = _read(out / "bag", "toy_field")
    t, u = _expected(bag, 1.0)
    np.testing.assert_array_equal(got.t_s, t)
    np.testing.assert_allclose(got.u_body, u, rtol=0, atol=1e-15)
    assert "Traceback" not in (out / "logs" / "toy.log").read_text()
    summary = json.loads((out / "report" / "summary.json").read_text())
    assert summary["estimators"]["toy"]["outputs"] == {TOPIC: N}
