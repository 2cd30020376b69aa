"""The recorder reads the leading stamp of a CDR message exactly (bag_time:=header)."""

from __future__ import annotations

import struct

from sampex_att_ros.io.typestore import project_typestore
from sampex_att_ros.nodes.recorder import leading_stamp_ns


def test_leading_stamp_of_serialised_header_message() -> None:
    store = project_typestore()
    T = store.types
    msg = T["geometry_msgs/msg/Vector3Stamped"](
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=836179205, nanosec=999_999_999), frame_id="sampex_body"
        ),
        vector=T["geometry_msgs/msg/Vector3"](x=1.0, y=2.0, z=3.0),
    )
    data = bytes(store.serialize_cdr(msg, "geometry_msgs/msg/Vector3Stamped"))
    assert leading_stamp_ns(data) == 836179205 * 1_000_000_000 + 999_999_999


def test_leading_stamp_big_endian_and_rejections() -> None:
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 12, 34)
    assert leading_stamp_ns(big) == 12_000_000_034
    assert leading_stamp_ns(b"\x00\x01\x00\x00" + struct.pack("<i", 5)) is None  # too short
    assert leading_stamp_ns(b"\x00\x01\x00\x00" + struct.pack("<iI", -1, 0)) is None
    assert leading_stamp_ns(b"\x00\x01\x00\x00" + struct.pack("<iI", 1, 1_000_000_000)) is None


def test_player_clock_cdr_reads_back_as_its_stamp() -> None:
    from sampex_att_ros.nodes.bag_time import clock_cdr

    for t_ns in (0, 836_179_205_000_000_001, 1_234_567_890_123_456_789):
        assert leading_stamp_ns(clock_cdr(t_ns)) == t_ns
    store = project_typestore()
    clock = store.deserialize_cdr(clock_cdr(836_179_205_500_000_000), "rosgraph_msgs/msg/Clock")
    assert (clock.clock.sec, clock.clock.nanosec) == (836_179_205, 500_000_000)
