"""The player's flow-control ledger and the recorder's bag-time rule, without DDS."""

from __future__ import annotations

import struct

import pytest

from sampex_att_ros.nodes.bag_time import BagClock
from sampex_att_ros.nodes.flow import FlowLedger

TOPICS = ["/a", "/b"]


def test_stall_clock_moves_only_when_an_acknowledged_count_increases() -> None:
    led = FlowLedger(TOPICS, window=10, wait_for=["rec"])
    led.on_ack("rec", TOPICS, [0, 0], now=100.0)  # hello
    assert led.last_progress == 100.0
    for k in range(1, 20):  # heartbeats with unchanged counts: no progress
        led.on_ack("rec", TOPICS, [0, 0], now=100.0 + k)
    assert led.last_progress == 100.0
    led.on_ack("rec", TOPICS, [3, 0], now=150.0)
    assert led.last_progress == 150.0
    led.on_ack("rec", TOPICS, [2, 0], now=160.0)  # an old ack arriving late is no progress
    assert led.last_progress == 150.0 and led.consumers["rec"].acked["/a"] == 3


def test_window_credit_and_all_acked() -> None:
    led = FlowLedger(TOPICS, window=10, wait_for=["rec"])
    led.on_ack("rec", TOPICS, [0, 0])
    led.published["/a"] = 10
    assert not led.may_publish("/a") and led.may_publish("/b")
    assert led.behind() == {"rec": {"/a": 10}} and not led.all_acked()
    led.on_ack("rec", TOPICS, [4, 0])
    assert led.may_publish("/a")
    led.on_ack("rec", TOPICS, [10, 0])
    assert led.all_acked()


def test_rate0_controls_every_consumer_that_said_hello() -> None:
    led = FlowLedger(TOPICS, window=5, wait_for=[])
    led.on_ack("acs", ["/a"], [0])
    assert led.controlled() == [] and led.may_publish("/a")  # rate > 0: wait_for only
    led.all_consumers = True
    led.recompute()
    assert led.controlled() == ["acs"]
    led.published["/a"] = 5
    assert not led.may_publish("/a")
    assert led.missing() == []


def test_late_consumer_counts_from_its_hello() -> None:
    led = FlowLedger(TOPICS, window=5, wait_for=[])
    led.all_consumers = True
    led.playing = True
    led.published.update({"/a": 100, "/b": 40})
    led.on_ack("late", TOPICS, [2, 0])
    st = led.consumers["late"]
    assert st.late and st.baseline == {"/a": 98, "/b": 40}
    assert led.may_publish("/a")  # 100 - (2 + 98) = 0 outstanding
    led.published["/a"] = 105
    assert not led.may_publish("/a")


def test_shallow_consumer_is_named() -> None:
    led = FlowLedger(TOPICS, window=2000, wait_for=["rec"])
    led.on_ack("rec", TOPICS, [0, 0], depth=50)
    led.on_ack("other", TOPICS, [0, 0], depth=0)  # depth not told, not controlled at rate > 0
    assert led.too_shallow() == [("rec", 50)]
    led.on_ack("rec", TOPICS, [0, 0], depth=2001)
    assert led.too_shallow() == []


def _stamped(sec: int, tag: int) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<iIi", sec, 0, tag)


def _tag(data: bytes) -> int:
    return int(struct.unpack("<i", data[12:16])[0])


SECS = [0, 10, 12, 11, 0, 15, 9, 20]  # a zero stamp first, jitter back, zero in the middle


@pytest.mark.parametrize("mode", ["header", "receipt"])
def test_bag_time_keeps_topic_order_with_jitter_and_zero_stamps(mode: str) -> None:
    clock = BagClock(mode)
    clock.add_topic("/s", "std_msgs/msg/Header")
    written: list[tuple[int, bytes]] = []
    receipt = [5, 6, 6, 4, 7, 8, 8, 9]  # a receipt clock that also steps back once
    for i, (sec, rx) in enumerate(zip(SECS, receipt, strict=True)):
        written += clock.place("/s", _stamped(sec, i), rx * 10**9)
    times = [t for t, _ in written]
    assert [_tag(d) for _, d in written] == list(range(len(SECS)))  # order kept
    assert times == sorted(times)
    if mode == "header":
        assert times == [s * 10**9 for s in (10, 10, 12, 12, 12, 15, 15, 20)]
        assert clock.restamped == 4  # two zero stamps, 11 after 12, 9 after 15
    else:
        assert times == [s * 10**9 for s in (5, 6, 6, 6, 7, 8, 8, 9)]
        assert clock.restamped == 1


def test_bag_time_header_falls_back_for_types_without_a_stamp() -> None:
    clock = BagClock("header")
    clock.add_topic("/plain", "float64")
    assert not clock.uses_header("/plain")
    assert clock.place("/plain", _stamped(50, 0), 7) == [(7, _stamped(50, 0))]
    clock.add_topic("/z", "std_msgs/msg/Header")
    assert clock.place("/z", _stamped(0, 1), 7) == []  # held until a real stamp or close
    assert clock.flush(99) == [("/z", 99, _stamped(0, 1))]
