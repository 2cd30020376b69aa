"""acs_triad node: on simulated bags (an eclipse, a spin span, and one with injected bad
input: NaN vectors, duplicate, out-of-order and time-jumped stamps on FSS, TAM and PS) its
/acs/attitude and /acs/status equal the batch output (same parameters file) message for
message; bad input published directly is counted, never fatal."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ros_helpers import REPO, NodeProcess, ros_env
from sim_days import sim_day

from sampex_att_ros.core.acs.config import AcsConfig
from sampex_att_ros.io.streams import topic_types
from sampex_att_ros.io.telemetry_bag import write_telemetry_bag
from sampex_att_ros.io.telemetry_streams import TelemetryStreams
from sampex_att_ros.io.timestamps import stamp_ns, stamp_to_t_s, t_s_to_stamp
from sampex_att_ros.params.files import config_from_params_file
from sampex_att_ros.params.node_configs import EstimatorNodeConfig

pytestmark = pytest.mark.ros

ACS_PARAMS = str(REPO / "config/acs_triad.yaml")
REPLAY_RATE = 0.0  # as fast as flow control allows: the topics interleave as DDS delivers them


def _sim_streams(scenario: str, hours: float) -> TelemetryStreams:
    return TelemetryStreams.from_sim_day(sim_day(scenario, hours))


@pytest.fixture(scope="session")
def bag_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("acs_node")


def _eclipse_bag(bag_dir: Path) -> Path:
    """30 min of scenario `eclipse` (an eclipse with coast), 5 s telemetry."""
    path = bag_dir / "eclipse"
    if not path.exists():
        write_telemetry_bag(path, _sim_streams("eclipse", 0.5))
    return path


def _spin_bag(bag_dir: Path) -> Path:
    """15 min of scenario `spin` (1 rpm about +Y: the spin-mode AS rule)."""
    path = bag_dir / "spin"
    if not path.exists():
        write_telemetry_bag(path, _sim_streams("spin", 0.25))
    return path


#: (topic, message index, change): the injected bad input of the `bad_input` bag.
#: Header stamps are altered but each message keeps its bag time, so the player
#: delivers them in this order, as a faulty recorder would.
_INJECT = [
    ("/sampex/tam", 50, "nan"), ("/sampex/fss", 60, "nan"), ("/sampex/ephemeris", 40, "nan"),
    ("/sampex/tam", 70, "dup"), ("/sampex/fss", 80, "dup"), ("/sampex/ephemeris", 45, "dup"),
    ("/sampex/tam", 90, "-100"), ("/sampex/fss", 95, "-100"), ("/sampex/ephemeris", 50, "-60"),
    ("/sampex/tam", 120, "+86400"), ("/sampex/fss", 130, "+86400"), ("/sampex/ephemeris", 60, "+86400"),
]


def _bad_input_bag(bag_dir: Path) -> Path:
    """The `eclipse` streams with NaN vectors, duplicate, out-of-order and time-jumped stamps
    on FSS, TAM and PS (see _INJECT)."""
    from sampex_att_ros.io.bags import open_bag_writer
    from sampex_att_ros.io.telemetry_streams import STREAM_TOPICS, iter_stream_messages
    from sampex_att_ros.io.typestore import project_typestore

    path = bag_dir / "bad_input"
    if path.exists():
        return path
    streams = _sim_streams("eclipse", 0.5)
    store = project_typestore()
    index: dict[str, int] = {}
    last_stamp: dict[str, tuple[int, int]] = {}
    todo = {(topic, k): change for topic, k, change in _INJECT}
    with open_bag_writer(path, storage="mcap") as bag:
        for name, stream in streams.present().items():
            if stream is not None:
                bag.add_topic(STREAM_TOPICS[name], topic_types()[STREAM_TOPICS[name]])
        for topic, msgtype, t_ns, data in iter_stream_messages(streams):
            k = index.get(topic, 0)
            index[topic] = k + 1
            change = todo.get((topic, k))
            if change is not None:
                msg = store.deserialize_cdr(data, msgtype)
                st = msg.header.stamp
                if change == "nan":
                    vec = {"/sampex/tam": "magnetic_field", "/sampex/fss": "sun_body",
                           "/sampex/ephemeris": "sun"}[topic]
                    getattr(msg, vec).x = math.nan
                elif change == "dup":
                    st.sec, st.nanosec = last_stamp[topic]
                else:
                    st.sec, st.nanosec = t_s_to_stamp(stamp_to_t_s(st) + float(change))
                data = bytes(store.serialize_cdr(msg, msgtype))
            else:
                msg = store.deserialize_cdr(data, msgtype)
            last_stamp[topic] = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            bag.write(topic, t_ns, data)
    return path


_BAGS = {"eclipse": _eclipse_bag, "spin": _spin_bag, "bad_input": _bad_input_bag}


class _Listener:
    """An in-process rclpy node collecting /acs/* and /diagnostics; spun in a thread."""

    def __init__(self, env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import QuaternionStamped
        from rclpy.executors import SingleThreadedExecutor
        from sampex_att_msgs.msg import AcsStatus

        from sampex_att_ros.nodes.common import data_qos

        for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION"):
            monkeypatch.setenv(k, env[k])
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node("acs_test_listener", context=self.ctx)
        self.att: list[Any] = []
        self.status: list[Any] = []
        self.diag: list[dict[str, str]] = []
        self.levels: list[int] = []
        self.lock = threading.Lock()
        self.node.create_subscription(QuaternionStamped, "/acs/attitude", self._add(self.att),
                                      data_qos(10000))
        self.node.create_subscription(AcsStatus, "/acs/status", self._add(self.status), data_qos(10000))
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 100)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _add(self, store: list[Any]) -> Any:
        def cb(msg: Any) -> None:
            with self.lock:
                store.append(msg)
        return cb

    def _on_diag(self, msg: Any) -> None:
        for st in msg.status:
            if st.name == "acs_triad":
                with self.lock:
                    self.diag.append({kv.key: kv.value for kv in st.values})
                    lvl = st.level
                    self.levels.append(int.from_bytes(lvl) if isinstance(lvl, bytes) else int(lvl))

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def wait(self, cond: Any, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if cond():
                    return True
            time.sleep(0.05)
        with self.lock:
            return bool(cond())

    def close(self) -> None:
        import rclpy

        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def listener_env(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[_Listener, dict[str, str]]]:
    env = ros_env()
    lst = _Listener(env, monkeypatch)
    try:
        yield lst, env
    finally:
        lst.close()


def _wait_matched(lst: _Listener, timeout: float = 30.0) -> None:
    def matched() -> bool:
        return all(lst.node.count_publishers(t) > 0 for t in ("/acs/attitude", "/acs/status"))

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not matched():
        time.sleep(0.05)
    assert matched(), "acs_triad publishers not discovered"


def test_node_parameters_are_the_config_fields_plus_node_only_keys() -> None:
    from sampex_att_ros.nodes.params import parameter_infos
    from sampex_att_ros.params.node_configs import estimator_node_defaults

    infos = parameter_infos((AcsConfig, EstimatorNodeConfig), estimator_node_defaults("acs_triad"))
    assert [info.name for info in infos] == [*AcsConfig.names(), *EstimatorNodeConfig.names()]
    assert next(info.unit for info in infos if info.name == "spin_rate_threshold_rps") == "rad/s"
    assert next(info.default for info in infos if info.name == "consumer_name") == "acs_triad"


def _batch(bag: Path, config: AcsConfig) -> tuple[Any, dict[str, float], list[tuple[str, Any]]]:
    """The ACS over the bag in batch: (AcsOutput, counters, [(topic, message)] as the node publishes)."""
    from sampex_att_ros.core.acs.acs_triad import ACS_TRIAD
    from sampex_att_ros.core.acs.stream import run_streams
    from sampex_att_ros.core.streams.feed import run_batch
    from sampex_att_ros.io.sources import open_source
    from sampex_att_ros.io.streams import output_messages
    from sampex_att_ros.io.telemetry_bag import read_streams

    with open_source(bag) as src:
        streams = read_streams(src, ACS_TRIAD.inputs)
    out, _ = run_streams(streams.get("fss"), streams["tam"], streams.get("ps"), config)
    outputs, counters = run_batch(ACS_TRIAD, streams, config)
    return out, counters, [(t, m) for t, _, _, m in output_messages(ACS_TRIAD, outputs)]


@pytest.mark.parametrize("which", sorted(_BAGS))
def test_node_output_equals_batch_message_for_message(
    which: str, bag_dir: Path, listener_env: tuple[_Listener, dict[str, str]], tmp_path: Path
) -> None:
    lst, env = listener_env
    bag = _BAGS[which](bag_dir)
    config = config_from_params_file(AcsConfig, ACS_PARAMS, node="acs_triad")  # what the node loads
    out, counters, expected = _batch(bag, config)
    exp_att = [m for t, m in expected if t == "/acs/attitude"]
    exp_st = [m for t, m in expected if t == "/acs/status"]
    assert len(exp_att) > 20 and (~out.coast).any()
    if which == "eclipse":  # a coast period in eclipse, the held sunline used
        assert out.coast_sun_b.any() and out.in_eclipse.any() and (out.in_eclipse & ~out.coast).any()
    if which == "spin":  # the spin-mode AS rule in force: AS sets 6 s apart
        assert out.spin.mean() > 0.9
        gaps = np.diff(out.t_s[out.emit & out.spin])
        assert np.median(gaps) <= 6.0 and np.count_nonzero(gaps <= 6.0) > 50
    if which == "bad_input":
        for key in ("rejected_bad_field", "dropped_duplicate", "dropped_out_of_order", "dropped_time_jump",
                    "fss_bad_vector", "fss_dropped_duplicate", "fss_dropped_out_of_order",
                    "fss_dropped_time_jump", "ps_dropped_bad", "ps_dropped_duplicate",
                    "ps_dropped_out_of_order", "ps_dropped_time_jump"):
            assert counters[key] == 1, (key, counters)
        assert out.dropped.sum() == 3  # dup, out-of-order and time-jumped TAM samples only
    else:  # nominal data: nothing counted as a fault
        assert not any(v for k, v in counters.items() if "rejected" in k or "dropped" in k or "bad" in k)

    acs = NodeProcess("acs_triad", ["--params-file", ACS_PARAMS], env=env, log_path=tmp_path / "acs.log")
    # Rate 0: the node must make the batch's pairing decisions whatever order the topics arrive in.
    play = NodeProcess("player", ["--params-file", str(REPO / "config/player.yaml"), "-p", f"bag:={bag}",
                                  "-p", f"rate:={REPLAY_RATE}", "-p", "wait_for:=[acs_triad]"],
                       env=env, log_path=tmp_path / "player.log")
    with acs:
        _wait_matched(lst)
        with play:
            assert play.wait(timeout=180) == 0, play.output
        assert lst.wait(lambda: len(lst.status) >= len(exp_st) and len(lst.att) >= len(exp_att), 60), (
            len(lst.status), len(exp_st), len(lst.att), len(exp_att), lst.diag[-1:], acs.output)
        final = {"tam_received": str(int(counters["tam_received"])), "pending": "0",
                 "solutions": str(int(counters["solutions"]))}
        assert lst.wait(lambda: bool(lst.diag) and all(lst.diag[-1].get(k) == v for k, v in final.items()),
                        30), (lst.diag[-1:], final)
        assert acs.running(), acs.output
    assert acs.proc is not None and acs.proc.returncode == 0, acs.output
    assert "Traceback" not in acs.output + play.output

    assert len(lst.att) == len(exp_att) and len(lst.status) == len(exp_st)
    got_t = np.array([stamp_ns(m.header.stamp) for m in lst.att])
    exp_t = np.array([stamp_ns(m.header.stamp) for m in exp_att])
    np.testing.assert_array_equal(got_t, exp_t)
    got_q = np.array([[m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w] for m in lst.att])
    exp_q = np.array([[m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w] for m in exp_att])
    np.testing.assert_allclose(got_q, exp_q, atol=1e-12, rtol=0)
    assert all(m.header.frame_id == "gei" for m in lst.att)
    np.testing.assert_array_equal([stamp_ns(m.header.stamp) for m in lst.status],
                                  [stamp_ns(m.header.stamp) for m in exp_st])
    assert [(m.coast, m.reason, m.in_eclipse, m.sun_measured) for m in lst.status] == [
        (m.coast, m.reason, m.in_eclipse, m.sun_measured) for m in exp_st]
    np.testing.assert_allclose([m.sun_b_angle for m in lst.status], [m.sun_b_angle for m in exp_st],
                               atol=1e-12, rtol=0)
    d = lst.diag[-1]
    for key in ("solutions", "as_sets", "dropped_time_jump", "fss_dropped_time_jump", "ps_dropped_time_jump",
                "waiting_for_ephemeris"):
        assert d[key] == str(int(counters[key])), (key, d)
    assert lst.levels[-1] == (1 if which == "bad_input" else 0), (lst.levels[-1], d)  # WARN / OK


def test_node_counts_bad_input_and_survives(
    listener_env: tuple[_Listener, dict[str, str]], tmp_path: Path
) -> None:
    from geometry_msgs.msg import Vector3
    from sampex_att_msgs.msg import Ephemeris, ReplayStatus, SunSensor
    from sensor_msgs.msg import MagneticField

    from sampex_att_ros.nodes.common import STATUS_TOPIC, data_qos, latched_qos

    lst, env = listener_env
    node = lst.node
    pubs = {
        "/sampex/fss": node.create_publisher(SunSensor, "/sampex/fss", data_qos(1000)),
        "/sampex/tam": node.create_publisher(MagneticField, "/sampex/tam", data_qos(1000)),
        "/sampex/ephemeris": node.create_publisher(Ephemeris, "/sampex/ephemeris", data_qos(1000)),
    }
    status_pub = node.create_publisher(ReplayStatus, STATUS_TOPIC, latched_qos())
    t0 = 710_553_600.0

    def stamp(msg: Any, t: float) -> Any:
        msg.header.stamp.sec, msg.header.stamp.nanosec = t_s_to_stamp(t)
        return msg

    def v3(x: float, y: float, z: float) -> Vector3:
        return Vector3(x=float(x), y=float(y), z=float(z))

    # TAM: 0-1 before any PS set (missing ephemeris), NaN, zero, duplicate, out of order, then good
    tam_t = [t0, t0 + 5, t0 + 10, t0 + 15, t0 + 15, t0 + 2, t0 + 20, t0 + 25, t0 + 30]
    tam_b = [(1e-5, 0, 2e-5)] * 9
    tam_b[2] = (math.nan, 0.0, 0.0)
    tam_b[3] = (0.0, 0.0, 0.0)
    msgs: list[tuple[str, Any]] = []
    for t, b in zip(tam_t, tam_b, strict=True):
        msgs.append(("/sampex/tam", stamp(MagneticField(magnetic_field=v3(*b)), t)))
    for i in range(8):
        sun = (0.0, 1.0, 0.0) if i != 3 else (math.nan, math.nan, 0.0)
        msgs.append(("/sampex/fss", stamp(SunSensor(sun_present=True, sun_body=v3(*sun)), t0 + 5 * i)))
    msgs.append(("/sampex/fss", stamp(SunSensor(sun_present=True, sun_body=v3(0, 1, 0)), t0 + 35)))
    for i in range(8):  # PS from t0 + 7: TAM at t0 and t0 + 5 have no ephemeris
        msgs.append(("/sampex/ephemeris", stamp(Ephemeris(sun=v3(1, 0, 0), b_model=v3(0, 1e-5, 2e-5)),
                                                t0 + 7 + 6 * i)))

    acs = NodeProcess("acs_triad", ["--params-file", ACS_PARAMS], env=env, log_path=tmp_path / "acs.log")
    with acs:
        _wait_matched(lst)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not all(p.get_subscription_count() > 0 for p in pubs.values()):
            time.sleep(0.05)
        for topic, msg in msgs:
            pubs[topic].publish(msg)
        counts = {t: sum(1 for tp, _ in msgs if tp == t) for t in pubs}
        st = ReplayStatus(state=ReplayStatus.FINISHED, topics=sorted(counts),
                          counts=[counts[t] for t in sorted(counts)])
        status_pub.publish(st)

        def done() -> bool:
            return bool(lst.diag) and lst.diag[-1].get("tam_received") == "9" and lst.diag[-1].get(
                "pending") == "0"
        assert lst.wait(done, 30), (lst.diag[-1:], acs.output)
        assert acs.running(), acs.output
    assert acs.proc is not None and acs.proc.returncode == 0, acs.output
    assert "Traceback" not in acs.output
    d = lst.diag[-1]
    assert d["waiting_for_ephemeris"] == "2", d  # the two samples before the first PS set: not a fault
    assert d["rejected_bad_field"] == "2", d  # NaN and zero field
    assert d["dropped_duplicate"] == "1" and d["dropped_out_of_order"] == "1", d
    assert d["fss_bad_vector"] == "1", d
    # every accepted TAM sample got a status; the dropped ones none
    assert lst.wait(lambda: len(lst.status) == 7, 10), len(lst.status)
    reasons = [m.reason for m in lst.status]
    assert reasons[:4] == [5, 5, 4, 4] and reasons[4:] == [0, 0, 0], reasons
    assert len(lst.att) >= 1
