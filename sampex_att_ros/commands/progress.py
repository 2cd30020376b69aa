"""The progress display of ``sampex-att replay``: simulated time, message rate, backlogs.

:class:`ReplayProgress` is the accounting, free of ROS; :class:`ProgressMonitor` the thin
ROS side, a listener that reads the replay and never steers it.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = ["PROGRESS_CHOICES", "ProgressMonitor", "ReplayProgress", "progress_wanted"]

#: ``--progress`` values: on a terminal only, always, never.
PROGRESS_CHOICES = ("auto", "on", "off")


def progress_wanted(choice: str, stream: Any = None) -> bool:
    """Whether to show the display for ``--progress choice`` (one of :data:`PROGRESS_CHOICES`;
    ``auto``: stderr is a terminal)."""
    if choice == "auto":
        s = sys.stderr if stream is None else stream
        return bool(getattr(s, "isatty", lambda: False)())
    return choice == "on"


@dataclass
class ReplayProgress:
    """Replay accounting from the player's /replay/status (bag time of the last message
    published, per-topic counts) and every consumer's /replay/ack (per-topic counts handled):
    the simulated time replayed, the message rate and, per node, its backlog = messages
    published on the topics it subscribes to and not yet acknowledged by it.

    ``start_ns``/``end_ns``: bag time of the source's first and last message (ns since
    1970).  Wall times are seconds of any monotonic clock.
    """

    start_ns: int
    end_ns: int
    published: dict[str, int] = field(default_factory=dict)
    acked: dict[str, dict[str, int]] = field(default_factory=dict)
    stamp_ns: int | None = None
    _rate_ref: tuple[float, int] | None = None
    msgs_per_s: float = 0.0

    @property
    def span_s(self) -> float:
        """Bag time the whole source spans, s."""
        return max(0.0, (self.end_ns - self.start_ns) * 1e-9)

    @property
    def replayed_s(self) -> float:
        """Bag time replayed so far (last message published minus the first of the source), s."""
        if self.stamp_ns is None:
            return 0.0
        return min(self.span_s, max(0.0, (self.stamp_ns - self.start_ns) * 1e-9))

    def on_status(self, stamp_ns: int, counts: Mapping[str, int], wall_s: float) -> None:
        """A /replay/status: the bag time reached and the per-topic counts published."""
        self.published = dict(counts)
        if stamp_ns > 0:
            self.stamp_ns = stamp_ns
        total = sum(self.published.values())
        if self._rate_ref is None:
            self._rate_ref = (wall_s, total)
        else:
            t0, n0 = self._rate_ref
            if wall_s - t0 >= 1.0:  # a rate over at least a second of wall time
                self.msgs_per_s = (total - n0) / (wall_s - t0)
                self._rate_ref = (wall_s, total)

    def on_ack(self, consumer: str, counts: Mapping[str, int]) -> None:
        """A /replay/ack: what ``consumer`` has handled per topic (cumulative)."""
        self.acked[consumer] = dict(counts)

    def backlog(self) -> dict[str, int]:
        """Per consumer: messages published on its topics and not yet acknowledged by it."""
        return {c: sum(max(0, self.published.get(t, 0) - n) for t, n in counts.items())
                for c, counts in sorted(self.acked.items())}

    def describe(self) -> str:
        """One line: message rate and each node's backlog."""
        backlog = ", ".join(f"{c} {n}" for c, n in self.backlog().items())
        return f"{self.msgs_per_s:,.0f} msg/s" + (f"; backlog {backlog}" if backlog else "")


class ProgressMonitor:
    """Listens to the graph's replay protocol in a thread and draws a tqdm bar on stderr: its own
    rclpy context on the graph's domain and namespace, and it never acks (the player's flow
    control does not see it).

    ``env``: the graph's environment (ROS_DOMAIN_ID, discovery range, RMW), applied to
    this process before rclpy starts; ``namespace``: the graph's namespace ("" = none).
    """

    def __init__(self, progress: ReplayProgress, *, env: Mapping[str, str], namespace: str = "",
                 period_s: float = 0.5) -> None:
        self.progress = progress
        self._env = env
        self._namespace = namespace
        self._period_s = period_s
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def __enter__(self) -> ProgressMonitor:
        for key in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION", "ROS_LOCALHOST_ONLY"):
            if key in self._env:
                os.environ[key] = self._env[key]
        self._thread = threading.Thread(target=self._run, name="replay-progress", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)

    def _run(self) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from sampex_att_msgs.msg import ReplayAck, ReplayStatus
        from tqdm import tqdm  # type: ignore[import-untyped]

        from ..nodes.flow import ACK_TOPIC, STATUS_TOPIC
        from ..nodes.qos import ack_qos, latched_qos

        ctx = Context()
        rclpy.init(context=ctx, domain_id=int(self._env.get("ROS_DOMAIN_ID", "0")))
        node = rclpy.create_node("replay_progress", namespace="/" + self._namespace if self._namespace
                                 else "", context=ctx, start_parameter_services=False)
        p = self.progress

        # the callbacks run in this thread (the executor below), as the drawing does: no lock
        def counts(msg: Any) -> dict[str, int]:
            return dict(zip(msg.topics, (int(c) for c in msg.counts), strict=False))

        def on_status(msg: Any) -> None:
            stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            p.on_status(stamp_ns, counts(msg), time.monotonic())

        def on_ack(msg: Any) -> None:
            p.on_ack(str(msg.consumer), counts(msg))

        node.create_subscription(ReplayStatus, STATUS_TOPIC, on_status, latched_qos())
        node.create_subscription(ReplayAck, ACK_TOPIC, on_ack, ack_qos())
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        bar = tqdm(total=round(p.span_s), unit="s", desc="replay (bag time)", file=sys.stderr,
                   dynamic_ncols=True, leave=True)

        def draw() -> None:
            bar.n = round(p.replayed_s)
            bar.set_postfix_str(p.describe(), refresh=False)
            bar.refresh()

        next_draw = 0.0
        try:
            while not self._stop.is_set():
                executor.spin_once(timeout_sec=0.1)
                now = time.monotonic()
                if now >= next_draw:
                    next_draw = now + self._period_s
                    draw()
            # what arrived while the graph ended (the last acks, the FINISHED status)
            deadline = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
        finally:
            draw()
            bar.close()
            executor.shutdown(timeout_sec=1.0)
            node.destroy_node()  # type: ignore[no-untyped-call]
            rclpy.shutdown(context=ctx)

