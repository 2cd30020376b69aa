"""Shared pieces of the project's nodes: parameters, QoS, diagnostics, replay acks, main().

A node of this package is a :class:`ProjectNode` built by :func:`run_node`::

    SPECS = (
        ParamSpec("rate", 1.0, "playback speed factor; 0 = as fast as possible", check=at_least(0.0)),
        ParamSpec("topics", [], "topics to publish (empty = all)"),
    )

    class MyNode(ProjectNode):
        def __init__(self) -> None:
            super().__init__("my_node", SPECS)
            self.params["rate"]            # validated value (kept up to date on set)
            self.faults.guard(callback)    # runtime faults are counted, never crash the node
            self.diagnostics = Diagnostics(self, self.collect)   # /diagnostics at 1 Hz

    def main(args=None) -> int:
        return run_node(MyNode, prog="my_node", args=args)

* Every parameter is declared up front with a ``ParameterDescriptor`` description.
  Values are checked at start (a bad one raises :class:`ParameterError`, which
  :func:`run_node` turns into a one-line message naming the parameter and exit
  code 2) and on every later set (the on-set callback returns
  ``SetParametersResult(successful=False, reason=...)``).
* :func:`run_node` installs SIGINT/SIGTERM handlers that ask the node to stop;
  the node's :meth:`ProjectNode.close` then runs (close files, flush) and the
  process exits with ``node.exit_code``.
* :class:`AckReporter` lets any consumer take part in the player's flow control
  (protocol in :mod:`sampex_att_ros.nodes.player`)::

      self.ack = AckReporter(self, "acs_triad", topics=["/sampex/fss", "/sampex/tam"])
      # in each subscription callback, after handling the message:
      self.ack.received("/sampex/tam")
"""

from __future__ import annotations

import importlib
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from types import FrameType
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sampex_att_msgs.msg import ReplayAck, ReplayStatus

from ..errors import SampexAttError

__all__ = [
    "ACK_TOPIC",
    "DIAGNOSTICS_TOPIC",
    "STATUS_TOPIC",
    "AckReporter",
    "DiagReport",
    "Diagnostics",
    "FaultCounter",
    "NodeStartError",
    "ParamSpec",
    "ParameterError",
    "ProjectNode",
    "ack_qos",
    "at_least",
    "data_qos",
    "declare_parameters",
    "greater_than",
    "latched_qos",
    "message_class",
    "non_empty",
    "one_of",
    "run_node",
    "topic_list",
    "wall_timer",
]

STATUS_TOPIC = "/replay/status"
ACK_TOPIC = "/replay/ack"
DIAGNOSTICS_TOPIC = "/diagnostics"


class ParameterError(SampexAttError):
    """A node parameter has a bad value; the message names the parameter."""


class NodeStartError(SampexAttError):
    """A node cannot start (missing input, unknown type, ...); the message names what."""


# -- QoS ----------------------------------------------------------------------------------------
def data_qos(depth: int) -> QoSProfile:
    """Replay data: RELIABLE, KEEP_LAST ``depth``, VOLATILE (depth > flow-control window)."""
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_LAST,
        depth=int(depth),
        durability=DurabilityPolicy.VOLATILE,
    )


def latched_qos(depth: int = 1) -> QoSProfile:
    """Latched-like: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST ``depth`` (late joiners get the last)."""
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_LAST,
        depth=int(depth),
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def ack_qos() -> QoSProfile:
    """Replay acks: RELIABLE, KEEP_LAST 100, VOLATILE (acks are cumulative)."""
    return data_qos(100)


def wall_timer(node: Node, period_s: float, callback: Callable[[], Any]) -> Any:
    """A timer on the steady clock: it runs also with use_sim_time before /clock arrives."""
    return node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


# -- message types ------------------------------------------------------------------------------
def message_class(msgtype: str) -> Any:
    """The rclpy message class of ``pkg/msg/Name`` (NodeStartError when it has no type support)."""
    parts = msgtype.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise NodeStartError(f"type {msgtype}: not a message type name (expected pkg/msg/Name)")
    pkg, sub, name = parts
    try:
        module = importlib.import_module(f"{pkg}.{sub}")
        cls = getattr(module, name)
    except (ImportError, AttributeError) as exc:
        raise NodeStartError(f"type {msgtype}: no Python type support installed ({exc})") from None
    return cls


# -- parameters ---------------------------------------------------------------------------------
Check = Callable[[Any], "str | None"]


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter: name, default (fixes the type), description, optional check.

    ``check(value)`` returns None when the value is acceptable, else the reason.
    Float parameters also accept integers (``rate:=1``). ``read_only`` parameters
    can only be given at start.
    """

    name: str
    default: bool | int | float | str | list[str]
    description: str
    check: Check | None = None
    read_only: bool = False
    constraints: str = ""

    @property
    def kind(self) -> str:
        d = self.default
        if isinstance(d, bool):
            return "bool"
        if isinstance(d, int):
            return "int"
        if isinstance(d, float):
            return "float"
        if isinstance(d, str):
            return "str"
        return "str_list"


_TYPES = {
    "bool": (ParameterType.PARAMETER_BOOL, Parameter.Type.BOOL),
    "int": (ParameterType.PARAMETER_INTEGER, Parameter.Type.INTEGER),
    "float": (ParameterType.PARAMETER_DOUBLE, Parameter.Type.DOUBLE),
    "str": (ParameterType.PARAMETER_STRING, Parameter.Type.STRING),
    "str_list": (ParameterType.PARAMETER_STRING_ARRAY, Parameter.Type.STRING_ARRAY),
}


def _coerce(spec: ParamSpec, value: Any) -> tuple[Any, str | None]:
    kind = spec.kind
    if kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    ok = {
        "bool": lambda v: isinstance(v, bool),
        "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "float": lambda v: isinstance(v, float),
        "str": lambda v: isinstance(v, str),
        "str_list": lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v),
    }[kind](value)
    if not ok:
        return value, f"expected a {kind.replace('_', ' ')}, got {value!r}"
    if kind == "str_list":
        value = list(value)
    if spec.check is not None:
        reason = spec.check(value)
        if reason:
            return value, f"{reason} (got {value!r})"
    return value, None


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare and check ``specs`` on ``node``; returns the live dict of values.

    Raises :class:`ParameterError` naming the parameter when a start value is bad.
    Later sets go through the same checks (on-set callback) and update the dict.
    """
    values: dict[str, Any] = {}
    by_name = {s.name: s for s in specs}
    for spec in specs:
        ros_type, py_type = _TYPES[spec.kind]
        desc = ParameterDescriptor(
            name=spec.name,
            description=spec.description,
            read_only=spec.read_only,
            additional_constraints=spec.constraints,
        )
        if spec.kind == "float":
            desc.dynamic_typing = True  # accept rate:=1 as well as rate:=1.0
        else:
            desc.type = ros_type
        try:
            if spec.kind == "str_list":
                param = node.declare_parameter(spec.name, py_type, desc)
                value = param.value if param.type_ != Parameter.Type.NOT_SET else list(spec.default)  # type: ignore[arg-type]
            else:
                value = node.declare_parameter(spec.name, spec.default, desc).value
        except Exception as exc:  # InvalidParameterTypeException and friends
            raise ParameterError(f"parameter {spec.name}: {exc}") from None
        value, reason = _coerce(spec, value)
        if reason:
            raise ParameterError(f"parameter {spec.name}: {reason}")
        values[spec.name] = value

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            _, reason = _coerce(spec, p.value)
            if reason:
                return SetParametersResult(successful=False, reason=f"parameter {p.name}: {reason}")
        return SetParametersResult(successful=True)

    def post_set(params: list[Parameter]) -> None:
        for p in params:
            spec = by_name.get(p.name)
            if spec is not None:
                values[p.name] = _coerce(spec, p.value)[0]

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
    return values


def at_least(lo: float) -> Check:
    return lambda v: None if v >= lo else f"must be >= {lo}"


def greater_than(lo: float) -> Check:
    return lambda v: None if v > lo else f"must be > {lo}"


def one_of(*choices: str) -> Check:
    return lambda v: None if v in choices else f"must be one of {', '.join(choices)}"


def non_empty(v: Any) -> str | None:
    return None if v else "must not be empty"


def topic_list(v: Sequence[str]) -> str | None:
    """Check for a list of absolute topic names."""
    bad = [t for t in v if not t.startswith("/") or " " in t]
    return f"topic names must be absolute (start with '/'): {', '.join(bad)}" if bad else None


# -- faults and diagnostics ---------------------------------------------------------------------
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
        label = where or getattr(fn, "__name__", "callback")

        def wrapped(*args: Any, **kwargs: Any) -> Any:
            try:
                return fn(*args, **kwargs)
            except Exception as exc:  # a runtime fault must not crash the node
                self.record(label, exc)
                return None

        return wrapped


@dataclass(frozen=True)
class DiagReport:
    """What :class:`Diagnostics` publishes: level (Diagnostics.OK/WARN/ERROR = 0/1/2), message, values."""

    level: int = 0
    message: str = "ok"
    values: dict[str, object] = field(default_factory=dict)


class Diagnostics:
    """Publishes ``collect()`` as a DiagnosticArray on /diagnostics every ``period_s``."""

    OK = 0
    WARN = 1
    ERROR = 2

    def __init__(self, node: Node, collect: Callable[[], DiagReport], *, period_s: float = 1.0) -> None:
        self._node = node
        self._collect = collect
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
        arr.header.stamp = self._node.get_clock().now().to_msg()
        arr.status = [st]
        self._pub.publish(arr)


# -- replay acknowledgements -------------------------------------------------------------------
class AckReporter:
    """Consumer side of the player's flow control (see :mod:`sampex_att_ros.nodes.player`).

    Sends ReplayAck (consumer name, subscribed topics, cumulative received counts) on
    /replay/ack every ``every`` messages and every ``period_s`` when counts changed, plus
    a heartbeat every 0.5 s so a player started later sees the consumer. Listens to
    /replay/status; once it says FINISHED and every counted message of this consumer's
    topics has arrived, ``on_finished()`` runs (if given) and the ack carries
    ``finished=True`` (with ``on_finished`` given, the consumer calls :meth:`mark_finished`
    itself when its work is done).

    ``announce=False`` holds acks back until :meth:`announce` (a consumer that is still
    creating its subscriptions must not let the player start).
    """

    def __init__(
        self,
        node: Node,
        consumer: str,
        *,
        topics: Iterable[str] = (),
        every: int = 256,
        period_s: float = 0.05,
        announce: bool = True,
        on_finished: Callable[[], None] | None = None,
    ) -> None:
        self._node = node
        self.consumer = consumer
        self.counts: dict[str, int] = {t: 0 for t in topics}
        self.every = max(1, int(every))
        self._since = 0
        self._dirty = True
        self._last_sent = 0.0
        self.announced = announce
        self.finished = False
        self.complete_seen = False
        self.status: ReplayStatus | None = None
        self._on_finished = on_finished
        self._lock = threading.Lock()
        self._pub = node.create_publisher(ReplayAck, ACK_TOPIC, ack_qos())
        self._sub = node.create_subscription(ReplayStatus, STATUS_TOPIC, self._on_status, latched_qos())
        self._timer = wall_timer(node, period_s, self._tick)

    def add_topic(self, topic: str) -> None:
        with self._lock:
            self.counts.setdefault(topic, 0)
            self._dirty = True

    def announce(self) -> None:
        """Start sending acks (the consumer is ready for the player to start)."""
        if not self.announced:
            self.announced = True
            self.send()

    def received(self, topic: str, n: int = 1) -> None:
        """Count ``n`` handled messages of ``topic`` (call after handling them)."""
        with self._lock:
            self.counts[topic] = self.counts.get(topic, 0) + n
            self._since += n
            self._dirty = True
            due = self._since >= self.every
        if due and self.announced:
            self.send()
        if self.status is not None and self.status.state == ReplayStatus.FINISHED:
            self._check_complete()

    def expected(self) -> dict[str, int]:
        """Counts the player published on this consumer's topics (after FINISHED: the totals)."""
        st = self.status
        if st is None:
            return {}
        return {t: int(c) for t, c in zip(st.topics, st.counts, strict=False) if t in self.counts}

    def is_complete(self) -> bool:
        """True once FINISHED was seen and every published message of our topics arrived."""
        st = self.status
        if st is None or st.state != ReplayStatus.FINISHED:
            return False
        return all(self.counts.get(t, 0) >= c for t, c in self.expected().items())

    def mark_finished(self) -> None:
        """Tell the player this consumer is done (ack with finished=True)."""
        self.finished = True
        self.send()

    def send(self) -> None:
        if not self.announced:
            return
        with self._lock:
            topics = sorted(self.counts)
            counts = [self.counts[t] for t in topics]
            self._since = 0
            self._dirty = False
        msg = ReplayAck()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.consumer = self.consumer
        msg.topics = topics
        msg.counts = counts
        msg.finished = self.finished
        self._pub.publish(msg)
        self._last_sent = time.monotonic()

    def _tick(self) -> None:
        if self.announced and (self._dirty or time.monotonic() - self._last_sent > 0.5):
            self.send()

    def _on_status(self, msg: ReplayStatus) -> None:
        self.status = msg
        if msg.state == ReplayStatus.FINISHED:
            self._check_complete()

    def _check_complete(self) -> None:
        if self.complete_seen or not self.is_complete():
            return
        self.complete_seen = True
        self.send()
        if self._on_finished is not None:
            self._on_finished()
        else:
            self.mark_finished()


# -- node base and main() ----------------------------------------------------------------------
class ProjectNode(Node):
    """Base of the project's nodes: declared parameters, fault counter, a done flag.

    Subclasses set ``self.done = True`` (and ``exit_code``) to end :func:`run_node`, and
    override :meth:`close` to release files; ``close`` runs once, also after SIGINT/SIGTERM.
    """

    def __init__(self, name: str, specs: Sequence[ParamSpec], **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.done = False
        self.exit_code = 0
        self.faults = FaultCounter(self)
        try:
            self.params = declare_parameters(self, specs)
        except BaseException:
            self.destroy_node()
            raise

    def finish(self, exit_code: int = 0) -> None:
        self.exit_code = exit_code
        self.done = True

    def close(self, *, interrupted: bool = False) -> None:
        """Release resources (called once by :func:`run_node`)."""


def run_node(
    factory: Callable[[], ProjectNode],
    *,
    prog: str,
    args: Sequence[str] | None = None,
    spin_timeout_s: float = 0.1,
) -> int:
    """Init rclpy, build the node, spin until it is done or SIGINT/SIGTERM, close; exit code.

    Start failures (:class:`~sampex_att_ros.errors.SampexAttError`: bad parameter,
    missing bag, unknown type) print one line ``<node>: error: ...`` and return 2.
    """
    argv = list(sys.argv if args is None else args)
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node: ProjectNode | None = None
    try:
        try:
            node = factory()
        except SampexAttError as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr, flush=True)
            return 2
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        try:
            while not stop.is_set() and not node.done:
                try:
                    executor.spin_once(timeout_sec=spin_timeout_s)
                except Exception as exc:  # an unguarded callback fault: count it, keep running
                    node.faults.record("executor", exc)
        finally:
            try:
                node.close(interrupted=stop.is_set() and not node.done)
            except SampexAttError as exc:
                print(f"{prog}: error: {exc}", file=sys.stderr, flush=True)
                node.exit_code = node.exit_code or 1
            executor.shutdown(timeout_sec=1.0)
        return int(node.exit_code)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
