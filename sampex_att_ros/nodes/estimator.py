"""The generic estimator node: any estimator of the registry as a ROS 2 node.

``python -m sampex_att_ros.nodes.estimator NAME --ros-args --params-file config/NAME.yaml``
(the per-estimator executables, e.g. ``acs_triad``, are this node with the name fixed).

The node holds no math.  It

* declares one ROS parameter per field of the estimator's configuration (name,
  default, description with the unit, range check; read-only) plus the node's own
  parameters (:class:`~sampex_att_ros.params.node_configs.EstimatorNodeConfig`,
  ``consumer_name`` defaulting to the estimator's name, ``executor`` to single_threaded:
  :data:`~sampex_att_ros.params.node_configs.ESTIMATOR_EXECUTOR`), and builds the configuration
  from them (:mod:`sampex_att_ros.nodes.params`);
* subscribes to the estimator's input streams and publishes its outputs, topics and
  types from the stream table (:mod:`sampex_att_ros.io.streams`);
* converts messages to records and feeds the same
  :class:`~sampex_att_ros.core.streams.feed.Feed` the batch path runs, so its
  output equals ``sampex-att process`` message for message.  Messages are converted
  and fed in small batches (``batch_size`` messages, or whatever arrived within
  ``batch_period_s`` of wall time): that amortises the per-call cost of the
  vectorised estimators and changes nothing in the outputs (a Feed's outputs do not
  depend on how its input is chunked; the node == batch tests prove it);
* publishes outputs in time order, serialised (:func:`~sampex_att_ros.io.streams.output_cdr`);
* takes part in the player's flow control as consumer ``consumer_name`` and, when the
  player says FINISHED and every input arrived, flushes and reports what it published
  in its finished ack (the recorder waits for those counts);
* reports counters, pending samples and faults on /diagnostics; runtime faults are
  counted, never fatal.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import SampexAttError
from ..core.streams.feed import EstimatorSpec, Feed
from ..io.registry import load_estimator
from ..io.streams import output_cdr, stream
from ..io.typestore import project_typestore
from ..params.node_configs import EstimatorNodeConfig, estimator_node_defaults
from .common import (
    AckReporter,
    Diagnostics,
    DiagReport,
    ProjectNode,
    data_qos,
    graph_name,
    lean_publisher_events,
    lean_subscription_events,
    message_class,
    output_qos,
    run_node,
    take_queued,
    usage,
    wall_timer,
)

#: Start of the line the node logs at exit with the CPU of its own work (bench/pipeline.py).
WORK_CPU_LOG_PREFIX = "work cpu time: "
#: Start of the line it logs at exit with the input messages DDS reported lost (bench/pipeline.py).
LOST_LOG_PREFIX = "input messages lost: "

__all__ = ["LOST_LOG_PREFIX", "WORK_CPU_LOG_PREFIX", "EstimatorNode", "main", "run_estimator"]


class EstimatorNode(ProjectNode):
    """Messages in, records through a :class:`Feed`, messages out (see the module doc)."""

    def __init__(self, spec: EstimatorSpec) -> None:
        super().__init__(spec.name, (spec.config, EstimatorNodeConfig),
                         defaults=estimator_node_defaults(spec.name))
        self.spec = spec
        p = self.params
        self.config = self.configs[spec.config]
        self.feed = Feed(spec, self.config)
        self._store = project_typestore()
        depth = int(p["qos_depth"])
        self._inputs = {n: stream(n) for n in self.feed.inputs}
        self._inbox: dict[str, list[Any]] = {n: [] for n in self.feed.inputs}
        self._inbox_since: float | None = None
        self._inbox_count = 0
        self._pubs: dict[str, Any] = {}
        self.published: dict[str, int] = {}
        for name in spec.outputs:
            s = stream(name)
            self._pubs[s.topic] = self.create_publisher(message_class(s.msgtype), graph_name(s.topic),
                                                        output_qos(depth),
                                                        event_callbacks=lean_publisher_events())
            self.published[s.topic] = 0
        self.flushed = False
        #: CPU of this node's own work (receive, convert, estimate, publish, ack), thread time, s
        self.work_cpu_s = 0.0
        self.ack = AckReporter(self, str(p["consumer_name"]), topics=[s.topic for s in self._inputs.values()],
                               announce=False, on_finished=self.faults.guard(self._on_finished, "finish"),
                               published=self.published,
                               on_aborted=self.faults.guard(self._on_aborted, "abort"))
        self.lost: dict[str, int] = {s.topic: 0 for s in self._inputs.values()}
        self._subs: dict[str, Any] = {}
        for name, s in self._inputs.items():
            # raw: the serialised bytes, decoded a batch at a time (io.streams.StreamSpec.from_cdr)
            self._subs[name] = self.create_subscription(
                message_class(s.msgtype), graph_name(s.topic), self.faults.guard(self._receiver(name), name),
                data_qos(depth), event_callbacks=lean_subscription_events(self._on_lost(s.topic)), raw=True)
        # armed only while unfed messages wait: an idle timer still wakes the executor up
        self._batch_timer = wall_timer(self, float(p["batch_period_s"]),
                                       self.faults.guard(self._on_timer, "batch"))
        self._batch_timer.cancel()
        self.diagnostics = Diagnostics(self, self._diag)
        # Say hello (let the player start) once every output has a matched subscriber, so a
        # recorder's subscriptions are matched from this side too and the first outputs are
        # not lost (VOLATILE durability), or after ready_timeout_s in a graph nobody records.
        self._t_start = time.monotonic()
        self._ready_timer = wall_timer(self, 0.05, self.faults.guard(self._announce_when_matched, "start"))
        self.get_logger().info(f"{spec.name} configured: {self.config}")

    def _announce_when_matched(self) -> None:
        if self.ack.announced:
            self._ready_timer.cancel()
            return
        unmatched = [t for t, pub in self._pubs.items() if pub.get_subscription_count() == 0]
        waited = time.monotonic() - self._t_start
        if unmatched and waited < self.params["ready_timeout_s"]:
            return
        self._ready_timer.cancel()
        self.ack.announce()
        if unmatched:
            self.get_logger().info(f"ready ({', '.join(unmatched)} not subscribed after {waited:.1f} s)")
        else:
            self.get_logger().info("ready: every output subscribed")

    # -- inputs --------------------------------------------------------------------------------
    def _receiver(self, name: str) -> Callable[[Any], None]:
        topic = self._inputs[name].topic

        def on_msg(msg: Any) -> None:
            t0 = time.thread_time()
            try:
                handle(msg)
            finally:
                self.work_cpu_s += time.thread_time() - t0

        def handle(msg: Any) -> None:
            box = self._inbox[name]
            box.append(msg)
            # the rest of the burst in this wake-up (one executor wake-up per burst, not per message)
            more = take_queued(self._subs[name], int(self.params["batch_size"]))
            box.extend(more)
            n = 1 + len(more)
            if self._inbox_since is None:
                self._inbox_since = time.monotonic()
                self._batch_timer.reset()
            self._inbox_count += n
            if self._inbox_count >= self.params["batch_size"]:
                self._drain()
            self.ack.received(topic, n)

        return on_msg

    def _on_lost(self, topic: str) -> Callable[[Any], None]:
        def on_lost(status: Any) -> None:
            self.lost[topic] += int(getattr(status, "total_count_change", 1))
        return on_lost

    def _on_timer(self) -> None:
        since = self._inbox_since
        if since is not None and time.monotonic() - since >= self.params["batch_period_s"]:
            t0 = time.thread_time()
            self._drain()
            self.work_cpu_s += time.thread_time() - t0

    def _drain(self) -> None:
        """Convert and feed what arrived, stream by stream in input order; publish the outputs."""
        inbox, self._inbox = self._inbox, {n: [] for n in self.feed.inputs}
        self._inbox_since, self._inbox_count = None, 0
        self._batch_timer.cancel()
        for name in self.feed.inputs:
            msgs = inbox[name]
            if not msgs:
                continue
            for record in self._records(name, msgs):
                for out in self.feed.add(name, record):
                    self._publish(out)

    def _records(self, name: str, msgs: list[bytes]) -> list[Any]:
        """The batch of serialised messages as one record; if it does not decode or convert,
        message by message, the refused ones counted as faults."""
        spec = self._inputs[name]
        try:
            return [spec.from_cdr(msgs, self._store)]
        except Exception:  # a malformed message: found and counted one by one below
            out = []
            for m in msgs:
                try:
                    out.append(spec.from_cdr([m], self._store))
                except Exception as exc:  # bad input is a counted fault, never fatal
                    self.faults.record(f"{name} input", exc)
            return out

    def _on_finished(self) -> None:
        """The player is done and every input arrived: flush with the batch rule, report."""
        t0 = time.thread_time()
        self._flush()
        self.work_cpu_s += time.thread_time() - t0
        self.ack.mark_finished()
        self._maybe_exit()

    def _on_aborted(self) -> None:
        """The player stopped before the end: flush what arrived (a partial output), stop."""
        self.get_logger().info("replay ABORTED: flushing what arrived")
        self._flush()
        self.ack.mark_finished()
        self._maybe_exit()

    def _maybe_exit(self) -> None:
        if self.params["exit_on_finished"]:
            # after the finished ack has had a moment to leave (a one-shot wall timer)
            def stop() -> None:
                timer.cancel()
                self.finish(0)
            timer = wall_timer(self, 0.3, stop)

    def _flush(self) -> None:
        self._drain()
        if not self.flushed:
            for out in self.feed.flush():
                self._publish(out)
        self.flushed = True

    # -- outputs -------------------------------------------------------------------------------
    def _publish(self, outputs: dict[str, Any]) -> None:
        """The outputs serialised (columns encoded whole where the streams can) and published
        as bytes, in publish order (io.streams.output_cdr)."""
        table = output_cdr(self.spec, outputs)
        pubs = [self._pubs[t] for t in table.names]
        for k, data in zip(table.topic.tolist(), table.data, strict=True):
            pubs[k].publish(data)
        for k, n in zip(*np.unique(table.topic, return_counts=True), strict=True):
            self.published[table.names[int(k)]] += int(n)

    def _diag(self) -> DiagReport:
        c = self.feed.counters
        rejected = {k: v for k, v in c.items() if ("dropped" in k or "rejected" in k or "bad" in k) and v}
        values: dict[str, object] = {"pending": self.feed.pending + self._inbox_count,
                                     "faults": self.faults.count}
        values.update({f"published {t}": n for t, n in self.published.items()})
        values.update({f"lost {t}": n for t, n in self.lost.items()})
        values.update({k: int(v) if float(v).is_integer() else v for k, v in c.items()})
        level = Diagnostics.WARN if (rejected or self.faults.count) else Diagnostics.OK
        lost = sum(self.lost.values())
        if lost:
            level = Diagnostics.ERROR
        msg = ", ".join(f"{n} {t}" for t, n in self.published.items())
        if rejected:
            msg += ", rejected: " + ", ".join(f"{k}={int(v)}" for k, v in sorted(rejected.items()))
        if self.faults.count:
            msg += f", faults={self.faults.count} (last: {self.faults.last})"
        if lost:
            msg += f", LOST {lost} input messages (DDS message-lost events)"
        if any(isinstance(v, float) and not math.isfinite(v) for v in c.values()):
            level = Diagnostics.ERROR
        return DiagReport(level, msg, values)

    def close(self, *, interrupted: bool = False) -> None:
        if not self.flushed:
            try:
                self._flush()
            except Exception as exc:  # shutting down: count it, do not crash
                self.faults.record("flush", exc)
        if not self.ack.finished:
            # stopped by a signal: the finished ack with the published totals, so a recorder
            # that drains (nodes/recorder.py stop_requested) knows what to wait for
            self.ack.mark_finished()
        self.get_logger().info(f"{WORK_CPU_LOG_PREFIX}{self.work_cpu_s:.3f} s")
        self.get_logger().info(f"{LOST_LOG_PREFIX}{sum(self.lost.values())}")
        self.get_logger().info(
            f"{self.spec.name} done: " + ", ".join(f"{n} on {t}" for t, n in self.published.items()))


def run_estimator(name: str, args: Sequence[str] | None = None) -> int:
    """Run the node of registered estimator ``name`` (exit code; 2 and one line on bad start)."""
    try:
        spec = load_estimator(name)
    except SampexAttError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr, flush=True)
        return 2
    return run_node(lambda: EstimatorNode(spec), prog=name, args=args,
                    help_text=lambda: usage(name, f"The {name} node: {spec.description}.",
                                            (spec.config, EstimatorNodeConfig),
                                            estimator_node_defaults(name)))


def program_main() -> int:
    """The console script of every registered estimator: the program's own name
    (``acs_triad``, ``rtsf``, ...; setup.py installs one script per registry entry, and
    ``ros2 run`` and launch start it by that name) is the estimator it runs."""
    return run_estimator(Path(sys.argv[0]).name)


def main(args: Sequence[str] | None = None) -> int:
    """``estimator NAME [--ros-args ...]``: the node of estimator NAME."""
    argv = list(sys.argv if args is None else args)
    if len(argv) < 2 or argv[1].startswith("-"):
        print("usage: estimator NAME [--ros-args ...]  (NAME: a registered estimator)", file=sys.stderr)
        return 2
    name = argv.pop(1)
    return run_estimator(name, argv)


if __name__ == "__main__":
    raise SystemExit(main())
