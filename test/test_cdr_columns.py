"""Columnar CDR (io/cdr_columns) and chunked mcap (io/mcap_chunks) against rosbags, on a real bag.

The shipped default bag and ``process``'s output of it hold every stream type (telemetry,
truth, events, every estimator output).  Decoding a topic's messages whole must give, field
for field and bit for bit, what rosbags' ``deserialize_cdr`` gives per message; encoding must
give rosbags' ``serialize_cdr`` bytes exactly; the records the columnar converters make must
equal those of the message converters.  The chunked reader must give rosbags' messages in
rosbags' order, the chunked writer rosbags' file bytes.  Bad input (a truncated message, one
of the wrong size, a record that disagrees with its index) is a one-line BagError naming the
bag and the topic.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sampex_att_ros.core.errors import BagError
from sampex_att_ros.io import cdr_columns
from sampex_att_ros.io.bags import MessageTable, open_bag_reader, open_bag_writer
from sampex_att_ros.io.sources import open_source
from sampex_att_ros.io.streams import stream_of_topic
from sampex_att_ros.io.telemetry_bag import read_streams
from sampex_att_ros.io.typestore import project_typestore
from sampex_att_ros.pipeline.process import process_bag

BAG = Path(__file__).resolve().parents[1] / "bags" / "default.mcap"
VARIABLE = {"/truth/event"}  # free-text detail and a model of any length: one layout per message


@pytest.fixture(scope="module")
def processed_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """``process``'s output bag of the default bag, and its output records by stream name."""
    out = tmp_path_factory.mktemp("cdr") / "processed"
    with open_source(BAG) as src:
        result = process_bag(src, out)
    return out, {name: rec for records in result.outputs.values() for name, rec in records.items()}


@pytest.fixture(scope="module")
def processed(processed_run: tuple[Path, dict[str, Any]]) -> Path:
    return processed_run[0]


def _by_topic(path: Path) -> dict[str, tuple[str, list[bytes]]]:
    """Type and messages of each topic of ``path``; of ``process``'s output only the topics it
    made (it copies the others from the input, byte for byte)."""
    out: dict[str, tuple[str, list[bytes]]] = {}
    with open_bag_reader(path) as bag:
        for m in bag.messages():
            out.setdefault(m.topic, (m.msgtype, []))[1].append(m.data)
    if path != BAG:
        with open_bag_reader(BAG) as bag:
            out = {t: v for t, v in out.items() if t not in bag.topics}
    return out


def _leaves(msg: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted path, value) of every leaf of a rosbags message; a sequence of strings or of
    messages by element (``path[j]``)."""
    for name, _ in project_typestore().fielddefs[msg.__msgtype__][1]:  # fields, not constants
        value = getattr(msg, name)
        path = prefix + name
        if hasattr(value, "__dataclass_fields__"):
            yield from _leaves(value, path + ".")
        elif isinstance(value, list):
            for j, item in enumerate(value):
                if hasattr(item, "__dataclass_fields__"):
                    yield from _leaves(item, f"{path}[{j}].")
                else:
                    yield f"{path}[{j}]", item
        else:
            yield path, value


def _bits(value: Any) -> Any:
    """A value compared bit for bit: floats by their bytes, arrays by dtype kind and bytes."""
    arr = np.asarray(value)
    if arr.dtype.kind == "b":
        return ("b", arr.shape, arr.tobytes())
    if arr.dtype.kind in "iu":
        return ("i", arr.shape, arr.astype(np.int64).tolist())
    if arr.dtype.kind == "f":
        return ("f", arr.shape, arr.dtype.itemsize, arr.tobytes())
    return ("s", arr.shape, arr.tolist())


def _check_decoded(topic: str, msgtype: str, data: list[bytes]) -> None:
    """decode(data) equals rosbags' deserialize_cdr of each message, every leaf, bit for bit
    (a float32 field compared as float32, strings as str, bools as bools)."""
    store = project_typestore()
    columns = cdr_columns.decode(store, msgtype, data)
    rows: dict[str, list[Any]] = {}
    for raw in data:
        for path, value in _leaves(store.deserialize_cdr(raw, msgtype)):
            rows.setdefault(path, []).append(value)
    assert rows
    for path, values in rows.items():
        got = np.asarray(columns[path])
        want = np.array(values, dtype=got.dtype if got.dtype.kind in "fiu" else None)
        if got.dtype.kind in "fiu":  # the values rosbags gives fit the column's type exactly
            assert np.array_equal(np.array(values, dtype=object).astype(np.float64),
                                  want.astype(np.float64), equal_nan=True), f"{topic} {path}: type"
        assert _bits(got) == _bits(want), f"{topic} field {path}: {got[:3]!r} != {want[:3]!r}"


@pytest.mark.parametrize("which", ["input", "processed"])
def test_decode_equals_rosbags_deserialize_for_every_stream_type(which: str, processed: Path) -> None:
    topics = _by_topic(BAG if which == "input" else processed)
    seen = set()
    for topic, (msgtype, data) in topics.items():
        seen.add(msgtype)
        if topic in VARIABLE:
            with pytest.raises(cdr_columns.LayoutMismatchError):
                cdr_columns.decode(project_typestore(), msgtype, data)
            for raw in data:  # one message is always one layout
                _check_decoded(topic, msgtype, [raw])
        else:
            _check_decoded(topic, msgtype, data)
    if which == "processed":  # every estimator output's type (the inputs: the default bag's)
        assert {"nav_msgs/msg/Odometry", "sampex_att_msgs/msg/RtsfState", "sampex_att_msgs/msg/AcsStatus",
                "sampex_att_msgs/msg/CorrectedAttitude", "geometry_msgs/msg/QuaternionStamped"} <= seen


@pytest.mark.parametrize("which", ["input", "processed"])
def test_encode_equals_rosbags_serialize_byte_for_byte(which: str, processed_run: tuple[Path, dict[str, Any]]
                                                       ) -> None:
    store = project_typestore()
    processed, produced = processed_run
    for topic, (msgtype, data) in _by_topic(BAG if which == "input" else processed).items():
        groups = [[raw] for raw in data] if topic in VARIABLE else [data]
        for group in groups:
            columns = cdr_columns.decode(store, msgtype, group)
            assert cdr_columns.encode(store, msgtype, columns, len(group)) == group, topic
        spec = stream_of_topic(topic)
        to_columns, from_columns = spec.encode_columns, spec.decode_columns
        if to_columns is None or from_columns is None:
            assert topic in VARIABLE
            continue
        msgs = [store.deserialize_cdr(raw, msgtype) for raw in data]
        record = spec.from_messages(msgs)
        # the record the columns give is the record the messages give, bit for bit
        columnar = from_columns(cdr_columns.decode(store, msgtype, data))
        for name in record.__dataclass_fields__:
            assert _bits(getattr(columnar, name)) == _bits(getattr(record, name)), f"{topic}: {name}"
        # a record encoded whole is what rosbags serialises of the record's messages (an
        # estimator's output: the record it produced, which a decoder may view differently)
        source = produced.get(spec.name, record)
        t_ns, encoded = spec.to_cdr(source)
        serialised = [bytes(store.serialize_cdr(m, msgtype)) for m in spec.to_messages(source)]
        assert encoded == serialised, topic
        if spec.name in produced:
            assert sorted(encoded) == sorted(data), topic  # and what process wrote
        assert t_ns.tolist() == [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
                                 for m in spec.to_messages(source)]


def test_layouts_that_differ_between_messages_are_refused_not_misread() -> None:
    store = project_typestore()
    cls = store.types["geometry_msgs/msg/Vector3Stamped"]
    header, time, vec = (store.types[t] for t in ("std_msgs/msg/Header", "builtin_interfaces/msg/Time",
                                                   "geometry_msgs/msg/Vector3"))
    data = [bytes(store.serialize_cdr(cls(header=header(stamp=time(sec=1, nanosec=0), frame_id=f),
                                              vector=vec(x=1.0, y=2.0, z=3.0)), cls.__msgtype__))
            for f in ("a", "abc", "abcdefgh")]  # "a" and "abc" pad to the same size
    assert len(data[0]) == len(data[1])
    with pytest.raises(cdr_columns.LayoutMismatchError, match=r"header\.frame_id"):
        cdr_columns.decode(store, cls.__msgtype__, data[:2])
    with pytest.raises(cdr_columns.LayoutMismatchError, match="sizes"):
        cdr_columns.decode(store, cls.__msgtype__, data[1:])


def _tam_bag(path: Path, damage: Any) -> Path:
    """The default bag's /sampex/tam messages, message 7 replaced by ``damage(its bytes)``."""
    with open_bag_reader(BAG) as src:
        msgs = list(src.messages(["/sampex/tam"]))[:50]
    with open_bag_writer(path) as out:
        out.add_topic("/sampex/tam", "sensor_msgs/msg/MagneticField")
        for i, m in enumerate(msgs):
            out.write(m.topic, m.t_ns, damage(m.data) if i == 7 else m.data)
    return path


@pytest.mark.parametrize("damage", [lambda b: b[:-12], lambda b: b + bytes(8)], ids=["truncated", "too long"])
def test_a_damaged_message_is_a_one_line_error_naming_bag_and_topic(damage: Any, tmp_path: Path) -> None:
    path = _tam_bag(tmp_path / "bad", damage)
    with open_source(path) as src, pytest.raises(BagError) as err:
        read_streams(src, ["tam"])
    text = str(err.value)
    assert str(path) in text and "/sampex/tam" in text and "\n" not in text


def test_a_damaged_first_message_is_a_one_line_error_too(tmp_path: Path) -> None:
    with open_bag_reader(BAG) as src:
        msgs = list(src.messages(["/sampex/tam"]))[:5]
    path = tmp_path / "bad"
    with open_bag_writer(path) as out:
        out.add_topic("/sampex/tam", "sensor_msgs/msg/MagneticField")
        for m in msgs:
            out.write(m.topic, m.t_ns, m.data[:-12])  # every message equally truncated
    with open_source(path) as src, pytest.raises(BagError) as err:
        read_streams(src, ["tam"])
    assert str(path) in str(err.value) and "/sampex/tam" in str(err.value) and "\n" not in str(err.value)


def test_the_chunked_reader_gives_rosbags_messages_in_rosbags_order(processed: Path) -> None:
    for path in (BAG, processed):
        with open_bag_reader(path) as bag:
            rows = [(m.topic, m.t_ns, m.data) for m in bag.messages()]
            table = bag.table()
            assert list(zip(table.topics, table.t_ns.tolist(), table.data, strict=True)) == rows
            some = ["/sampex/tam", "/truth/event"]
            sub = bag.table(some)
            assert sub.data == [r[2] for r in rows if r[0] in some]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_the_chunked_writer_writes_rosbags_bytes(storage: str, processed: Path, tmp_path: Path) -> None:
    with open_bag_reader(processed) as src:
        types = {t: i.msgtype for t, i in src.topics.items()}
        table = src.table()
    assert len(table) > 2**20 // 100  # several chunks
    topics = table.topics
    split = 1000  # "mixed": messages before it one by one, then the rest as a table, then one more
    rest = MessageTable(table.names, table.topic[split:-1], table.t_ns[split:-1], table.data[split:-1])
    for how in ("one", "many", "mixed"):
        (tmp_path / how).mkdir()
        with open_bag_writer(tmp_path / how / "copy", storage=storage) as out:
            for topic, msgtype in types.items():
                out.add_topic(topic, msgtype)
            if how == "one":
                for topic, t, data in zip(topics, table.t_ns.tolist(), table.data, strict=True):
                    out.write(topic, t, data)
            elif how == "many":
                out.write_table(table)
            else:
                for i in range(split):
                    out.write(topics[i], int(table.t_ns[i]), table.data[i])
                out.write_table(rest)
                out.write(topics[-1], int(table.t_ns[-1]), table.data[-1])
            counts = out.topics
        assert {t: i.count for t, i in counts.items()} == {t: topics.count(t) for t in types}
    if storage == "mcap":
        for how in ("many", "mixed"):
            for name in ("metadata.yaml", "copy.mcap"):
                assert (tmp_path / "one" / "copy" / name).read_bytes() == (tmp_path / how / "copy" / name
                                                                          ).read_bytes(), (how, name)
    with open_bag_reader(tmp_path / "many" / "copy") as back:
        got = back.table()
        assert got.data == table.data and got.topics == table.topics


def test_a_record_that_disagrees_with_its_index_is_a_one_line_error(tmp_path: Path) -> None:
    with open_bag_reader(BAG) as src:
        msgs = list(src.messages(["/sampex/tam"]))[:20]
    path = tmp_path / "bad"
    with open_bag_writer(path) as out:
        out.add_topic("/sampex/tam", "sensor_msgs/msg/MagneticField")
        for m in msgs:
            out.write(m.topic, m.t_ns, m.data)
    mcap = path / "bad.mcap"
    raw = bytearray(mcap.read_bytes())
    at = raw.find(msgs[5].data) - 16  # the record's log time (opcode, length, channel, sequence before it)
    assert int.from_bytes(raw[at:at + 8], "little") == msgs[5].t_ns
    raw[at:at + 8] = (msgs[5].t_ns + 1).to_bytes(8, "little")
    mcap.write_bytes(bytes(raw))
    with open_bag_reader(path) as bag, pytest.raises(BagError) as err:
        bag.table()
    assert str(path) in str(err.value) and "\n" not in str(err.value) and "index" in str(err.value)
