"""The player replays a directory of MDF set tables exactly as it would the equivalent bag."""

from __future__ import annotations

from pathlib import Path

import pytest
from ros_helpers import REPO, NodeProcess, ros_env
from test_telemetry_bag import synthetic_streams

from sampex_att_ros.core.errors import BagError
from sampex_att_ros.io.bags import open_bag_reader
from sampex_att_ros.io.mdf import iter_mdf_messages, write_mdf
from sampex_att_ros.io.sources import MdfSource, is_mdf_directory, open_source
from sampex_att_ros.io.typestore import project_typestore


def _mdf_dir(tmp_path: Path) -> Path:
    d = tmp_path / "mdf"
    write_mdf(d, synthetic_streams(11, n=150))
    return d


def test_mdf_source_serves_messages_in_time_order_with_bounds(tmp_path: Path) -> None:
    d = _mdf_dir(tmp_path)
    assert is_mdf_directory(d) and not is_mdf_directory(tmp_path)
    expected = list(iter_mdf_messages(d))
    with open_source(d) as src:
        assert isinstance(src, MdfSource)
        got = list(src.messages())
        assert [tuple(m) for m in got] == expected
        assert src.message_count == len(expected)
        assert {t: i.count for t, i in src.topics.items()} == {
            t: sum(1 for m in expected if m[0] == t) for t in {m[0] for m in expected}
        }
        mid = expected[len(expected) // 2][2]
        window = list(src.messages(["/sampex/tam"], start_ns=mid, stop_ns=mid + 60_000_000_000))
        assert window and all(m.topic == "/sampex/tam" and mid <= m.t_ns < mid + 60e9 for m in window)
        with pytest.raises(BagError, match="no topic /nope"):
            list(src.messages(["/nope"]))


@pytest.mark.ros
def test_player_replays_mdf_directory_losslessly(tmp_path: Path) -> None:
    d = _mdf_dir(tmp_path)
    out = tmp_path / "out"
    env = ros_env()
    rec = NodeProcess("recorder", ["-p", f"output:={out}"], env=env, log_path=tmp_path / "rec.log")
    play = NodeProcess(
        "player",
        ["--params-file", str(REPO / "config/player.yaml"), "-p", f"bag:={d}", "-p", "rate:=0.0",
         "-p", "wait_for:=[recorder]"],
        env=env,
        log_path=tmp_path / "play.log",
    )
    with rec, play:
        assert play.wait(timeout=120) == 0, play.output
        assert rec.wait(timeout=60) == 0, rec.output
    store = project_typestore()
    want: dict[str, list[object]] = {}
    for topic, msgtype, _t, data in iter_mdf_messages(d):
        want.setdefault(topic, []).append(repr(store.deserialize_cdr(data, msgtype)))
    got: dict[str, list[object]] = {}
    with open_bag_reader(out) as bag:
        for m in bag.messages():
            got.setdefault(m.topic, []).append(repr(bag.deserialize(m)))
    assert got == want
