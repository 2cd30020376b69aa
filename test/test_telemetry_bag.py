"""Telemetry streams <-> bag round trips, stamps and message conventions."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sampex_att_ros.core.acs.records import AcsStatusSamples
from sampex_att_ros.core.errors import BagError
from sampex_att_ros.core.streams.records import (
    AsSets,
    FssSamples,
    MtaSamples,
    PsSets,
    RsSets,
    TamSamples,
    WheelSamples,
)
from sampex_att_ros.io import convert as cv
from sampex_att_ros.io.bags import open_bag_reader
from sampex_att_ros.io.streams import stream
from sampex_att_ros.io.telemetry_bag import read_telemetry_bag, write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import STREAM_TOPICS, TelemetryStreams
from sampex_att_ros.io.timestamps import ns_to_t_s, stamp_ns, stamp_to_t_s, t_s_to_ns, t_s_to_stamp
from sampex_att_ros.nodes.common import message_class

T0 = 711_158_400.0  # 1992-07-15 (day 197) 00:00:00 UTC
RECORD_FIELDS = ("fss", "tam", "wheel", "mta", "ps", "rs", "as_sets")


def _unit(rng: np.random.Generator, n: int, width: int = 3) -> np.ndarray:
    v = rng.normal(size=(n, width))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def synthetic_streams(
    seed: int, *, n: int = 40, t0: float = T0, truth: Any = None, events: tuple[Any, ...] = ()
) -> TelemetryStreams:
    """Seeded random streams of ``n`` samples each, starting 30 s before midnight (two UTC days).

    Times carry sub-second jitter; one TAM value is NaN.
    """
    rng = np.random.default_rng(seed)
    start = t0 - 30.0

    def times(step: float) -> np.ndarray:
        return start + step * np.arange(n) + rng.uniform(0.0, 0.9, n)

    sun_present = rng.uniform(size=n) > 0.3
    sun_body = _unit(rng, n)
    sun_body[~sun_present] = 0.0
    b_body = rng.normal(scale=3e-5, size=(n, 3))
    b_body[min(3, n - 1), 1] = np.nan
    return TelemetryStreams(
        fss=FssSamples(times(5.0), sun_present, rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), sun_body),
        tam=TamSamples(times(5.0), b_body),
        wheel=WheelSamples(times(5.0), rng.normal(200.0, 5.0, n)),
        mta=MtaSamples(times(5.0), rng.normal(scale=10.0, size=(n, 3))),
        ps=PsSets(
            t_s=start + 6.0 * np.arange(n),
            sequence=np.arange(n, dtype=np.int64) + 14395,
            r_gei_m=rng.normal(scale=7e6, size=(n, 3)),
            v_gei_mps=rng.normal(scale=7e3, size=(n, 3)),
            lat_rad=rng.uniform(-1.4, 1.4, n),
            lon_rad=rng.uniform(-np.pi, np.pi, n),
            alt_m=rng.uniform(5e5, 7e5, n),
            b_model_gei_T=rng.normal(scale=3e-5, size=(n, 3)),
            sun_gei=_unit(rng, n),
            in_eclipse=rng.uniform(size=n) > 0.6,
        ),
        rs=RsSets(
            times(6.0), np.arange(n, dtype=np.int64), rng.integers(0, 100_000, size=(n, 5)).astype(np.float64)
        ),
        as_sets=AsSets(times(7.0), _unit(rng, n, 4)),
        truth=truth,
        events=events,
    )


def assert_same_record(a: Any, b: Any, label: str) -> None:
    """Same type, and every array field equal bit for bit (dtype, shape, bytes)."""
    assert type(a) is type(b), label
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape, (
                f"{label}.{f.name}: {x.dtype}{x.shape} vs {y.dtype}{y.shape}"
            )
            assert x.tobytes() == y.tobytes(), f"{label}.{f.name} differs"
        else:
            assert x == y, f"{label}.{f.name}"


def truth_and_events(seed: int, n: int = 30) -> tuple[Any, tuple[Any, ...]]:
    from sampex_att_ros.sim import engine

    rng = np.random.default_rng(seed)
    t = T0 + 5.0 * np.arange(n) + 0.25
    truth = engine.TruthSamples(
        t_s=t,
        q_gei_body=_unit(rng, n, 4),
        omega_body_rps=rng.normal(scale=1e-3, size=(n, 3)),
        wheel_speed_rps=rng.normal(200.0, 1.0, n),
        mode=rng.integers(0, 7, n).astype(np.int64),
        in_eclipse=rng.uniform(size=n) > 0.5,
        illumination=rng.uniform(size=n),
        acs_coast=rng.uniform(size=n) > 0.8,
        sun_b_angle_rad=rng.uniform(0, np.pi, n),
        b_true_gei_T=rng.normal(scale=3e-5, size=(n, 3)),
    )
    events = (
        engine.SimEvent(kind=5, start_s=T0 + 10.5, end_s=T0 + 70.25, value=float("nan"), detail="coast"),
        engine.SimEvent(kind=4, start_s=T0 + 20.0, end_s=T0 + 20.0, value=0.0, detail="mode ORR"),
        engine.SimEvent(kind=3, start_s=T0 + 30.0, end_s=T0 + 90.0, value=1.5, detail="ephemeris offset"),
    )
    return truth, events


# -- stamps ---------------------------------------------------------------------------------
def test_stamp_rounds_to_nearest_ns_and_carries() -> None:
    assert t_s_to_stamp(0.0) == (0, 0)
    assert t_s_to_stamp(1.5) == (1, 500_000_000)
    assert t_s_to_stamp(2.0 - 1e-10) == (2, 0)  # rounds up across the second
    assert t_s_to_stamp(2.0 + 4e-10) == (2, 0)
    assert t_s_to_stamp(2.0 + 6e-10) == (2, 1)
    assert t_s_to_stamp(-0.25) == (-1, 750_000_000)  # nanosec stays in [0, 1e9)
    sec, nsec = t_s_to_stamp(T0 + 0.123456789)
    assert sec == int(T0) and abs(nsec - 123_456_789) <= 120  # float64 resolution ~0.12 us in 1992


def test_stamp_round_trip_exact_for_2026_times() -> None:
    rng = np.random.default_rng(7)
    t = 1.78e9 + rng.uniform(0.0, 86400.0, 5000)
    t = np.concatenate([t, np.floor(t), np.nextafter(np.floor(t), 0.0), np.nextafter(np.floor(t), np.inf)])
    ns = t_s_to_ns(t)
    assert ns_to_t_s(ns).tobytes() == t.tobytes()
    for x in t[:200]:
        stamp = t_s_to_stamp(float(x))
        assert 0 <= stamp[1] < 1_000_000_000
        obj = cv.rosbags_types("builtin_interfaces/msg/Time")(sec=stamp[0], nanosec=stamp[1])
        assert stamp_to_t_s(obj) == float(x)
        assert t_s_to_stamp(stamp_to_t_s(obj)) == stamp  # stamps made by t_s_to_stamp round-trip


def test_ns_is_correctly_rounded() -> None:
    from fractions import Fraction

    rng = np.random.default_rng(11)
    t = np.concatenate([1.78e9 + rng.uniform(0, 1e5, 500), rng.uniform(1e7, 1e9, 500)])
    exact = [round(Fraction(float(x)) * 10**9) for x in t]
    assert t_s_to_ns(t).tolist() == exact


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 2.0**31 + 5.0, -(2.0**31) - 5.0])
def test_stamp_rejects_unrepresentable_times(bad: float) -> None:
    with pytest.raises(ValueError, match="t_s"):
        t_s_to_stamp(bad)


# -- bag round trips ------------------------------------------------------------------------
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip_is_bit_exact(tmp_path: Path, storage: str) -> None:
    streams = synthetic_streams(3, n=60)
    counts = write_telemetry_bag(tmp_path / "bag", streams, storage=storage)
    assert counts == {STREAM_TOPICS[f]: 60 for f in RECORD_FIELDS}
    back = read_telemetry_bag(tmp_path / "bag")
    for f in RECORD_FIELDS:
        assert_same_record(getattr(streams, f), getattr(back, f), f)
    assert np.isnan(back.tam.b_body_T[3, 1])  # NaN written as is
    assert back.truth is None and back.events == ()


def test_truth_and_events_round_trip(tmp_path: Path) -> None:
    truth, events = truth_and_events(5)
    streams = synthetic_streams(4, n=20, truth=truth, events=events)
    counts = write_telemetry_bag(tmp_path / "bag", streams)
    assert counts["/truth/state"] == 30 and counts["/truth/event"] == 3
    back = read_telemetry_bag(tmp_path / "bag")
    assert_same_record(truth, back.truth, "truth")
    assert len(back.events) == 3
    for a, b in zip(events, back.events, strict=True):
        assert (a.kind, a.start_s, a.end_s, a.detail) == (b.kind, b.start_s, b.end_s, b.detail)
        assert a.value == b.value or (np.isnan(a.value) and np.isnan(b.value))


def test_bag_time_is_header_stamp_and_messages_in_time_order(tmp_path: Path) -> None:
    write_telemetry_bag(tmp_path / "bag", synthetic_streams(8, n=25))
    last = -1
    with open_bag_reader(tmp_path / "bag") as bag:
        for m in bag.messages():
            msg = bag.deserialize(m)
            assert m.t_ns == stamp_ns(msg.header.stamp)
            assert m.t_ns >= last
            last = m.t_ns
            body = m.topic in ("/sampex/fss", "/sampex/tam", "/sampex/wheel", "/sampex/mta", "/sampex/rs_set")
            assert msg.header.frame_id == ("sampex_body" if body else "gei"), m.topic
            if m.topic == "/sampex/wheel":
                assert (
                    list(msg.name) == ["momentum_wheel"] and len(msg.position) == 0 and len(msg.effort) == 0
                )
            if m.topic == "/sampex/tam":
                assert not msg.magnetic_field_covariance.any()  # unknown


def test_tam_covariance_from_configured_noise(tmp_path: Path) -> None:
    streams = TelemetryStreams(tam=synthetic_streams(1, n=3).tam)
    write_telemetry_bag(tmp_path / "bag", streams, tam_noise_T=2e-7)
    with open_bag_reader(tmp_path / "bag") as bag:
        msg = bag.deserialize(next(bag.messages()))
    np.testing.assert_array_equal(msg.magnetic_field_covariance, np.diag([(2e-7) ** 2] * 3).ravel())


def test_absent_and_empty_streams(tmp_path: Path) -> None:
    full = synthetic_streams(2, n=10)
    empty_rs = RsSets(np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros((0, 0)))
    streams = TelemetryStreams(tam=full.tam, ps=full.ps, rs=empty_rs)
    counts = write_telemetry_bag(tmp_path / "bag", streams)
    assert counts == {"/sampex/ephemeris": 10, "/sampex/rs_set": 0, "/sampex/tam": 10}
    back = read_telemetry_bag(tmp_path / "bag")
    assert back.fss is None and back.wheel is None and back.as_sets is None and back.truth is None
    assert back.rs is not None and len(back.rs) == 0
    assert_same_record(full.ps, back.ps, "ps")


def test_topics_filter(tmp_path: Path) -> None:
    streams = synthetic_streams(6, n=10)
    write_telemetry_bag(tmp_path / "bag", streams)
    back = read_telemetry_bag(tmp_path / "bag", topics=["/sampex/tam", "/truth/state"])
    assert_same_record(streams.tam, back.tam, "tam")
    assert back.fss is None and back.ps is None and back.truth is None
    with pytest.raises(BagError, match="/not/a/stream"):
        read_telemetry_bag(tmp_path / "bag", topics=["/not/a/stream"])


def test_existing_path_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "bag"
    target.mkdir()
    (target / "keep.txt").write_text("x")
    with pytest.raises(BagError, match=str(target)):
        write_telemetry_bag(target, synthetic_streams(1, n=3))
    assert sorted(p.name for p in target.iterdir()) == ["keep.txt"]


def test_missing_bag_names_path(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="nope"):
        read_telemetry_bag(tmp_path / "nope")


# -- converters with rclpy classes (no DDS) --------------------------------------------------
def test_converters_build_and_read_rclpy_messages() -> None:
    truth, events = truth_and_events(9, n=4)
    streams = synthetic_streams(9, n=6)
    for name in ("fss", "tam", "wheel", "mta", "ps", "rs", "as_sets"):
        record = getattr(streams, name)
        frm = stream(name).from_messages
        msgs = stream(name).to_messages(record, types=message_class)
        assert ".msg._" in type(msgs[0]).__module__  # a generated rclpy class, not a rosbags one
        assert_same_record(record, frm(msgs), name)
    msgs = stream("truth").to_messages(truth, types=message_class)
    assert_same_record(truth, stream("truth").from_messages(msgs), "truth")
    back = stream("events").from_messages(stream("events").to_messages(events, types=message_class))
    assert [e.detail for e in back] == [e.detail for e in events]


def test_acs_status_converter_round_trip() -> None:
    rng = np.random.default_rng(2)
    n = 8
    status = AcsStatusSamples(
        t_s=T0 + 5.0 * np.arange(n),
        coast=rng.uniform(size=n) > 0.5,
        reason=rng.integers(0, 5, n).astype(np.uint8),
        sun_b_angle_rad=rng.uniform(0, np.pi, n),
        in_eclipse=rng.uniform(size=n) > 0.5,
        sun_measured=rng.uniform(size=n) > 0.5,
    )
    spec = stream("acs_status")
    for types in (None, message_class):
        assert_same_record(
            status, spec.from_messages(spec.to_messages(status, types=types)), "acs"
        )


def test_wheel_message_without_wheel_joint_is_rejected() -> None:
    msg = cv.rosbags_types("sensor_msgs/msg/JointState")(
        header=cv.rosbags_types("std_msgs/msg/Header")(
            stamp=cv.rosbags_types("builtin_interfaces/msg/Time")(sec=1, nanosec=0), frame_id="sampex_body"
        ),
        name=["other"],
        position=np.zeros(0),
        velocity=np.ones(1),
        effort=np.zeros(0),
    )
    with pytest.raises(ValueError, match="momentum_wheel"):
        stream("wheel").from_messages([msg])
