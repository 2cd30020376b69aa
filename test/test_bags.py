"""Bag reader/writer (sampex_att_ros.io.bags): round trip, type definitions, errors."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from sampex_att_ros.core.errors import BagError, MessageDefinitionError
from sampex_att_ros.io.bags import open_bag_reader, open_bag_writer
from sampex_att_ros.io.typestore import project_typestore

STORAGES = ["mcap", "sqlite3"]


def _rateset(i: int, n: int) -> object:
    T = project_typestore().types
    hdr = T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=1000 + i, nanosec=7), frame_id="x"
    )
    rng = np.random.default_rng(i)
    nan = float("nan")
    return T["sampex_att_msgs/msg/RateSet"](
        header=hdr,
        sequence=i,
        counts=rng.uniform(0, 9, n).astype(np.float32),
        mdf_orientation=T["geometry_msgs/msg/Quaternion"](x=nan, y=nan, z=nan, w=nan),
        mdf_pitch=nan,
        mdf_zenith=nan,
        mdf_azimuth=nan,
        mdf_coast=False,
    )


def _write_sample(path: Path, storage: str, n: int = 50) -> None:
    T = project_typestore().types
    with open_bag_writer(path, storage=storage) as bag:
        bag.add_topic("/rs", "sampex_att_msgs/msg/RateSet")
        bag.add_topic("/mta", "geometry_msgs/msg/Vector3Stamped")
        for i in range(n):
            t = (1000 + i) * 1_000_000_000
            bag.write("/rs", t, _rateset(i, i % 5))
            msg = T["geometry_msgs/msg/Vector3Stamped"](
                header=T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](sec=1000 + i, nanosec=0), frame_id="sampex_body"
                ),
                vector=T["geometry_msgs/msg/Vector3"](x=float(i), y=-1.0, z=0.5),
            )
            bag.write(
                "/mta", t + 1, project_typestore().serialize_cdr(msg, "geometry_msgs/msg/Vector3Stamped")
            )


@pytest.mark.parametrize("storage", STORAGES)
def test_round_trip_values_order_and_summary(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    _write_sample(path, storage)
    with open_bag_reader(path) as bag:
        summary = bag.topics
    assert {t: (i.msgtype, i.count) for t, i in summary.items()} == {
        "/mta": ("geometry_msgs/msg/Vector3Stamped", 50),
        "/rs": ("sampex_att_msgs/msg/RateSet", 50),
    }
    with open_bag_reader(path) as bag:
        msgs = list(bag.messages())
        assert [m.t_ns for m in msgs] == sorted(m.t_ns for m in msgs)
        rs = [bag.deserialize(m) for m in msgs if m.topic == "/rs"]
        assert [r.sequence for r in rs] == list(range(50))
        for i, r in enumerate(rs):
            np.testing.assert_array_equal(r.counts, _rateset(i, i % 5).counts)  # type: ignore[attr-defined]
        assert bag.start_ns == 1000 * 1_000_000_000
        assert bag.end_ns == 1049 * 1_000_000_000 + 1


@pytest.mark.parametrize("storage", STORAGES)
def test_filters_topics_and_time_range(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    _write_sample(path, storage)
    with open_bag_reader(path) as bag:
        only = list(bag.messages(["/mta"], start_ns=1010 * 10**9, stop_ns=1020 * 10**9))
        assert {m.topic for m in only} == {"/mta"}
        assert [bag.deserialize(m).vector.x for m in only] == [float(i) for i in range(10, 20)]
        with pytest.raises(BagError, match="/nope"):
            list(bag.messages(["/nope"]))


@pytest.mark.parametrize("storage", STORAGES)
def test_written_definitions_match_type_store(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    _write_sample(path, storage)
    store = project_typestore()
    with Reader(path) as reader:
        for conn in reader.connections:
            assert conn.digest == store.hash_rihs01(conn.msgtype)
            assert "float32[] counts" in conn.msgdef.data or conn.msgtype != "sampex_att_msgs/msg/RateSet"
            assert conn.msgdef.data


def test_writer_refuses_existing_path(tmp_path: Path) -> None:
    path = tmp_path / "b"
    path.mkdir()
    with pytest.raises(BagError, match=str(path)):
        open_bag_writer(path)


def test_writer_rejects_unknown_type_and_storage(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="storage"):
        open_bag_writer(tmp_path / "a", storage="zip")
    assert not (tmp_path / "a").exists()
    with (
        open_bag_writer(tmp_path / "b") as bag,
        pytest.raises(MessageDefinitionError, match="nopkg/msg/Nope"),
    ):
        bag.add_topic("/x", "nopkg/msg/Nope")
    with open_bag_writer(tmp_path / "c") as bag, pytest.raises(BagError, match="/never_added"):
        bag.write("/never_added", 1, b"\x00\x01\x00\x00")


@pytest.mark.parametrize("storage", STORAGES)
def test_writer_leaves_readable_bag_on_exception(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    with pytest.raises(RuntimeError), open_bag_writer(path, storage=storage) as bag:
        bag.add_topic("/rs", "sampex_att_msgs/msg/RateSet")
        for i in range(10):
            bag.write("/rs", 10**9 * (i + 1), _rateset(i, 3))
        raise RuntimeError("boom")
    with open_bag_reader(path) as reader:
        assert reader.topics["/rs"].count == 10
        assert len(list(reader.messages())) == 10


def test_missing_bag(tmp_path: Path) -> None:
    with pytest.raises(BagError, match=f"{tmp_path / 'none'}.*no such file"):
        open_bag_reader(tmp_path / "none")


def test_corrupt_metadata(tmp_path: Path) -> None:
    path = tmp_path / "b"
    path.mkdir()
    (path / "metadata.yaml").write_text("rosbag2_bagfile_information: [oops\n")
    with pytest.raises(BagError, match=f"{path}: cannot open") as info:
        open_bag_reader(path)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("storage", STORAGES)
def test_corrupt_data_file(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    _write_sample(path, storage)
    data = next(p for p in path.iterdir() if p.name != "metadata.yaml")
    data.write_bytes(np.random.default_rng(3).bytes(data.stat().st_size))
    with pytest.raises(BagError, match=str(path)), open_bag_reader(path) as bag:
        list(bag.messages())


@pytest.mark.parametrize("storage", STORAGES)
def test_truncated_bag(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "b"
    _write_sample(path, storage, n=400)
    data = next(p for p in path.iterdir() if p.name != "metadata.yaml")
    size = data.stat().st_size
    with data.open("r+b") as f:
        f.truncate(size // 2)
    with pytest.raises(BagError, match=str(path)), open_bag_reader(path) as bag:
        list(bag.messages())


def _damage_middle(path: Path, *, at: float = 0.5, n_bytes: int = 1024) -> None:
    data = next(p for p in path.iterdir() if p.name != "metadata.yaml")
    raw = bytearray(data.read_bytes())
    off = int(len(raw) * at)
    raw[off : off + n_bytes] = np.random.default_rng(1).bytes(n_bytes)
    data.write_bytes(bytes(raw))


def test_damaged_middle_chunk_is_not_a_short_read(tmp_path: Path) -> None:
    # rosbags may stop at a damaged chunk without an error of its own: the count gives it away.
    from replay_bags import make_replay_bag

    src = tmp_path / "src"
    make_replay_bag(src, n_per_topic=200, seed=3)
    kinds = []
    for k, at in enumerate(np.linspace(0.2, 0.8, 13)):
        path = tmp_path / f"b{k}"
        path.mkdir()
        for p in src.iterdir():
            (path / p.name).write_bytes(p.read_bytes())
        _damage_middle(path, at=float(at))
        with open_bag_reader(path) as bag:
            assert bag.topics["/sampex/tam"].count == 200
            with pytest.raises(BagError, match=str(path)) as info:
                list(bag.messages())
        kinds.append("short" if re.search(r"corrupt: read \d+ of 200 messages on /sampex/", str(info.value))
                     else "error")
    assert "short" in kinds, kinds  # the silent early stop happens and is caught


def test_damaged_sqlite3_file(tmp_path: Path) -> None:
    from replay_bags import make_replay_bag

    path = tmp_path / "b"
    make_replay_bag(path, n_per_topic=200, seed=3, storage="sqlite3")
    _damage_middle(path)
    with pytest.raises(BagError, match=str(path)) as info, open_bag_reader(path) as bag:
        list(bag.messages())
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("storage", STORAGES)
def test_equal_times_keep_write_order(tmp_path: Path, storage: str) -> None:
    # The recorder stores a restamped message at its topic's last time: ties must keep order.
    path = tmp_path / "b"
    with open_bag_writer(path, storage=storage) as bag:
        bag.add_topic("/rs", "sampex_att_msgs/msg/RateSet")
        for i in range(300):
            bag.write("/rs", 10**9 * (1 + i // 100), _rateset(i, 1))
    with open_bag_reader(path) as bag:
        assert [bag.deserialize(m).sequence for m in bag.messages()] == list(range(300))


def _generated_hashes() -> dict[str, str]:
    """RIHS01 hashes rosidl generated for sampex_att_msgs (and the types they reference)."""
    import json
    import sys

    share = Path(sys.prefix) / "share" / "sampex_att_msgs" / "msg"
    files = sorted(share.glob("*.json"))
    if not files:
        pytest.fail(f"no generated type descriptions in {share}: run `make test` (tools/setup.sh)")
    out: dict[str, str] = {}
    for f in files:
        for entry in json.loads(f.read_text())["type_hashes"]:
            out[entry["type_name"]] = entry["hash_string"]
    return out


def test_typestore_hashes_equal_rosidl_generated_ones() -> None:
    # The bag writer takes RIHS01 from the rosbags type store; ROS 2 readers check it against
    # rosidl's: every custom type (and every type it references) must hash the same in both.
    store = project_typestore()
    generated = _generated_hashes()
    custom = sorted(t for t in generated if t.startswith("sampex_att_msgs/"))
    msg_dir = Path(__file__).resolve().parents[1] / "msg_defs" / "msg"
    msg_files = sorted(p.stem for p in msg_dir.glob("*.msg"))
    assert [t.rsplit("/", 1)[1] for t in custom] == msg_files
    for name, digest in generated.items():
        assert store.hash_rihs01(name) == digest, name
