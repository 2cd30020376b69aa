"""The ``player`` node: replays a bag onto its recorded topics, without loss at any speed.

``python -m sampex_att_ros.nodes.player --ros-args -p bag:=PATH [-p rate:=0] ...``

Each message is published on its recorded topic with its recorded type, as the raw
CDR bytes of the bag (no Python message objects in the loop). ``/clock``
(rosgraph_msgs/Clock) follows bag time; ``/replay/status`` (sampex_att_msgs/ReplayStatus,
RELIABLE + TRANSIENT_LOCAL so late joiners get the last one) is sent at 1 Hz and at
the end with state FINISHED and the per-topic totals; then the node exits with code 0
(``exit_on_finish``).

Flow-control protocol (``/replay/ack``, sampex_att_msgs/ReplayAck)
------------------------------------------------------------------
1. A consumer (recorder, acs_triad, ...) subscribes to its input topics with
   RELIABLE, KEEP_LAST depth > ``window`` (:func:`~sampex_att_ros.nodes.common.data_qos`),
   then sends ReplayAck{consumer, topics (the topics it subscribes to), counts
   (cumulative messages handled per topic), finished=false}: first as a hello, then
   every few hundred messages and at least every 0.5 s. Counts are cumulative, so a
   lost ack is repaired by the next one.
2. The player waits (``startup_timeout_s``) until every consumer named in ``wait_for``
   has said hello and, for every topic such a consumer lists, the player's publisher
   has matched as many subscriptions as consumers listing it (``min_subscribers``
   adds a plain subscription-count wait for consumers that do not ack).
3. While playing, for every waited consumer c and topic t it lists, the player keeps
   ``published[t] - acked[c][t] <= window``; it blocks when the window is full.
   The subscription queue of c thus never holds more than ``window`` messages, and
   nothing is dropped under KEEP_LAST. A consumer silent for ``stall_timeout_s``
   while the window is full ends the replay with exit code 1.
4. After the last message the player waits until every waited consumer has
   acknowledged everything, publishes ReplayStatus FINISHED with the totals, and
   waits (``finish_timeout_s``) for each waited consumer's ack with finished=true
   (the consumer has flushed its output), then exits.
:class:`~sampex_att_ros.nodes.common.AckReporter` implements the consumer side.
"""

from __future__ import annotations

import struct
import threading
import time
from collections.abc import Sequence
from typing import Any

from rosgraph_msgs.msg import Clock
from sampex_att_msgs.msg import ReplayAck, ReplayStatus

from ..io.bags import BagReader
from ..io.errors import BagError
from ..io.sources import MdfSource, open_replay_source
from .common import (
    ACK_TOPIC,
    STATUS_TOPIC,
    Diagnostics,
    DiagReport,
    NodeStartError,
    ParameterError,
    ParamSpec,
    ProjectNode,
    ack_qos,
    at_least,
    data_qos,
    latched_qos,
    message_class,
    non_empty,
    run_node,
    topic_list,
    wall_timer,
)

__all__ = ["SPECS", "PlayerNode", "clock_cdr", "main"]

SPECS: tuple[ParamSpec, ...] = (
    ParamSpec(
        "bag",
        "",
        "what to replay: a rosbag2 directory, a .mcap/.db3 file, or a directory of MDF set tables",
        check=non_empty,
        read_only=True,
    ),
    ParamSpec(
        "rate",
        1.0,
        "speed over bag time: 1.0 = real time, 0 = as fast as flow control allows",
        check=at_least(0.0),
    ),
    ParamSpec(
        "start_offset_s",
        0.0,
        "bag time skipped after the first message, s",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec(
        "duration_s",
        0.0,
        "bag time replayed from the start point, s (0 = to the end)",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec(
        "topics", [], "topics to replay (empty = every topic of the bag)", check=topic_list, read_only=True
    ),
    ParamSpec("exclude_topics", [], "topics not to replay", check=topic_list, read_only=True),
    ParamSpec(
        "qos_depth",
        10000,
        "KEEP_LAST depth of the RELIABLE data publishers (must exceed window)",
        check=at_least(1),
        read_only=True,
    ),
    ParamSpec(
        "wait_for",
        [],
        "consumer names (ReplayAck.consumer) to wait for and to flow-control against",
        read_only=True,
    ),
    ParamSpec(
        "window",
        2000,
        "per topic and waited consumer: most messages published and not yet acknowledged",
        check=at_least(1),
        read_only=True,
    ),
    ParamSpec(
        "min_subscribers",
        0,
        "before starting, wait until every data publisher has this many subscriptions",
        check=at_least(0),
        read_only=True,
    ),
    ParamSpec(
        "startup_timeout_s",
        30.0,
        "give up (exit 1, nothing published) when waited consumers or "
        "subscribers are missing after this long; 0 = wait forever",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec(
        "stall_timeout_s",
        30.0,
        "give up (exit 1) when the window stays full this long with no ack; 0 = never",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec(
        "finish_timeout_s",
        10.0,
        "after FINISHED, wait this long at most for waited consumers to report finished",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec(
        "linger_s",
        1.0,
        "after FINISHED, keep the latched status up this long when no consumer is waited for",
        check=at_least(0.0),
        read_only=True,
    ),
    ParamSpec("publish_clock", True, "publish /clock (rosgraph_msgs/Clock) with bag time", read_only=True),
    ParamSpec("exit_on_finish", True, "end the node (exit code 0) after FINISHED"),
)

_CDR_LE = b"\x00\x01\x00\x00"


def clock_cdr(t_ns: int) -> bytes:
    """CDR (little endian) of rosgraph_msgs/Clock at ``t_ns`` ns since 1970."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return _CDR_LE + struct.pack("<iI", sec, nsec)


class _StopRequestError(Exception):
    """The node was asked to stop while the worker waited."""


class PlayerNode(ProjectNode):
    """Reads the bag and publishes it (worker thread); acks and timers run in the executor."""

    def __init__(self) -> None:
        super().__init__("player", SPECS)
        p = self.params
        if p["window"] >= p["qos_depth"]:
            raise ParameterError(
                f"parameter window: must be < qos_depth ({p['qos_depth']}) so no message is overwritten "
                f"(got {p['window']})"
            )
        self._bag: BagReader | MdfSource | None = None
        self._bag = open_replay_source(p["bag"])
        try:
            self._setup()
        except BaseException:
            self._bag.close()
            self._bag = None
            raise

    # -- start-up ---------------------------------------------------------------------------
    def _setup(self) -> None:
        assert self._bag is not None
        p, bag = self.params, self._bag
        available = bag.topics
        unknown = [t for t in p["topics"] if t not in available]
        if unknown:
            raise NodeStartError(
                f"parameter topics: bag {bag.path} has no topic {', '.join(unknown)} "
                f"(has {', '.join(available) or 'none'})"
            )
        selected = [t for t in (p["topics"] or list(available)) if t not in set(p["exclude_topics"])]
        if p["publish_clock"] and "/clock" in selected:
            self.get_logger().info("the bag's /clock is not replayed: the player publishes /clock itself")
            selected.remove("/clock")
        classes: dict[str, Any] = {}
        for t in selected:
            try:
                classes[t] = message_class(available[t].msgtype)
            except NodeStartError as exc:
                raise NodeStartError(f"bag {bag.path}: topic {t}: {exc}") from None
        self.topics = sorted(selected)
        self._msgtypes = {t: available[t].msgtype for t in self.topics}
        self._start_ns = bag.start_ns + round(p["start_offset_s"] * 1e9)
        self._stop_ns: int | None = None
        if p["duration_s"] > 0:
            self._stop_ns = self._start_ns + round(p["duration_s"] * 1e9)
        # One pass over the range: proves the bag readable to its end (truncation is found
        # before anything is published) and gives the expected totals.
        self.expected: dict[str, int] = dict.fromkeys(self.topics, 0)
        if self.topics:
            for m in bag.messages(self.topics, start_ns=self._start_ns, stop_ns=self._stop_ns):
                self.expected[m.topic] += 1

        depth = p["qos_depth"]
        self._pubs = {t: self.create_publisher(classes[t], t, data_qos(depth)) for t in self.topics}
        self._clock_pub = (
            self.create_publisher(Clock, "/clock", data_qos(100)) if p["publish_clock"] else None
        )
        self._status_pub = self.create_publisher(ReplayStatus, STATUS_TOPIC, latched_qos())
        self.create_subscription(ReplayAck, ACK_TOPIC, self.faults.guard(self._on_ack, "ack"), ack_qos())

        self.published: dict[str, int] = dict.fromkeys(self.topics, 0)
        self._wait_for: list[str] = list(dict.fromkeys(p["wait_for"]))
        self._acked: dict[str, dict[str, int]] = {}
        self._consumer_topics: dict[str, set[str]] = {}
        self._consumer_finished: set[str] = set()
        self._credit: dict[str, int] = {}
        self._cv = threading.Condition()
        self._last_ack = time.monotonic()
        self._stop_event = threading.Event()
        self._worker: threading.Thread | None = None
        self.state = "waiting"
        self._last_t_ns = self._start_ns
        self.window_waits = 0
        self._t_created = time.monotonic()
        self._t_play: float | None = None
        self._t_end: float | None = None
        self._rate_mark = (time.monotonic(), 0)
        self._rate = 0.0
        self._last_wait_log = 0.0

        wall_timer(self, 0.1, self.faults.guard(self._check_ready, "start"))
        wall_timer(self, 1.0, self.faults.guard(self._publish_status, "status"))
        self.diagnostics = Diagnostics(self, self._diag)
        self._publish_status()
        self.get_logger().info(
            f"bag {bag.path}: {sum(self.expected.values())} messages on {len(self.topics)} topics; "
            f"waiting for {', '.join(self._wait_for) or 'no consumer'}"
        )

    # -- acks and credit --------------------------------------------------------------------
    def _on_ack(self, msg: ReplayAck) -> None:
        name = msg.consumer
        with self._cv:
            acked = self._acked.setdefault(name, {})
            for t, c in zip(msg.topics, msg.counts, strict=False):
                if int(c) > acked.get(t, -1):
                    acked[t] = int(c)
            self._consumer_topics[name] = set(msg.topics)
            if msg.finished:
                self._consumer_finished.add(name)
            self._last_ack = time.monotonic()
            self._recompute_credit()
            self._cv.notify_all()

    def _recompute_credit(self) -> None:
        window = self.params["window"]
        credit: dict[str, int] = {}
        for c in self._wait_for:
            acked = self._acked.get(c)
            if acked is None:
                continue
            for t in self._consumer_topics.get(c, ()):
                if t in self._pubs:
                    lim = acked.get(t, 0) + window
                    credit[t] = min(credit.get(t, lim), lim)
        self._credit = credit

    def _all_acked(self) -> bool:
        for c in self._wait_for:
            acked = self._acked.get(c, {})
            for t in self._consumer_topics.get(c, ()):
                if t in self.published and acked.get(t, 0) < self.published[t]:
                    return False
        return True

    # -- start ------------------------------------------------------------------------------
    def _check_ready(self) -> None:
        if self.state != "waiting":
            return
        missing = [c for c in self._wait_for if c not in self._acked]
        unmatched: list[str] = []
        with self._cv:
            listing: dict[str, int] = {}
            for c in self._wait_for:
                for t in self._consumer_topics.get(c, ()):
                    if t in self._pubs:
                        listing[t] = listing.get(t, 0) + 1
        for t, pub in self._pubs.items():
            need = max(listing.get(t, 0), self.params["min_subscribers"])
            if pub.get_subscription_count() < need:
                unmatched.append(t)
        if not missing and not unmatched:
            self.state = "playing"
            self._t_play = time.monotonic()
            self._worker = threading.Thread(target=self._run, name="player", daemon=True)
            self._worker.start()
            return
        waited = time.monotonic() - self._t_created
        timeout = self.params["startup_timeout_s"]
        what = "; ".join(
            x
            for x in (
                f"consumers not seen: {', '.join(missing)}" if missing else "",
                f"topics without their subscribers: {', '.join(unmatched)}" if unmatched else "",
            )
            if x
        )
        if timeout > 0 and waited > timeout:
            self.get_logger().error(f"startup_timeout_s ({timeout} s) passed; {what}; nothing published")
            self.state = "failed"
            self.finish(1)
        elif time.monotonic() - self._last_wait_log > 5.0:
            self._last_wait_log = time.monotonic()
            self.get_logger().info(f"waiting to start: {what}")

    # -- worker -----------------------------------------------------------------------------
    def _run(self) -> None:
        try:
            self._play()
            self._end()
        except _StopRequestError:
            pass
        except BagError as exc:
            self.get_logger().error(str(exc))
            self.finish(1)
        except Exception as exc:  # the worker must not die silently
            self.faults.record("player", exc)
            self.finish(1)

    def _wait(self, ready: Any, what: str) -> None:
        """Block until ``ready()`` (under the lock); stall timeout and stop request end it."""
        stall = self.params["stall_timeout_s"]
        with self._cv:
            while not ready():
                if self._stop_event.is_set():
                    raise _StopRequestError
                if stall > 0 and time.monotonic() - self._last_ack > stall:
                    raise BagError(
                        f"no acknowledgement from {', '.join(self._wait_for)} for {stall} s while {what} "
                        f"(stall_timeout_s); replay abandoned"
                    )
                self._cv.wait(0.1)

    def _play(self) -> None:
        assert self._bag is not None
        pubs, published, clock_pub = self._pubs, self.published, self._clock_pub
        wall0: float | None = None
        bag0 = 0
        cur_rate = None
        last_clock = -1
        stop = self._stop_event
        for m in self._bag.messages(self.topics, start_ns=self._start_ns, stop_ns=self._stop_ns):
            if stop.is_set():
                raise _StopRequestError
            topic = m.topic
            rate = self.params["rate"]
            if rate > 0:
                if rate != cur_rate or wall0 is None:
                    wall0, bag0, cur_rate = time.monotonic(), m.t_ns, rate
                delay = wall0 + (m.t_ns - bag0) / 1e9 / rate - time.monotonic()
                if delay > 0 and stop.wait(delay):
                    raise _StopRequestError
            else:
                cur_rate = rate
            lim = self._credit.get(topic)
            if lim is not None and published[topic] >= lim:
                self.window_waits += 1
                self._wait(
                    lambda t=topic: published[t] < self._credit.get(t, published[t] + 1),
                    f"topic {topic} has a full window",
                )
            if clock_pub is not None and m.t_ns != last_clock:
                clock_pub.publish(clock_cdr(m.t_ns))
                last_clock = m.t_ns
            pubs[topic].publish(m.data)
            published[topic] += 1
            self._last_t_ns = m.t_ns

    def _end(self) -> None:
        self._wait(self._all_acked, "waiting for the last acknowledgements")
        self.state = "finished"
        self._t_end = time.monotonic()
        self._publish_status()
        total = sum(self.published.values())
        dt = self._t_end - (self._t_play or self._t_end)
        speed = f" ({total / dt:.0f} msg/s)" if dt > 0 else ""
        self.get_logger().info(f"FINISHED: {total} messages published and acknowledged in {dt:.3f} s{speed}")
        if self._wait_for:
            deadline = time.monotonic() + self.params["finish_timeout_s"]
            with self._cv:
                while not set(self._wait_for) <= self._consumer_finished:
                    if self._stop_event.is_set():
                        raise _StopRequestError
                    if time.monotonic() > deadline:
                        left = sorted(set(self._wait_for) - self._consumer_finished)
                        self.get_logger().warning(
                            f"consumers not finished after finish_timeout_s: {', '.join(left)}"
                        )
                        break
                    self._cv.wait(0.1)
        elif self._stop_event.wait(self.params["linger_s"]):
            raise _StopRequestError
        if self.params["exit_on_finish"]:
            self.finish(0)

    # -- status and diagnostics -------------------------------------------------------------
    def _publish_status(self) -> None:
        msg = ReplayStatus()
        t = self._last_t_ns
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(t), 1_000_000_000)
        msg.state = ReplayStatus.FINISHED if self.state == "finished" else ReplayStatus.PLAYING
        msg.topics = list(self.topics)
        msg.counts = [int(self.published[t]) for t in self.topics]
        self._status_pub.publish(msg)

    def _diag(self) -> DiagReport:
        now = time.monotonic()
        total = sum(self.published.values())
        t0, n0 = self._rate_mark
        if now > t0:
            self._rate = (total - n0) / (now - t0)
        self._rate_mark = (now, total)
        level = Diagnostics.ERROR if self.state == "failed" or self.faults.count else Diagnostics.OK
        values: dict[str, object] = {
            "state": self.state,
            "published": total,
            "expected": sum(self.expected.values()),
            "rate_msgs_per_s": round(self._rate, 1),
            "window_waits": self.window_waits,
            "faults": self.faults.count,
        }
        values.update({f"published {t}": c for t, c in self.published.items()})
        return DiagReport(level, self.faults.last or self.state, values)

    def close(self, *, interrupted: bool = False) -> None:
        if hasattr(self, "_stop_event"):
            self._stop_event.set()
            with self._cv:
                self._cv.notify_all()
            if self._worker is not None:
                self._worker.join(timeout=5.0)
        if self._bag is not None:
            self._bag.close()
            self._bag = None


def main(args: Sequence[str] | None = None) -> int:
    return run_node(PlayerNode, prog="player", args=args)


if __name__ == "__main__":
    raise SystemExit(main())
