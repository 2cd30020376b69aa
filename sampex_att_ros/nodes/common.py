"""Shared pieces of the project's nodes: the node base, main(), message types, re-exports.

A node of this package is a :class:`ProjectNode` built by :func:`run_node`; its parameters
are the fields of configuration dataclasses (:mod:`sampex_att_ros.params.node_configs`)::

    @dataclass(frozen=True)
    class MyConfig(Config):
        rate: float = param(1.0, "playback speed factor; 0 = as fast as possible", lo=0.0,
                            settable=True)
        topics: tuple[str, ...] = param((), "topics to publish (empty = all)")

    class MyNode(ProjectNode):
        def __init__(self) -> None:
            super().__init__("my_node", (MyConfig,))
            self.params["rate"]            # validated value (kept up to date on set)
            self.configs[MyConfig]         # the configuration built at start
            self.faults.guard(callback)    # runtime faults are counted, never crash the node
            self.diagnostics = Diagnostics(self, self.collect)   # /diagnostics at 1 Hz

    def main(args=None) -> int:
        return run_node(MyNode, prog="my_node", args=args)

* Every field is declared up front as a ROS parameter with a ``ParameterDescriptor``
  description and constraints (:mod:`.params`). Values are checked at start (a bad one raises
  :class:`ParameterError`, which :func:`run_node` turns into a one-line message
  naming the parameter and exit code 2) and on every later set (the on-set
  callback returns ``SetParametersResult(successful=False, reason=...)``). A start
  value for a name the node does not declare (a misspelling) is refused the same way.
* A params file that is missing or not valid YAML is one line naming the file, exit 2.
* :func:`run_node` installs SIGINT/SIGTERM handlers that ask the node to stop;
  the node's :meth:`ProjectNode.close` then runs (close files, flush) and the
  process exits with ``node.exit_code``.
* :class:`AckReporter` (:mod:`.flow`) lets any consumer take part in the player's
  flow control (protocol in :mod:`sampex_att_ros.nodes.player`)::

      self.ack = AckReporter(self, "acs_triad", topics=["/sampex/fss", "/sampex/tam"])
      # in each subscription callback, after handling the message:
      self.ack.received("/sampex/tam")

Parameters, QoS, diagnostics and flow control live in :mod:`.params`, :mod:`.qos`,
:mod:`.diag` and :mod:`.flow`; every name is re-exported here.
"""

from __future__ import annotations

import importlib
import os
import re
import resource
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from types import FrameType
from typing import Any

import rclpy
import rclpy.utilities
from rclpy.duration import Duration
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..core.config_fields import Config
from ..core.errors import NodeStartError, ParameterError, ParamsFileError, SampexAttError
from ..params.files import load_params_file, wildcard_names
from ..params.node_configs import NodeConfig
from .diag import DIAGNOSTICS_TOPIC, Diagnostics, DiagReport, FaultCounter
from .flow import ACK_TOPIC, STATUS_TOPIC, AckReporter, FlowLedger
from .params import build_config, declare_parameters, parameter_infos, reject_unknown_overrides
from .qos import (
    ack_qos,
    data_qos,
    graph_name,
    latched_qos,
    lean_publisher_events,
    lean_subscription_events,
    output_qos,
    take_queued,
    wall_timer,
)

__all__ = [
    "ACK_TOPIC",
    "CPU_LOG_PREFIX",
    "DIAGNOSTICS_TOPIC",
    "PEAK_MEMORY_LOG_PREFIX",
    "SPIN_CPU_LOG_PREFIX",
    "STATUS_TOPIC",
    "AckReporter",
    "DiagReport",
    "Diagnostics",
    "FaultCounter",
    "FlowLedger",
    "NodeStartError",
    "ParameterError",
    "ProjectNode",
    "ack_qos",
    "check_params_files",
    "data_qos",
    "graph_name",
    "latched_qos",
    "lean_publisher_events",
    "lean_subscription_events",
    "make_executor",
    "message_class",
    "output_qos",
    "run_node",
    "take_queued",
    "usage",
    "wall_timer",
    "wildcard_parameter_names",
]


#: Start of the line every node logs at exit with its process CPU time (user + system, s).
CPU_LOG_PREFIX = "cpu time: "
#: Start of the line every node logs at exit with the CPU of its spinning thread (s): the executor
#: and every callback it ran, without start-up, DDS threads or a worker thread (the player's).
SPIN_CPU_LOG_PREFIX = "spin cpu time: "
#: Start of the line a node logs at exit with its peak resident memory (bench/pipeline.py).
PEAK_MEMORY_LOG_PREFIX = "peak memory: "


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


# -- node base and main() ----------------------------------------------------------------------
class ProjectNode(Node):
    """Base of the project's nodes: declared parameters, fault counter, a done flag.

    Subclasses set ``self.done = True`` (and ``exit_code``) to end :func:`run_node`, and
    override :meth:`close` to release files; ``close`` runs once, also after SIGINT/SIGTERM.
    """

    #: names from ``/**`` params-file sections (set by :func:`run_node`): shared by every
    #: node, so a name this node does not declare is only warned about.
    shared_parameter_names: frozenset[str] = frozenset()

    def __init__(self, name: str, configs: Sequence[type[Config]], *,
                 defaults: Mapping[str, Any] | None = None, **kwargs: Any) -> None:
        """Declare the fields of ``configs`` as the node's parameters (``defaults``: this node's
        own defaults in place of declared ones) and build each configuration from them."""
        super().__init__(name, **kwargs)
        self.done = False
        self.exit_code = 0
        self.faults = FaultCounter(self)
        try:
            #: parameter name -> value, checked, kept up to date when a settable one is set
            self.params = declare_parameters(self, configs, defaults=defaults)
            reject_unknown_overrides(self, list(self.params), shared=self.shared_parameter_names)
            #: each configuration as built at start (its cross-field rules checked)
            self.configs: dict[type[Config], Config] = {c: build_config(c, self.params) for c in configs}
        except BaseException:
            self.destroy_node()
            raise

    def finish(self, exit_code: int = 0) -> None:
        self.exit_code = exit_code
        self.done = True

    def fail(self, message: str, exit_code: int = 2) -> None:
        """End the node with one line ``<node>: error: message`` on stderr and ``exit_code``."""
        print(f"{self.get_name()}: error: {message}", file=sys.stderr, flush=True)
        self.finish(exit_code)

    def stop_requested(self) -> float:
        """The first SIGINT/SIGTERM came: how long (s) to keep spinning to end cleanly, calling
        :meth:`finish` when done (0, the default: stop at once).  A second signal, or the
        time running out, stops the node whatever it is doing."""
        return 0.0

    def close(self, *, interrupted: bool = False) -> None:
        """Release resources (called once by :func:`run_node`)."""


def _params_files(argv: Sequence[str]) -> list[str]:
    files: list[str] = []
    for i, a in enumerate(argv):
        if a == "--params-file" and i + 1 < len(argv):
            files.append(argv[i + 1])
    return files


def wildcard_parameter_names(argv: Sequence[str]) -> frozenset[str]:
    """Names set in the ``/**`` (all nodes) sections of the ``--params-file`` files of ``argv``."""
    names: set[str] = set()
    for name in _params_files(argv):
        try:
            names |= wildcard_names(name)
        except ParamsFileError:
            continue  # check_params_files reports it
    return frozenset(names)


def check_params_files(argv: Sequence[str]) -> None:
    """Raise :class:`ParameterError` naming a ``--params-file`` that is missing or not YAML.

    Files are read as rcl reads them (:mod:`sampex_att_ros.params.files`: the tuple tag
    that launch writes for list arguments is a plain list).
    """
    for name in _params_files(argv):
        try:
            load_params_file(name)
        except ParamsFileError as exc:
            raise ParameterError(str(exc)) from None


def _rcl_message(exc: BaseException) -> str:
    """rcl's error as one line, without its source locations."""
    text = " ".join(str(exc).split())
    return re.sub(r",? at /[^ ,]+:\d+", "", text).strip()


def usage(prog: str, summary: str, configs: Sequence[type[Config]],
          defaults: Mapping[str, Any] | None = None) -> str:
    """What ``<node> --help`` prints: how to run it and every parameter with its default."""
    lines = [f"usage: {prog} [--help] [--ros-args [-p NAME:=VALUE ...] [--params-file FILE] "
             "[-r FROM:=TO ...]]", "", summary.strip(), "", "parameters (NAME  default  description):"]
    for info in parameter_infos(configs, defaults):
        value = info.default
        default = repr(value) if isinstance(value, str) else list(value) if isinstance(value, tuple) \
            else value
        unit = f" [{info.unit}]" if info.unit else ""
        rw = " (may be set while running)" if info.settable else ""
        lines.append(f"  {info.name}  {default}  {info.description}{unit}{rw}")
    lines += ["", f"example: ros2 run sampex_att_ros {prog} --ros-args --params-file config/{prog}.yaml"]
    return "\n".join(lines)


def _wants_help(argv: Sequence[str]) -> bool:
    head = list(argv[1:])
    if "--ros-args" in head:
        head = head[:head.index("--ros-args")]
    return any(a in ("-h", "--help") for a in head)


#: At exit, how long a node waits for its RELIABLE subscribers to acknowledge what it
#: published, s.  A lost DDS sample is repaired only while its writer lives (Fast DDS
#: heartbeats every 3 s by default): a node that exits right after its last publish (an
#: estimator's finished ack, its last outputs) would otherwise lose it under load.
DELIVERY_TIMEOUT_S = 5.0


def _deliver_published(node: Node) -> None:
    """Wait (at most :data:`DELIVERY_TIMEOUT_S` in all) until every publisher's samples are
    acknowledged by the subscribers still matched; log the ones that are not."""
    deadline = time.monotonic() + DELIVERY_TIMEOUT_S
    unacked = []
    for pub in list(node.publishers):
        left_s = max(0.0, deadline - time.monotonic())
        try:
            if not pub.wait_for_all_acked(Duration(nanoseconds=int(left_s * 1e9))):
                unacked.append(pub.topic_name)
        except Exception:  # a publisher already destroyed: nothing to deliver
            continue
    if unacked:
        node.get_logger().warning(f"not acknowledged by every subscriber after {DELIVERY_TIMEOUT_S} s: "
                                  + ", ".join(sorted(unacked)))


def make_executor(kind: str) -> Executor:
    """The executor of parameter ``executor`` (:data:`~sampex_att_ros.params.node_configs.EXECUTORS`)."""
    return EventsExecutor() if kind == "events" else SingleThreadedExecutor()


def run_node(
    factory: Callable[[], ProjectNode],
    *,
    prog: str,
    args: Sequence[str] | None = None,
    spin_timeout_s: float = 0.1,
    help_text: Callable[[], str] | None = None,
) -> int:
    """Init rclpy, build the node, spin it with the executor its ``executor`` parameter names
    until it is done or SIGINT/SIGTERM, close; exit code.

    ``-h``/``--help`` (before ``--ros-args``) prints ``help_text()`` and returns 0.
    Start failures (:class:`~sampex_att_ros.core.errors.SampexAttError`: bad parameter or
    params file, missing bag, unknown type; or rcl refusing the arguments) print one
    line ``<node>: error: ...`` and return 2.
    """
    argv = list(sys.argv if args is None else args)
    if help_text is not None and _wants_help(argv):
        print(help_text())
        return 0
    signals = [0]  # SIGINT/SIGTERM received so far

    def on_signal(signum: int, frame: FrameType | None) -> None:
        signals[0] += 1

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    node: ProjectNode | None = None
    try:
        try:
            check_params_files(argv)
            ProjectNode.shared_parameter_names = wildcard_parameter_names(argv)
            try:
                rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
            except Exception as exc:  # RCLError: unparsable arguments or params file
                raise ParameterError(f"cannot start: {_rcl_message(exc)}") from None
            node = factory()
        except SampexAttError as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr, flush=True)
            return 2
        # a node without NodeConfig among its configurations spins with the declared default
        executor = make_executor(str(node.params.get("executor", NodeConfig.spec("executor").default)))
        executor.add_node(node)
        drain_until: float | None = None
        spin_cpu_s = -time.thread_time()
        try:
            while not node.done:
                if signals[0]:
                    if drain_until is None:  # the first signal: the node may end its work first
                        drain_until = time.monotonic() + node.stop_requested()
                    if signals[0] > 1 or time.monotonic() >= drain_until:
                        break
                try:
                    executor.spin_once(timeout_sec=spin_timeout_s)
                except Exception as exc:  # an unguarded callback fault: count it, keep running
                    node.faults.record("executor", exc)
        finally:
            spin_cpu_s += time.thread_time()
            try:
                node.close(interrupted=bool(signals[0]) and not node.done)
            except SampexAttError as exc:
                print(f"{prog}: error: {exc}", file=sys.stderr, flush=True)
                node.exit_code = node.exit_code or 1
            executor.shutdown(timeout_sec=1.0)
            _deliver_published(node)
            # process CPU (all threads, DDS included) for the benches (bench/pipeline.py)
            node.get_logger().info(f"{CPU_LOG_PREFIX}{time.process_time():.3f} s")
            node.get_logger().info(f"{SPIN_CPU_LOG_PREFIX}{spin_cpu_s:.3f} s")
            # ru_maxrss: KiB on Linux
            peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
            node.get_logger().info(f"{PEAK_MEMORY_LOG_PREFIX}{peak_mib:.1f} MiB")
        return int(node.exit_code)
    finally:
        watchdog = _teardown_watchdog(prog, int(node.exit_code) if node is not None else 2)
        if node is not None:
            node.destroy_node()
        rclpy.utilities.try_shutdown()
        watchdog.cancel()
        for s, h in old.items():
            signal.signal(s, h)


#: Longest wait for the node's DDS entities to be destroyed at exit (s).  The node's work is
#: done and logged by then (bag closed, last messages acknowledged); a participant whose
#: deletion blocks (a known class of DDS teardown hangs, seen here under heavy load) must not
#: keep the process, and the graph waiting for it, alive.
TEARDOWN_TIMEOUT_S = 10.0


def _teardown_watchdog(prog: str, code: int) -> threading.Timer:
    """A started timer that ends the process with ``code`` if teardown outlasts
    :data:`TEARDOWN_TIMEOUT_S` (one line on stderr saying so)."""

    def force_exit() -> None:
        print(f"{prog}: DDS teardown did not finish within {TEARDOWN_TIMEOUT_S:g} s; "
              f"exiting with code {code}", file=sys.stderr, flush=True)
        sys.stdout.flush()
        os._exit(code)

    timer = threading.Timer(TEARDOWN_TIMEOUT_S, force_exit)
    timer.daemon = True
    timer.start()
    return timer
