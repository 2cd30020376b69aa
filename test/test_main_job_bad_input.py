"""Bad input to the main job's commands (replay, process, report): one clear error, and
nothing half-written presented as complete."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ros_helpers import REPO, ros_env

from sampex_att_ros.core.streams.records import AsSets, TamSamples
from sampex_att_ros.io.registry import ENV_VAR
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.telemetry_bag import write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams

HERE = Path(__file__).resolve().parent
T0 = 710_553_600.0


def _cli(*args: str, env: dict[str, str] | None = None,
         timeout: float = 240) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sampex_att_ros", *args], env=env or ros_env(),
                          cwd=str(REPO), capture_output=True, text=True, timeout=timeout, check=False)


def _one_error(proc: subprocess.CompletedProcess[str], command: str, *names: str) -> str:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sampex-att {command}: error: "), proc.stderr
    for name in names:
        assert name in lines[0], (name, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def as_tam_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3000 AS sets and TAM samples (no FSS, no PS sets): enough for the crashing toy to die
    while the player is still publishing."""
    rng = np.random.default_rng(11)
    n = 3000
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = T0 + 6.0 * np.arange(n)
    path = tmp_path_factory.mktemp("bad") / "as_tam"
    write_telemetry_bag(path, TelemetryStreams(as_sets=AsSets(t_s=t, q_gei_body=q),
                                               tam=TamSamples(t_s=t + 1.0, b_body_T=rng.normal(size=(n, 3)))))
    return path


@pytest.mark.ros
def test_replay_refuses_a_bag_without_the_topics_an_estimator_needs(as_tam_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "r"
    proc = _cli("replay", str(as_tam_bag), "--out", str(out))
    line = _one_error(proc, "replay", str(as_tam_bag), "nothing for")
    assert "/sampex/" in line
    assert not out.exists()  # refused before anything was written


def test_process_refuses_missing_corrupt_and_topicless_sources(as_tam_bag: Path, tmp_path: Path) -> None:
    missing = tmp_path / "nope.mcap"
    _one_error(_cli("process", str(missing), "--out", str(tmp_path / "a")), "process", str(missing))
    corrupt = tmp_path / "corrupt.mcap"
    corrupt.write_bytes(b"\x89MCAP0\r\n" + os.urandom(256))
    _one_error(_cli("process", str(corrupt), "--out", str(tmp_path / "b")), "process", str(corrupt))
    _one_error(_cli("process", str(as_tam_bag), "--out", str(tmp_path / "c")), "process", "nothing for")
    assert not any((tmp_path / n).exists() for n in ("a", "b", "c", "a.partial", "b.partial", "c.partial"))


@pytest.mark.ros
def test_a_node_crashing_mid_run_fails_the_replay_and_leaves_only_a_partial_recording(
        as_tam_bag: Path, tmp_path: Path) -> None:
    env = ros_env()
    env[ENV_VAR] = "crasher=toy_estimator:CRASHER"
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env["PYTHONPATH"]])
    out = tmp_path / "r"
    proc = _cli("replay", str(as_tam_bag), "--out", str(out), "--nodes", "player,crasher,recorder", env=env)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "replay: error: node crasher exited with code 3" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    # nothing under the names of a complete replay; the partial recording is readable
    assert not (out / "bag").exists() and not (out / "counts.yaml").exists()
    assert f"incomplete recording is kept as {out / 'bag.partial'}" in proc.stderr
    # readable, and less than a whole run (6000 inputs + 3000 outputs); which topic got how far
    # before the stop depends on DDS timing
    with open_source(out / "bag.partial") as src:
        assert 0 < sum(i.count for i in src.topics.values()) < 6000 + 3000
        assert len(list(src.messages())) == sum(i.count for i in src.topics.values())
    # the report refuses the directory: it has no complete bag
    _one_error(_cli("report", str(out)), "report", str(out / "bag"))


def test_report_refuses_a_corrupt_bag(tmp_path: Path) -> None:
    bag = tmp_path / "d" / "bag"
    bag.mkdir(parents=True)
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9, storage_identifier: mcap\n")
    _one_error(_cli("report", str(tmp_path / "d")), "report", str(bag))
    assert not (tmp_path / "d" / "report" / "report.html").exists()
