"""Both sides of the player's flow control over /replay/ack (the protocol is below).

* :class:`AckReporter` is the consumer side: any node taking part sends cumulative
  per-topic counts, its subscription depth and, at the end, ``finished``.
* :class:`FlowLedger` is the player side, free of ROS: it keeps what each consumer
  acknowledged, which consumers are flow-controlled, the per-topic credit
  (``acked + window``), and when an acknowledged count last increased (the stall clock).

Flow-control protocol (``/replay/ack``, sampex_att_msgs/ReplayAck)
------------------------------------------------------------------
1. A consumer (recorder, acs_triad, ...) subscribes to its input topics with
   RELIABLE, KEEP_LAST ``depth`` > ``window`` (:func:`~sampex_att_ros.nodes.qos.data_qos`),
   then sends ReplayAck{consumer, topics (the topics it subscribes to), counts
   (cumulative messages handled per topic), finished=false, depth}: first as a hello,
   then every few hundred messages and at least every 0.5 s. Counts are cumulative, so
   a lost ack is repaired by the next one. A consumer that publishes (an estimator)
   also sends the topics it publishes and its cumulative published counts.
2. Flow-controlled consumers: those named in ``wait_for`` (at any rate) and, at rate 0,
   every consumer that has said hello. The player waits (``startup_timeout_s``) until
   every consumer named in ``wait_for`` has said hello and, for every topic a
   flow-controlled consumer lists, the player's publisher has matched as many
   subscriptions as such consumers list it (``min_subscribers`` adds a plain
   subscription-count wait for consumers that do not ack). It refuses to start (exit 2)
   when a flow-controlled consumer's depth is not above ``window``.
3. While playing, for every flow-controlled consumer c and topic t it lists, the player
   keeps ``published[t] - acked[c][t] <= window``; it blocks when the window is full.
   The subscription queue of c thus never holds more than ``window`` messages, and
   nothing is dropped under KEEP_LAST. A consumer that says hello only after playing
   began is flow-controlled from then on (it has missed the start, which it reports).
   When the player waits and no acknowledged count has increased for
   ``stall_timeout_s`` (heartbeats do not count), the replay ends with exit code 1.
4. After the last message the player waits until every flow-controlled consumer has
   acknowledged everything, publishes ReplayStatus FINISHED with the totals, and
   waits (``finish_timeout_s``) for each one's ack with finished=true (the consumer
   has flushed its output; an estimator's finished ack carries its published totals),
   then exits.
5. The recorder also listens to /replay/ack: it closes the bag only once the player's
   totals have arrived and, for every producer of a topic it records, that producer's
   finished ack has come and the recorded count equals the published total.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from rclpy.node import Node
from sampex_att_msgs.msg import ReplayAck, ReplayStatus

from .qos import ack_qos, latched_qos, wall_timer

__all__ = ["ACK_TOPIC", "STATUS_TOPIC", "AckReporter", "ConsumerState", "FlowLedger"]

#: Relative names: a namespace moves the replay protocol with the graph.
STATUS_TOPIC = "replay/status"
ACK_TOPIC = "replay/ack"


class AckReporter:
    """Consumer side of the player's flow control (see :mod:`sampex_att_ros.nodes.player`).

    Sends ReplayAck (consumer name, subscribed topics, cumulative received counts, the
    KEEP_LAST ``depth`` of its subscriptions) on /replay/ack every ``every`` messages and
    every ``period_s`` when counts changed, plus a heartbeat every 0.5 s so a player
    started later sees the consumer. ``depth=None`` reports the node's ``qos_depth``
    parameter when it has one (else 0 = not told). Listens to /replay/status; once it
    says FINISHED and every counted message of this consumer's topics has arrived,
    ``on_finished()`` runs (if given) and the ack carries ``finished=True`` (with
    ``on_finished`` given, the consumer calls :meth:`mark_finished` itself when its work
    is done).

    ``announce=False`` holds acks back until :meth:`announce` (a consumer that is still
    creating its subscriptions must not let the player start).  ``on_aborted()`` runs once
    when /replay/status says ABORTED (the player was stopped before the end).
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
        depth: int | None = None,
        published: dict[str, int] | None = None,
        on_aborted: Callable[[], None] | None = None,
    ) -> None:
        self._node = node
        self.consumer = consumer
        self.counts: dict[str, int] = {t: 0 for t in topics}
        self.every = max(1, int(every))
        if depth is None:
            depth = int(node.get_parameter("qos_depth").value) if node.has_parameter("qos_depth") else 0
        self.depth = max(0, int(depth))
        self._since = 0
        self._dirty = True
        self._last_sent = 0.0
        self.announced = announce
        self.finished = False
        self.complete_seen = False
        self.status: ReplayStatus | None = None
        self._on_finished = on_finished
        self._on_aborted = on_aborted
        self.aborted_seen = False
        #: live counts of what this consumer publishes (topic -> messages), sent in every ack
        self.published = published if published is not None else {}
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
            if self.finished_seen():
                self._check_complete()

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

    def shortfall(self) -> dict[str, tuple[int, int]]:
        """Topics where fewer messages arrived than the player published: ``{topic: (got, published)}``."""
        got = self.counts
        return {t: (got.get(t, 0), c) for t, c in self.expected().items() if got.get(t, 0) < c}

    def finished_seen(self) -> bool:
        """True once /replay/status said FINISHED."""
        return self.status is not None and self.status.state == ReplayStatus.FINISHED

    def is_complete(self) -> bool:
        """True once announced (subscribed), FINISHED was seen and every published message of our
        topics arrived."""
        return self.announced and self.finished_seen() and not self.shortfall()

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
        msg.depth = self.depth
        out_topics = sorted(self.published)
        msg.published_topics = out_topics
        msg.published_counts = [int(self.published[t]) for t in out_topics]
        self._pub.publish(msg)
        self._last_sent = time.monotonic()

    def _tick(self) -> None:
        if self.announced and (self._dirty or time.monotonic() - self._last_sent > 0.5):
            self.send()

    def _on_status(self, msg: ReplayStatus) -> None:
        self.status = msg
        if msg.state == ReplayStatus.FINISHED:
            self._check_complete()
        elif msg.state == ReplayStatus.ABORTED and not self.aborted_seen:
            self.aborted_seen = True
            if self._on_aborted is not None:
                self._on_aborted()

    def _check_complete(self) -> None:
        if self.complete_seen or not self.is_complete():
            return
        self.complete_seen = True
        self.send()
        if self._on_finished is not None:
            self._on_finished()
        else:
            self.mark_finished()


@dataclass
class ConsumerState:
    """What the player knows of one consumer.

    ``baseline[t]`` is what a consumer that said hello only after playing began missed
    of topic t (published minus its count at hello); its acks count from there.
    """

    topics: set[str] = field(default_factory=set)
    acked: dict[str, int] = field(default_factory=dict)
    baseline: dict[str, int] = field(default_factory=dict)
    depth: int = 0
    finished: bool = False
    late: bool = False
    last_progress: float = 0.0
    last_seen: float = 0.0

    def done(self, topic: str) -> int:
        """Messages of ``topic`` accounted for: acknowledged plus missed before hello."""
        return self.acked.get(topic, 0) + self.baseline.get(topic, 0)


class FlowLedger:
    """Player-side accounting of the flow control (not thread-safe: the player holds its lock).

    Flow-controlled consumers are those named in ``wait_for`` and, while ``all_consumers``
    is true (the player sets it at rate 0), every consumer that has said hello. For each
    such consumer c and topic t it lists, ``published[t] - done_c(t) <= window``.
    """

    def __init__(self, topics: Sequence[str], *, window: int, wait_for: Sequence[str]) -> None:
        self.window = int(window)
        self.wait_for = list(dict.fromkeys(wait_for))
        self.published: dict[str, int] = dict.fromkeys(topics, 0)
        self.consumers: dict[str, ConsumerState] = {}
        self.all_consumers = False
        self.playing = False
        self.last_progress = time.monotonic()
        self.credit: dict[str, int] = {}

    # -- acks -------------------------------------------------------------------------------
    def on_ack(
        self,
        consumer: str,
        topics: Sequence[str],
        counts: Sequence[int],
        *,
        finished: bool = False,
        depth: int = 0,
        now: float | None = None,
    ) -> bool:
        """Record one ack; True when it is the consumer's first (its hello)."""
        now = time.monotonic() if now is None else now
        st = self.consumers.get(consumer)
        first = st is None
        if st is None:
            st = self.consumers[consumer] = ConsumerState(late=self.playing, last_progress=now)
            self.last_progress = now
        st.topics = {t for t in topics if t in self.published}
        st.depth = int(depth)
        st.last_seen = now
        for t, c in zip(topics, counts, strict=False):
            if t not in self.published:
                continue
            c = int(c)
            if first and st.late:
                st.baseline[t] = max(0, self.published[t] - c)
            prev = st.acked.get(t)
            if prev is None or c > prev:
                if c > (prev or 0):  # an acknowledged count increased: progress
                    st.last_progress = now
                    self.last_progress = now
                st.acked[t] = c
        if finished:
            st.finished = True
        self.recompute()
        return first

    # -- who is controlled ------------------------------------------------------------------
    def controlled(self) -> list[str]:
        """Consumers the player flow-controls against (that have said hello)."""
        names = [c for c in self.wait_for if c in self.consumers]
        if self.all_consumers:
            names += [c for c in self.consumers if c not in names]
        return names

    def missing(self) -> list[str]:
        """Consumers of ``wait_for`` not seen yet."""
        return [c for c in self.wait_for if c not in self.consumers]

    def too_shallow(self) -> list[tuple[str, int]]:
        """Controlled consumers whose subscription depth (when told) is not above the window."""
        return [
            (c, self.consumers[c].depth)
            for c in self.controlled()
            if 0 < self.consumers[c].depth <= self.window
        ]

    def listing(self) -> dict[str, int]:
        """Per topic: how many controlled consumers list it (their subscriptions to match)."""
        out: dict[str, int] = {}
        for c in self.controlled():
            for t in self.consumers[c].topics:
                out[t] = out.get(t, 0) + 1
        return out

    # -- credit -----------------------------------------------------------------------------
    def recompute(self) -> None:
        credit: dict[str, int] = {}
        for c in self.controlled():
            st = self.consumers[c]
            for t in st.topics:
                lim = st.done(t) + self.window
                credit[t] = min(credit.get(t, lim), lim)
        self.credit = credit

    def may_publish(self, topic: str) -> bool:
        lim = self.credit.get(topic)
        return lim is None or self.published[topic] < lim

    def behind(self) -> dict[str, dict[str, int]]:
        """Controlled consumers with unacknowledged messages: ``{consumer: {topic: outstanding}}``."""
        out: dict[str, dict[str, int]] = {}
        for c in self.controlled():
            st = self.consumers[c]
            pub = self.published
            lag = {t: pub[t] - st.done(t) for t in sorted(st.topics) if pub[t] > st.done(t)}
            if lag:
                out[c] = lag
        return out

    def all_acked(self) -> bool:
        return not self.behind()

    def departed(self, now: float, timeout_s: float) -> list[str]:
        """Flow-controlled consumers not finished and silent for more than ``timeout_s``
        (consumers heartbeat every 0.5 s): they have left the graph."""
        return [c for c in self.controlled()
                if not self.consumers[c].finished and now - self.consumers[c].last_seen > timeout_s]

    def unfinished(self) -> list[str]:
        """Controlled consumers that have not reported finished."""
        return [c for c in self.controlled() if not self.consumers[c].finished]

    def acknowledged_by(self) -> list[str]:
        """Controlled consumers that acknowledged at least one message."""
        return [c for c in self.controlled() if any(self.consumers[c].acked.values())]
