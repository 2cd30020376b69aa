"""Runtime fault counting and the /diagnostics publisher of the project's nodes."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from .qos import wall_timer

__all__ = ["DIAGNOSTICS_TOPIC", "DiagReport", "Diagnostics", "FaultCounter", "MessageRate"]

DIAGNOSTICS_TOPIC = "/diagnostics"


class FaultCounter:
    """Counts runtime faults; :meth:`guard` wraps a callback so a fault is logged and counted."""

    def __init__(self, node: Node) -> None:
        self._node = node
        self.count = 0
        self.last = ""

    def record(self, where: str, exc: BaseException) -> None:
        self.count += 1
        self.last = f"{where}: {type(exc).__name__}: {exc}"
        self._node.get_logger().error(self.last, throttle_duration_sec=1.0)

    def guard(self, fn: Callable[..., Any], where: str | None = None) -> Callable[..., Any]:
        label = where or str(getattr(fn, "__name__", "callback"))

        def wrapped(*args: Any, **kwargs: Any) -> Any:
            try:
                return fn(*args, **kwargs)
            except Exception as exc:  # a runtime fault must not crash the node
                self.record(label, exc)
                return None

        return wrapped


class MessageRate:
    """Messages per second over wall clock between two :meth:`update` calls (a diagnostics period)."""

    def __init__(self) -> None:
        self._mark = (time.monotonic(), 0)
        self.per_s = 0.0

    def update(self, total: int, now: float) -> float:
        """The rate since the last call, given the ``total`` count at monotonic time ``now`` (s)."""
        t0, n0 = self._mark
        if now > t0:
            self.per_s = (total - n0) / (now - t0)
        self._mark = (now, total)
        return self.per_s


@dataclass(frozen=True)
class DiagReport:
    """What :class:`Diagnostics` publishes: level (Diagnostics.OK/WARN/ERROR = 0/1/2), message, values."""

    level: int = 0
    message: str = "ok"
    values: dict[str, object] = field(default_factory=dict)


class Diagnostics:
    """Publishes ``collect()`` as a DiagnosticArray on /diagnostics every ``period_s``.

    Stamps come from the node clock (bag time for nodes with use_sim_time), or from
    ``stamp_ns()`` (the player: the bag time it publishes on /clock), so one graph has one
    time base.
    """

    OK = 0
    WARN = 1
    ERROR = 2

    def __init__(self, node: Node, collect: Callable[[], DiagReport], *, period_s: float = 1.0,
                 stamp_ns: Callable[[], int] | None = None) -> None:
        self._node = node
        self._collect = collect
        #: the time base of the stamps: the node clock (sim time under use_sim_time), or ``stamp_ns``
        self._stamp_ns = stamp_ns
        self._pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        self._timer = wall_timer(node, period_s, self.publish)

    def publish(self) -> None:
        try:
            rep = self._collect()
        except Exception as exc:
            rep = DiagReport(self.ERROR, f"diagnostics failed: {exc}")
        st = DiagnosticStatus()
        st.level = bytes([int(rep.level)])
        st.name = f"{self._node.get_name()}"
        st.message = rep.message
        st.hardware_id = "sampex_att_ros"
        st.values = [KeyValue(key=str(k), value=str(v)) for k, v in rep.values.items()]
        arr = DiagnosticArray()
        if self._stamp_ns is None:
            arr.header.stamp = self._node.get_clock().now().to_msg()
        else:
            arr.header.stamp.sec, arr.header.stamp.nanosec = divmod(int(self._stamp_ns()), 1_000_000_000)
        arr.status = [st]
        self._pub.publish(arr)
