"""A helper process for the replay tests: listens, fakes a consumer, or publishes.

``python test/replay_probe.py MODE --out FILE [options]`` (ROS env from the test):

* ``listen``: records /clock, /replay/status and /diagnostics as JSON lines in FILE
  until SIGINT/SIGTERM; also subscribes (raw) to ``--topics`` (``topic=pkg/msg/Type,...``).
* ``consumer``: a flow-control consumer named ``--name`` that subscribes to
  ``--topics`` and keeps sending heartbeat acks whose counts never increase.
* ``finished``: publishes a latched ReplayStatus FINISHED claiming ``--count`` messages
  on ``--topic``, and ``--send`` Vector3Stamped messages on it once a subscriber matched.
* ``advertise``: publishes ``--type`` on ``--topic`` (one default message per second).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sampex_att_msgs.msg import ReplayAck, ReplayStatus

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sampex_att_ros.nodes.common import ACK_TOPIC, STATUS_TOPIC, ack_qos, data_qos, latched_qos, message_class


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["listen", "consumer", "finished", "advertise"])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--name", default="probe")
    ap.add_argument("--topics", default="")
    ap.add_argument("--topic", default="/x")
    ap.add_argument("--type", default="geometry_msgs/msg/Vector3Stamped")
    ap.add_argument("--count", type=int, default=0)
    ap.add_argument("--send", type=int, default=0)
    args = ap.parse_args()
    stop = False

    def on_signal(signum: int, frame: Any) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = Node(f"probe_{args.mode}")
    out = args.out.open("w")
    keep: list[Any] = []

    def dump(kind: str, **values: Any) -> None:
        out.write(json.dumps({"kind": kind, **values}) + "\n")
        out.flush()

    def on_clock(m: Any) -> None:
        dump("clock", t_ns=m.clock.sec * 10**9 + m.clock.nanosec)

    def on_status(m: Any) -> None:
        dump("status", state=int(m.state), topics=list(m.topics), counts=[int(c) for c in m.counts])

    def on_diag(m: Any) -> None:
        for st in m.status:
            level = st.level[0] if isinstance(st.level, bytes) else int(st.level)
            dump("diag", name=st.name, level=level, message=st.message,
                 values={kv.key: kv.value for kv in st.values})

    if args.mode == "listen":
        keep.append(node.create_subscription(Clock, "/clock", on_clock, data_qos(1000)))
        keep.append(node.create_subscription(ReplayStatus, STATUS_TOPIC, on_status, latched_qos(10)))
        keep.append(node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 100))
        for item in [t for t in args.topics.split(",") if t]:  # lets the player wait for us (min_subscribers)
            topic, _, msgtype = item.partition("=")
            cls = message_class(msgtype or "geometry_msgs/msg/Vector3Stamped")
            keep.append(node.create_subscription(cls, topic, lambda m: None, data_qos(10000), raw=True))
        dump("ready")
    elif args.mode == "consumer":
        topics = [t for t in args.topics.split(",") if t]
        pub = node.create_publisher(ReplayAck, ACK_TOPIC, ack_qos())
        for t in topics:
            sub = node.create_subscription(Vector3Stamped, t, lambda m: None, data_qos(10000), raw=True)
            keep.append(sub)

        def beat() -> None:
            msg = ReplayAck(consumer=args.name, topics=sorted(topics), counts=[0] * len(topics), depth=10000)
            pub.publish(msg)

        keep.append(node.create_timer(0.1, beat))
        dump("ready")
    elif args.mode == "finished":
        status = node.create_publisher(ReplayStatus, STATUS_TOPIC, latched_qos())
        status.publish(ReplayStatus(state=ReplayStatus.FINISHED, topics=[args.topic], counts=[args.count]))
        data = node.create_publisher(Vector3Stamped, args.topic, data_qos(100))
        sent = 0

        def send() -> None:
            nonlocal sent
            if sent < args.send and data.get_subscription_count() > 0:
                time.sleep(0.5)  # the subscription is matched on both ends before the burst
                for i in range(args.send):
                    m = Vector3Stamped()
                    m.header.stamp.sec = 100 + i
                    data.publish(m)
                sent = args.send
                dump("sent", n=sent)

        keep.append(node.create_timer(0.1, send))
        dump("ready")
    else:
        cls = message_class(args.type)
        pub = node.create_publisher(cls, args.topic, 10)
        keep.append(node.create_timer(1.0, lambda: pub.publish(cls())))
        dump("ready")
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    out.close()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
