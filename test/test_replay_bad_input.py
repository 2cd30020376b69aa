"""Bad input to player and recorder: one clear line naming the culprit, exit code != 0, nothing written.
Also: SIGINT to the recorder mid-replay leaves a readable bag.

The start-up checks run the node's ``main`` in the test process (:func:`start`: what ``python -m
sampex_att_ros.nodes.<node>`` runs and exits with, on a DDS domain of its own); a few cases run the
module as a process, for the exit code and output of the process itself.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from replay_bags import make_replay_bag
from ros_helpers import REPO, NodeProcess, ros_env

from sampex_att_ros.io.bags import open_bag_reader, open_bag_writer
from sampex_att_ros.nodes import player, recorder

pytestmark = pytest.mark.ros


def _run(node: str, *ros_args: str, timeout: float = 60) -> tuple[int, str]:
    proc = subprocess.run(
        [sys.executable, "-m", f"sampex_att_ros.nodes.{node}", "--ros-args", *ros_args],
        env=ros_env(),
        cwd=str(REPO),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    return proc.returncode, proc.stdout + proc.stderr


Start = Callable[..., tuple[int, str]]


@pytest.fixture
def start(monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]) -> Start:
    """``start(node, *ros_args)``: the node's ``main`` (``--ros-args`` and ``ros_args``) in this
    process on a fresh domain; (exit code, everything it wrote to stdout and stderr)."""
    mains = {"player": player.main, "recorder": recorder.main}

    def run(node: str, *ros_args: str) -> tuple[int, str]:
        env = ros_env()
        for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION"):
            monkeypatch.setenv(key, env[key])
        capfd.readouterr()
        code = mains[node]([node, "--ros-args", *ros_args])
        out, err = capfd.readouterr()
        return code, out + err

    return run


def _assert_clear(code: int, out: str, node: str, *names: str) -> None:
    assert code == 2, out
    assert "Traceback" not in out, out
    line = next(x for x in out.splitlines() if x.startswith(f"{node}: error: "))
    for name in names:
        assert name in line, (name, out)


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bags") / "small"
    make_replay_bag(path, n_per_topic=200, seed=3)
    return path


def _copy_bag(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for p in src.iterdir():
        (dst / p.name).write_bytes(p.read_bytes())
    return dst


def _data_file(bag: Path) -> Path:
    return next(p for p in bag.iterdir() if p.name != "metadata.yaml")


def test_missing_bag(tmp_path: Path) -> None:
    bag = tmp_path / "nope"
    code, out = _run("player", "-p", f"bag:={bag}")
    _assert_clear(code, out, "player", str(bag), "no such file")


@pytest.fixture(scope="module")
def small_sqlite_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bags") / "small_sqlite"
    make_replay_bag(path, n_per_topic=200, seed=3, storage="sqlite3")
    return path


@pytest.fixture(params=["mcap", "sqlite3"])
def either_bag(request: pytest.FixtureRequest, small_bag: Path, small_sqlite_bag: Path) -> Path:
    return small_bag if request.param == "mcap" else small_sqlite_bag


def test_corrupt_bag(tmp_path: Path, either_bag: Path, start: Start) -> None:
    bag = _copy_bag(either_bag, tmp_path / "corrupt")
    data = _data_file(bag)
    data.write_bytes(np.random.default_rng(5).bytes(data.stat().st_size))
    code, out = start("player", "-p", f"bag:={bag}")
    _assert_clear(code, out, "player", str(bag))


def test_corrupt_metadata(tmp_path: Path, small_bag: Path, start: Start) -> None:
    bag = _copy_bag(small_bag, tmp_path / "badmeta")
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: [\n")
    code, out = start("player", "-p", f"bag:={bag}")
    _assert_clear(code, out, "player", str(bag), "cannot open")


def test_truncated_bag(tmp_path: Path, either_bag: Path, start: Start) -> None:
    bag = _copy_bag(either_bag, tmp_path / "trunc")
    data = _data_file(bag)
    with data.open("r+b") as f:
        f.truncate(data.stat().st_size * 2 // 3)
    code, out = start("player", "-p", f"bag:={bag}")
    _assert_clear(code, out, "player", str(bag))


def test_topic_type_without_definition(tmp_path: Path, start: Start) -> None:
    bag = tmp_path / "alien"
    with open_bag_writer(bag) as w:
        w.add_topic("/alien/data", "alien_msgs/msg/Blob", msgdef="uint8 x\n", rihs01="RIHS01_" + "0" * 64)
        w.write("/alien/data", 10**9, b"\x00\x01\x00\x00\x07")
    code, out = start("player", "-p", f"bag:={bag}")
    _assert_clear(code, out, "player", "/alien/data", "alien_msgs/msg/Blob")
    assert "FINISHED" not in out


def test_unknown_include_topic(small_bag: Path, start: Start) -> None:
    code, out = start("player", "-p", f"bag:={small_bag}", "-p", "topics:=[/not/there]")
    _assert_clear(code, out, "player", "topics", "/not/there")


@pytest.mark.parametrize(
    ("node", "args", "param"),
    [
        ("player", ["-p", "rate:=-1.0"], "rate"),
        ("player", ["-p", "rate:=fast"], "rate"),
        ("player", ["-p", "window:=0"], "window"),
        ("player", ["-p", "start_offset_s:=-3"], "start_offset_s"),
        ("player", ["-p", "window:=20000", "-p", "qos_depth:=1000"], "window"),
        ("player", ["-p", "delay_s:=-0.5"], "delay_s"),
        ("player", ["-p", "delay_s:=soon"], "delay_s"),
        ("player", ["-p", "start_paused:=maybe"], "start_paused"),
        ("player", ["-p", "start_paused:=1"], "start_paused"),
        ("player", ["-p", "exit_on_finish:=true"], "exit_on_finish"),  # renamed exit_on_finished
        ("recorder", ["-p", "storage:=zip"], "storage"),
        ("recorder", ["-p", "qos_depth:=0"], "qos_depth"),
        ("recorder", ["-p", "topics:=[relative/name]"], "topics"),
    ],
)
def test_invalid_parameter(tmp_path: Path, small_bag: Path, node: str, args: list[str], param: str,
                           start: Start) -> None:
    out_bag = tmp_path / "out"
    base = ["-p", f"bag:={small_bag}"] if node == "player" else ["-p", f"output:={out_bag}"]
    code, out = start(node, *base, *args)
    _assert_clear(code, out, node, f"parameter {param}")
    assert not out_bag.exists()


def test_damaged_middle_of_an_mcap_is_refused_before_publishing(tmp_path: Path, small_bag: Path,
                                                                start: Start) -> None:
    # A reader that stops early without an error: the player's pre-pass compares the counts.
    for k, at in enumerate((0.5, 0.55, 0.6, 0.45, 0.65, 0.4, 0.7)):
        bag = _copy_bag(small_bag, tmp_path / f"damaged{k}")
        data = _data_file(bag)
        raw = bytearray(data.read_bytes())
        off = int(len(raw) * at)
        raw[off : off + 1024] = np.random.default_rng(1).bytes(1024)
        data.write_bytes(bytes(raw))
        code, out = start("player", "-p", f"bag:={bag}")
        _assert_clear(code, out, "player", str(bag))
        assert "FINISHED" not in out
        if "corrupt: read" in out:
            assert re.search(r"corrupt: read \d+ of 200 messages on /sampex/", out), out
            return
    pytest.fail("no damage position gave a silently short read")


@pytest.mark.parametrize(
    ("content", "why"),
    [(None, "no such file"), ("player:\n  ros__parameters:\n    rate: [1\n", "invalid YAML")],
)
def test_bad_params_file(tmp_path: Path, small_bag: Path, content: str | None, why: str) -> None:
    path = tmp_path / "params.yaml"
    if content is not None:
        path.write_text(content)
    code, out = _run("player", "--params-file", str(path), "-p", f"bag:={small_bag}")
    _assert_clear(code, out, "player", f"parameters file {path}", why)
    assert len(out.strip().splitlines()) == 1, out


def test_misspelled_parameter_is_refused(tmp_path: Path, small_bag: Path, start: Start) -> None:
    path = tmp_path / "params.yaml"
    path.write_text(
        f"player:\n  ros__parameters:\n    bag: {small_bag}\n    rat: 0.0\n    use_sim_time: false\n"
    )
    code, out = start("player", "--params-file", str(path))
    _assert_clear(code, out, "player", "parameter rat", "not a parameter of node player")
    assert "use_sim_time" not in out.splitlines()[-1].split("(")[0]
    out_bag = tmp_path / "out"
    code, out = start("recorder", "-p", f"output:={out_bag}", "-p", "stroage:=sqlite3")
    _assert_clear(code, out, "recorder", "parameter stroage")
    assert not out_bag.exists()


def test_recorder_listed_topic_without_type_definition(tmp_path: Path) -> None:
    # nav_msgs/msg/Goals has rclpy type support but no definition in the bag type store.
    out_bag = tmp_path / "out"
    env = ros_env()
    pub = NodeProcess("probe", env=env, log_path=tmp_path / "probe.log")
    pub.cmd = [sys.executable, str(REPO / "test" / "replay_probe.py"), "advertise", "--out",
               str(tmp_path / "probe.jsonl"), "--topic", "/goals", "--type", "nav_msgs/msg/Goals"]
    rec = NodeProcess("recorder", ["-p", f"output:={out_bag}", "-p", "topics:=[/goals]"], env=env,
                      log_path=tmp_path / "rec.log")
    with pub, rec:
        assert rec.wait(timeout=60) == 2, rec.output
    _assert_clear(2, rec.output, "recorder", "parameter topics", "/goals", "nav_msgs/msg/Goals")
    assert not out_bag.exists()


def test_recorder_refuses_existing_output(tmp_path: Path, small_bag: Path) -> None:
    before = sorted((p.name, p.stat().st_size) for p in small_bag.iterdir())
    code, out = _run("recorder", "-p", f"output:={small_bag}")
    _assert_clear(code, out, "recorder", str(small_bag), "exists")
    assert sorted((p.name, p.stat().st_size) for p in small_bag.iterdir()) == before


def test_recorder_missing_output_parameter(tmp_path: Path) -> None:
    code, out = _run("recorder")
    _assert_clear(code, out, "recorder", "parameter output")


@pytest.mark.parametrize(("storage", "signum"), [("mcap", signal.SIGINT), ("sqlite3", signal.SIGTERM)])
def test_signal_mid_replay_leaves_readable_bag(tmp_path: Path, storage: str, signum: int) -> None:
    src, out = tmp_path / "in", tmp_path / "out"
    total = make_replay_bag(src, n_per_topic=600, seed=11)
    env = ros_env()
    # rate 100: 20 bag steps (140 messages) per second, so the replay lasts ~30 s.
    rec = NodeProcess(
        "recorder",
        ["-p", f"output:={out}", "-p", f"storage:={storage}"],
        env=env,
        log_path=tmp_path / "recorder.log",
    )
    play = NodeProcess(
        "player",
        ["-p", f"bag:={src}", "-p", "rate:=100.0", "-p", "wait_for:=[recorder]"],
        env=env,
        log_path=tmp_path / "player.log",
    )
    with rec, play:
        assert rec.wait_for_output("ready:", timeout=60), rec.output
        time.sleep(2.0)  # let some messages arrive; the assertions below hold for any number > 0
        assert rec.running() and play.running()
        assert rec.proc is not None
        os.killpg(rec.proc.pid, signum)
        assert rec.wait(timeout=30) == 0, rec.output
        assert "stop requested" in rec.output
    assert "Traceback" not in rec.output
    with open_bag_reader(out) as bag:
        counts = {t: i.count for t, i in bag.topics.items()}
        msgs = list(bag.messages())
        for m in msgs:
            bag.deserialize(m)
    assert 0 < len(msgs) < total
    assert sum(counts.values()) == len(msgs)


RUNTIME_SET = """
from dataclasses import dataclass

import rclpy
from rclpy.parameter import Parameter
from sampex_att_ros.core.config_fields import Config, param
from sampex_att_ros.nodes.common import ProjectNode


@dataclass(frozen=True)
class CheckerConfig(Config):
    rate: float = param(1.0, lo=0.0, settable=True, description="speed")
    topics: tuple[str, ...] = param((), settable=True, description="topics")


rclpy.init()
node = ProjectNode("checker", (CheckerConfig,))
bad = node.set_parameters([Parameter("rate", Parameter.Type.DOUBLE, -2.0)])[0]
good = node.set_parameters([Parameter("rate", Parameter.Type.INTEGER, 3)])[0]
lst = node.set_parameters([Parameter("topics", Parameter.Type.STRING_ARRAY, ["/a"])])[0]
described = node.describe_parameter("rate").description
print("BAD", bad.successful, bad.reason)
print("GOOD", good.successful, node.params["rate"], node.params["topics"], lst.successful)
print("DESC", described)
node.destroy_node()
rclpy.shutdown()
"""


def test_runtime_parameter_set_is_validated() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", RUNTIME_SET],
        env=ros_env(),
        cwd=str(REPO),
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = dict(line.split(" ", 1) for line in proc.stdout.splitlines())
    assert lines["BAD"].startswith("False parameter rate: expected a finite number >= 0")
    assert lines["GOOD"] == "True 3.0 ['/a'] True"
    assert lines["DESC"] == "speed"


def test_shared_section_names_are_not_refused(tmp_path: Path, start: Start) -> None:
    # One params file for every node: a /** name that the player does not declare (the
    # recorder's storage) is only warned about; the player goes on to its own checks.
    path = tmp_path / "params.yaml"
    missing = tmp_path / "no_such_bag"
    path.write_text(
        "/**:\n  ros__parameters:\n    use_sim_time: false\n    storage: sqlite3\n"
        f"player:\n  ros__parameters:\n    bag: {missing}\n"
    )
    code, out = start("player", "--params-file", str(path))
    _assert_clear(code, out, "player", f"bag {missing}", "no such file or directory")
    assert "not a parameter" not in out
    assert "/** section: storage not used by node player" in out


def test_a_hung_teardown_ends_the_node_process_with_its_exit_code() -> None:
    """run_node's teardown watchdog: a node whose DDS teardown blocks (here: a process that
    sleeps where destroy_node would return) still exits, with the node's code and one line."""
    code = ("import time\n"
            "import sampex_att_ros.nodes.common as c\n"
            "c.TEARDOWN_TIMEOUT_S = 0.2\n"
            "c._teardown_watchdog('player', 7)\n"
            "time.sleep(60)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=str(REPO), capture_output=True, text=True,
                          timeout=50, check=False)
    assert proc.returncode == 7
    assert proc.stderr.strip() == "player: DDS teardown did not finish within 0.2 s; exiting with code 7"
