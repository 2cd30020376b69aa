"""A toy estimator added from outside the package (the registry's environment variable) is
available to process, replay and the node launcher with no other edit."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ros_helpers import REPO, ros_env

from sampex_att_ros.core.streams.records import AsSets, TamSamples
from sampex_att_ros.estimators import ENV_VAR
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.telemetry_bag import read_streams, write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams

HERE = Path(__file__).resolve().parent
T0 = 710_553_600.0


def _env() -> dict[str, str]:
    env = ros_env()
    env[ENV_VAR] = "toy=toy_estimator:TOY"
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env["PYTHONPATH"]])
    return env


def _cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sampex_att_ros.cli", *args], env=env, cwd=str(REPO),
                          capture_output=True, text=True, timeout=240, check=False)


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    rng = np.random.default_rng(7)
    q = rng.normal(size=(40, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = T0 + 6.0 * np.arange(40)
    path = tmp_path_factory.mktemp("toy") / "in"
    write_telemetry_bag(path, TelemetryStreams(
        as_sets=AsSets(t_s=t, q_gei_body=q), tam=TamSamples(t_s=t + 1.0, b_body_T=rng.normal(size=(40, 3)))))
    return path


def test_process_runs_the_toy(bag: Path, tmp_path: Path) -> None:
    proc = _cli(_env(), "process", str(bag), "--out", str(tmp_path / "p"), "--estimators", "toy",
                "--set", "toy.negate=true")
    assert proc.returncode == 0, proc.stderr
    with open_source(tmp_path / "p") as src:
        got = read_streams(src, ["acs_attitude", "as_sets"])
    np.testing.assert_array_equal(got["acs_attitude"].t_s, got["as_sets"].t_s)
    np.testing.assert_array_equal(got["acs_attitude"].q_gei_body, -got["as_sets"].q_gei_body)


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
def test_replay_starts_the_toy_as_a_node(bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "r"
    proc = _cli(_env(), "replay", str(bag), "--out", str(out), "--nodes", "player,toy,recorder")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "/acs/attitude" in proc.stdout and "toy" in proc.stdout
    with open_source(out / "bag") as src:
        got = read_streams(src, ["acs_attitude", "as_sets"])
    np.testing.assert_array_equal(got["acs_attitude"].t_s, got["as_sets"].t_s)
    np.testing.assert_array_equal(got["acs_attitude"].q_gei_body, got["as_sets"].q_gei_body)
    assert "Traceback" not in (out / "logs" / "toy.log").read_text()
