"""MDF-style set tables: file layout, header, exact round trip, replay as messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_telemetry_bag import RECORD_FIELDS, assert_same_record, synthetic_streams

from sampex_att_ros.core.errors import MdfError
from sampex_att_ros.io.mdf import iter_mdf_messages, read_mdf, read_mdf_table, write_mdf
from sampex_att_ros.io.telemetry_bag import write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams, iter_stream_messages
from sampex_att_ros.io.typestore import project_typestore


def test_one_file_per_set_per_day(tmp_path: Path) -> None:
    files = write_mdf(tmp_path / "mdf", synthetic_streams(1, n=30))
    # the synthetic spans start 30 s before 1992-197 00:00 UTC
    names = sorted(p.name for p in files)
    expected = sorted(
        f"{s}_{d}.txt" for s in ("AS", "MF", "PS", "RS", "FSS", "WHEEL", "MTA") for d in (1992196, 1992197)
    )
    assert names == expected


def test_header_documents_columns_and_ends_with_begin_data(tmp_path: Path) -> None:
    write_mdf(tmp_path, synthetic_streams(1, n=30))
    lines = (tmp_path / "PS_1992197.txt").read_text().splitlines()
    begin = lines.index("BEGIN DATA")
    header = "\n".join(lines[:begin])
    cols = next(ln for ln in lines[:begin] if ln.startswith("COLUMNS ")).split()[1:]
    assert cols[:3] == ["Year", "Day_of_year", "Sec_of_day"]
    for k, name in enumerate(cols):  # every column documented with its index
        assert f"{k:3d}  {name}" in header
    assert " m/s " in header and " rad " in header and " T " in header
    first = lines[begin + 1].split()
    assert len(first) == len(cols) and first[:2] == ["1992", "197"]


@pytest.mark.parametrize("seed", [1, 2])
def test_round_trip_exact(tmp_path: Path, seed: int) -> None:
    streams = synthetic_streams(seed, n=50)
    write_mdf(tmp_path, streams)
    back = read_mdf(tmp_path)
    for f in RECORD_FIELDS:
        assert_same_record(getattr(streams, f), getattr(back, f), f)
    assert back.truth is None


def test_absent_set_reads_none(tmp_path: Path) -> None:
    full = synthetic_streams(3, n=10)
    write_mdf(tmp_path, TelemetryStreams(ps=full.ps, as_sets=full.as_sets))
    back = read_mdf(tmp_path)
    assert back.tam is None and back.fss is None and back.rs is None
    assert_same_record(full.ps, back.ps, "ps")


def test_existing_file_is_refused_and_nothing_written(tmp_path: Path) -> None:
    streams = synthetic_streams(4, n=10)
    (tmp_path / "RS_1992197.txt").write_text("keep\n")
    with pytest.raises(MdfError, match=r"RS_1992197\.txt"):
        write_mdf(tmp_path, streams)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["RS_1992197.txt"]


def test_malformed_table_names_file(tmp_path: Path) -> None:
    write_mdf(tmp_path, TelemetryStreams(tam=synthetic_streams(5, n=10).tam))
    path = tmp_path / "MF_1992197.txt"
    path.write_text(path.read_text() + "1992 197 1.0 2.0\n")
    with pytest.raises(MdfError, match=r"MF_1992197\.txt"):
        read_mdf(tmp_path)
    path.write_text("no header\n")
    with pytest.raises(MdfError, match="BEGIN DATA"):
        read_mdf_table(path)


def test_iter_messages_equals_bag_contents(tmp_path: Path) -> None:
    streams = synthetic_streams(6, n=20)
    write_mdf(tmp_path / "mdf", streams)
    from_mdf = list(iter_mdf_messages(tmp_path / "mdf"))
    assert from_mdf == list(iter_stream_messages(streams))
    times = [t for _, _, t, _ in from_mdf]
    assert times == sorted(times) and len(from_mdf) == 7 * 20
    _, msgtype, t_ns, data = next(m for m in from_mdf if m[0] == "/sampex/tam")
    msg = project_typestore().deserialize_cdr(data, msgtype)
    assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == t_ns
    np.testing.assert_array_equal(
        np.array([msg.magnetic_field.x, msg.magnetic_field.y, msg.magnetic_field.z]), streams.tam.b_body_T[0]
    )
    # the same messages go into a bag
    counts = write_telemetry_bag(tmp_path / "bag", read_mdf(tmp_path / "mdf"))
    assert sum(counts.values()) == len(from_mdf)
