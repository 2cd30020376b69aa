"""player -> DDS -> recorder at rate 0 loses nothing and changes nothing (mcap and sqlite3, either
executor)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from replay_bags import TOPICS, make_replay_bag
from ros_helpers import REPO, NodeProcess, ros_env

from sampex_att_ros.io.bags import open_bag_reader

pytestmark = pytest.mark.ros

#: Flow-control window and queue depths of the round trip: small, so that the window binds.
WINDOW, DEPTH = 20, 40
#: The recorder's ack_every in the round trip: above the bag's message count, so the recorder
#: acknowledges only on its 50 ms ack timer (nodes/flow.py) and the player, at most WINDOW
#: messages per topic ahead, has to wait unless it publishes below 7 * WINDOW / 50 ms =
#: 2,800 msg/s.
ACK_EVERY = 100_000


def _plain(v: Any) -> Any:
    """A rosbags message as nested plain Python values (numpy arrays as lists)."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if hasattr(v, "__dataclass_fields__"):
        return {k: _plain(getattr(v, k)) for k in v.__dataclass_fields__ if k != "__msgtype__"}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _load(path: Path) -> tuple[dict[str, str], dict[str, list[bytes]], dict[str, list[Any]]]:
    types, raw, values, _ = _load_timed(path)
    return types, raw, values


def _load_timed(
    path: Path,
) -> tuple[dict[str, str], dict[str, list[bytes]], dict[str, list[Any]], dict[str, list[int]]]:
    raw: dict[str, list[bytes]] = {}
    values: dict[str, list[Any]] = {}
    times: dict[str, list[int]] = {}
    with open_bag_reader(path) as bag:
        types = {t: i.msgtype for t, i in bag.topics.items()}
        for m in bag.messages():
            raw.setdefault(m.topic, []).append(m.data)
            values.setdefault(m.topic, []).append(_plain(bag.deserialize(m)))
            times.setdefault(m.topic, []).append(m.t_ns)
    return types, raw, values, times


# both storages, and both executors (the nodes' default and its fallback, parameter executor)
@pytest.mark.parametrize(("storage", "executor"), [("mcap", "events"), ("sqlite3", "single_threaded")])
def test_rate0_replay_is_lossless_and_exact(tmp_path: Path, storage: str, executor: str) -> None:
    src, out = tmp_path / "in", tmp_path / "out"
    total = make_replay_bag(src, n_per_topic=3000, seed=7, storage=storage)
    assert total >= 20_000 and len(TOPICS) >= 5
    env = ros_env()
    rec = NodeProcess(
        "recorder",
        [
            "--params-file",
            str(REPO / "config/recorder.yaml"),
            "-p",
            f"output:={out}",
            "-p",
            f"storage:={storage}",
            "-p",
            "bag_time:=header",
            "-p",
            f"qos_depth:={DEPTH}",
            "-p",
            f"ack_every:={ACK_EVERY}",
            "-p",
            f"executor:={executor}",
        ],
        env=env,
        log_path=tmp_path / "recorder.log",
    )
    play = NodeProcess(
        "player",
        [
            "--params-file",
            str(REPO / "config/player.yaml"),
            "-p",
            f"bag:={src}",
            "-p",
            "rate:=0.0",
            "-p",
            "wait_for:=[recorder]",
            "-p",
            f"window:={WINDOW}",
            "-p",
            f"qos_depth:={DEPTH}",
            "-p",
            f"executor:={executor}",
        ],
        env=env,
        log_path=tmp_path / "player.log",
    )
    with rec, play:
        assert play.wait(timeout=180) == 0, play.output
        assert rec.wait(timeout=60) == 0, rec.output
    assert "Traceback" not in rec.output + play.output
    assert "[ERROR]" not in rec.output + play.output
    # The window bound: 3,000 messages per topic through queues of DEPTH, so the player had to
    # wait for acknowledgements; without flow control the recorder would lose messages.
    finished = r"FINISHED: 21000 messages published and acknowledged by recorder .*window waits: (\d+)"
    waits = re.search(finished, play.output)
    assert waits is not None and int(waits.group(1)) > 0, play.output

    in_types, in_raw, in_values, in_times = _load_timed(src)
    out_types, out_raw, out_values, out_times = _load_timed(out)
    assert out_types == in_types
    for topic in TOPICS:
        assert len(out_raw[topic]) == len(in_raw[topic]) == 3000, topic
        # Same order and field values; bytes equal up to the alignment padding DDS adds at the end.
        assert out_values[topic] == in_values[topic], topic
        # bag_time:=header: a replayed message keeps its bag time at any replay speed.
        assert out_times[topic] == in_times[topic], topic
        for a, b in zip(in_raw[topic], out_raw[topic], strict=True):
            assert b[: len(a)] == a and set(b[len(a) :]) <= {0} and len(b) - len(a) < 4
    with open_bag_reader(out) as bag:
        assert bag.path == out
        assert next(p for p in out.iterdir() if p.name != "metadata.yaml").suffix == (
            ".mcap" if storage == "mcap" else ".db3"
        )


def test_replay_command_records_every_input_message(tmp_path: Path) -> None:
    src, out = tmp_path / "in", tmp_path / "run"
    total = make_replay_bag(src, n_per_topic=400, seed=5)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sampex_att_ros.commands.cli",
            "replay",
            str(src),
            "--out",
            str(out),
            "--nodes",
            "player,recorder",
            "--no-report",
        ],
        env=ros_env(),
        cwd=str(REPO),
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"replay: {total} messages recorded" in proc.stdout
    _, in_raw, _, in_times = _load_timed(src)
    _, out_raw, _, out_times = _load_timed(out / "bag")
    assert {t: len(v) for t, v in out_raw.items()} == {t: len(v) for t, v in in_raw.items()}
    # The command records with bag_time:=header: telemetry keeps its sample times as bag times.
    assert out_times == in_times
    assert (out / "logs" / "player.log").exists()
    # A second run refuses to overwrite DIR/bag before starting anything.
    again = subprocess.run(
        [sys.executable, "-m", "sampex_att_ros", "replay", str(src), "--out", str(out)],
        env=ros_env(),
        cwd=str(REPO),
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert again.returncode == 2
    assert f"bag {out / 'bag'}: already exists" in again.stderr
    assert "Traceback" not in again.stderr
