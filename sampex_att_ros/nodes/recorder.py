"""The ``recorder`` node: writes topics of the graph to a new bag, as raw CDR bytes.

``python -m sampex_att_ros.nodes.recorder --ros-args -p output:=BAG [-p storage:=sqlite3]``

* ``topics`` empty: every topic found in the graph whose type the project type store
  knows (less ``exclude_topics``), and at least every topic the player lists in
  /replay/status; otherwise exactly the topics listed (a listed topic whose type has no
  definition is a start error: exit 2, no bag left).
* Subscriptions are RELIABLE, KEEP_LAST ``qos_depth``, ``raw=True``: the bytes go to
  the bag unchanged, with the recorded type's definition. Bag time (``bag_time``,
  :mod:`.bag_time`): ``receipt`` (default) = node clock at arrival (bag time of the
  replay with ``use_sim_time:=true``; messages that arrive before the first /clock get
  the first clock value); ``header`` = the leading header stamp where the type has one
  (``sampex-att replay`` uses it: telemetry stamps are sample times). Per-topic order
  is always kept; restamped messages are counted in the diagnostics.
* Takes part in the player's flow control as consumer ``consumer_name``
  (:class:`~sampex_att_ros.nodes.flow.AckReporter`, reporting ``qos_depth``); it says
  hello only once it subscribes to every topic the player publishes (and, with
  ``topics`` given, to every listed topic, or after ``ready_timeout_s``).
* Stops when /replay/status is FINISHED, every message the player counted has arrived
  and, for every producer of a recorded topic (an estimator: a consumer whose acks on
  /replay/ack list published topics), its finished ack has come and every message it
  published has arrived; or on SIGINT/SIGTERM.  The bag is closed readable in every
  case; ``counts_file`` then gets published and recorded counts per topic.  Exit code 0
  on a clean finish or stop.  When FINISHED came but messages (the player's or a
  producer's) are still missing after ``incomplete_timeout_s`` without any message, it
  logs each topic's shortfall, closes the bag and exits 1.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]
from sampex_att_msgs.msg import ReplayAck

from ..io.bags import BagWriter, open_bag_writer
from ..io.typestore import project_typestore
from ..params.node_configs import RecorderConfig
from .bag_time import BagClock, leading_stamp_ns
from .common import (
    ACK_TOPIC,
    AckReporter,
    Diagnostics,
    DiagReport,
    NodeStartError,
    ProjectNode,
    ack_qos,
    data_qos,
    lean_subscription_events,
    message_class,
    run_node,
    take_queued,
    usage,
    wall_timer,
)
from .diag import MessageRate

__all__ = ["RecorderNode", "leading_stamp_ns", "main"]

#: After a stop signal, the longest the recorder keeps recording the producers' last outputs, s
#: (under launch's 5 s from SIGINT to SIGTERM).
STOP_DRAIN_S = 3.0


class RecorderNode(ProjectNode):
    """Subscribes (raw) to the selected topics and writes them to a new bag."""

    def __init__(self) -> None:
        super().__init__("recorder", (RecorderConfig,))
        p = self.params
        self._store = project_typestore()
        self._writer: BagWriter | None = open_bag_writer(p["output"], storage=p["storage"])
        self._times = BagClock(p["bag_time"])
        self._subs: dict[str, Any] = {}
        self._pending: list[tuple[str, bytes]] = []
        self.counts: dict[str, int] = {}
        self._skipped: dict[str, str] = {}
        self._t0 = time.monotonic()
        self._last_msg = time.monotonic()
        self._finishing_since: float | None = None
        self._finished_seen_at: float | None = None
        self._shortfall: dict[str, tuple[int, int]] = {}
        self._closed_at: float | None = None
        self._exit_after_close = 0
        self._aborted = False
        self._stopping = False  # a stop signal came: drain, then close (stop_requested)
        self._rate = MessageRate()
        #: producers seen on /replay/ack: consumer -> (finished, {topic: published})
        self.producers: dict[str, tuple[bool, dict[str, int]]] = {}
        self._producer_seen: dict[str, float] = {}  # when each producer last acked (monotonic)
        self.lost: dict[str, int] = {}  # DDS message-lost events per topic
        self.create_subscription(ReplayAck, ACK_TOPIC, self.faults.guard(self._on_ack, "ack"), ack_qos())
        self.ack = AckReporter(
            self, p["consumer_name"], every=p["ack_every"], announce=False, on_finished=self._on_complete,
            depth=p["qos_depth"], on_aborted=self.faults.guard(self._on_aborted, "abort"),
        )
        wall_timer(self, p["discovery_period_s"], self.faults.guard(self._discover, "discovery"))
        wall_timer(self, 0.05, self.faults.guard(self._tick, "finish"))
        self.diagnostics = Diagnostics(self, self._diag)
        self.get_logger().info(f"recording to {p['output']} ({p['storage']}, bag_time {p['bag_time']})")

    # -- discovery --------------------------------------------------------------------------
    def _wanted(self, topic: str) -> bool:
        listed = self.params["topics"]
        if listed:
            return topic in listed
        return topic not in self.params["exclude_topics"]

    def _bag_name(self, full: str) -> str | None:
        """The name a graph topic is recorded under: the part below this node's namespace
        (``/sat1/sampex/fss`` -> ``/sampex/fss`` for a recorder in ``/sat1``), so a
        namespaced graph records a bag like any other; None for a topic outside it."""
        ns = self.get_namespace().rstrip("/")
        if not ns:
            return full
        return full[len(ns):] if full.startswith(ns + "/") else None

    def _discover(self) -> None:
        if self._writer is None:
            return
        for full, types in self.get_topic_names_and_types():
            topic = self._bag_name(full)
            if topic is None or topic in self._subs or topic in self._skipped or not self._wanted(topic):
                continue
            msgtype = types[0]
            why = None
            cls = None
            if len(types) > 1:
                why = f"several types on the graph: {', '.join(types)}"
            elif msgtype not in self._store.types:
                why = f"type {msgtype} has no definition in the type store"
            else:
                try:
                    cls = message_class(msgtype)
                except NodeStartError as exc:
                    why = str(exc)
            if why is not None or cls is None:
                if self.params["topics"]:  # listed explicitly: it cannot be recorded, so fail
                    self._abort(f"parameter topics: cannot record {topic}: {why}")
                    return
                self._skip(topic, why or "no type")
                continue
            self._writer.add_topic(topic, msgtype)
            first_field = self._store.fielddefs[msgtype][1][:1]
            first_type = first_field[0][1][1] if first_field else None
            self._times.add_topic(topic, first_type if isinstance(first_type, str) else None)
            self.counts[topic] = 0
            self.ack.add_topic(topic)
            self._subs[topic] = self.create_subscription(
                cls,
                full,
                self.faults.guard(lambda data, t=topic: self._on_msg(t, data), f"topic {topic}"),
                data_qos(self.params["qos_depth"]),
                raw=True,
                event_callbacks=lean_subscription_events(self._on_lost_cb(topic)),
            )
            self.get_logger().info(f"recording {full} as {topic} ({msgtype})" if full != topic
                                   else f"recording {topic} ({msgtype})")
        if not self.ack.announced:
            self._maybe_announce()

    def _on_lost_cb(self, topic: str) -> Any:
        def on_lost(status: Any) -> None:
            n = int(getattr(status, "total_count_change", 1))
            self.lost[topic] = self.lost.get(topic, 0) + n
            self.get_logger().error(f"DDS reports {n} message(s) lost on {topic}", throttle_duration_sec=1.0)
        return on_lost

    def _skip(self, topic: str, why: str) -> None:
        self._skipped[topic] = why
        self.get_logger().warning(f"not recording {topic}: {why}")

    def _abort(self, message: str) -> None:
        """A start error found on the graph: remove the (empty) bag this node created, exit 2."""
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()
            shutil.rmtree(Path(writer.path), ignore_errors=True)
        for sub in self._subs.values():
            self.destroy_subscription(sub)
        self._subs.clear()
        self.fail(message, 2)

    def _maybe_announce(self) -> None:
        st = self.ack.status
        if st is None:
            return  # the player's topic list is not known yet
        if st.rate == 0.0 and self._times.mode == "receipt" and self.get_parameter("use_sim_time").value:
            self._abort("parameter bag_time: 'receipt' with use_sim_time:=true at player rate 0 would store "
                        "/clock times that run ahead of the messages (the player publishes as fast as "
                        "acknowledgements allow); use bag_time:=header, or replay at a rate above 0")
            return
        need = [t for t in st.topics if self._wanted(t) and t not in self._skipped]
        if any(t not in self._subs for t in need):
            return
        listed = [t for t in self.params["topics"] if t not in self._skipped]
        # every subscription matched to its publisher(s): a producer's first messages are
        # not lost to a match still in progress when the player starts (VOLATILE durability)
        unmatched = [t for t in self._subs if self._subs[t].get_publisher_count() == 0]
        if any(t not in self._subs for t in listed) or unmatched:
            if time.monotonic() - self._t0 < self.params["ready_timeout_s"]:
                return
            left = [t for t in listed if t not in self._subs] + unmatched
            self.get_logger().warning(f"ready_timeout_s passed; not yet on the graph or not matched: "
                                      f"{', '.join(left)}")
        self.ack.announce()
        self.get_logger().info(f"ready: {len(self._subs)} topics")

    # -- data -------------------------------------------------------------------------------
    def _on_msg(self, topic: str, data: bytes) -> None:
        """One message of ``topic`` and the rest of its burst (what is queued behind it, up to
        ``ack_every``): one clock read, one count and one ack check per burst.  The burst's
        messages share the receipt time (all had arrived when it was read)."""
        if self._writer is None:
            return
        burst = [data, *take_queued(self._subs[topic], int(self.params["ack_every"]) - 1)]
        t_rx = self.get_clock().now().nanoseconds
        if t_rx == 0 and not self._times.uses_header(topic):
            # use_sim_time and no /clock yet: hold the messages, stamp them with the first clock value.
            self._pending.extend((topic, d) for d in burst)
        else:
            if self._pending and t_rx:
                self._flush_pending(t_rx)
            for d in burst:
                self._write(topic, d, t_rx)
        self.counts[topic] += len(burst)
        self._last_msg = time.monotonic()
        self.ack.received(topic, len(burst))

    def _write(self, topic: str, data: bytes, t_rx: int) -> None:
        assert self._writer is not None
        for t_ns, d in self._times.place(topic, data, t_rx):
            self._writer.write(topic, t_ns, d)

    def _flush_pending(self, t_ns: int) -> None:
        pending, self._pending = self._pending, []
        for topic, data in pending:
            self._write(topic, data, t_ns)

    # -- finish -----------------------------------------------------------------------------
    def _on_ack(self, msg: ReplayAck) -> None:
        if msg.published_topics and msg.consumer != self.params["consumer_name"]:
            counts = {t: int(c) for t, c in zip(msg.published_topics, msg.published_counts, strict=False)}
            self.producers[msg.consumer] = (bool(msg.finished), counts)
            self._producer_seen[msg.consumer] = time.monotonic()

    def expected(self) -> dict[str, tuple[str, int]]:
        """Recorded topics with a known publisher total: topic -> (publisher, count)."""
        out: dict[str, tuple[str, int]] = {}
        st = self.ack.status
        if st is not None:
            out.update({t: ("player", int(c)) for t, c in zip(st.topics, st.counts, strict=False)
                        if t in self.counts})
        for name, (_, counts) in sorted(self.producers.items()):
            out.update({t: (name, c) for t, c in counts.items() if t in self.counts})
        return out

    def _producers_waiting(self) -> list[str]:
        """Producers of recorded topics not finished, or whose messages have not all arrived."""
        waiting = []
        for name, (finished, counts) in sorted(self.producers.items()):
            mine = {t: c for t, c in counts.items() if t in self.counts or self._wanted(t)}
            if not mine:
                continue
            if not finished or any(self.counts.get(t, 0) < c for t, c in mine.items()):
                waiting.append(name)
        return waiting

    def _on_aborted(self) -> None:
        """The player stopped before the end: wait, as after FINISHED, for the producers to flush
        what they made of the inputs that arrived (their finished acks and outputs), then close
        a readable bag with everything received and stop (exit 0)."""
        self.get_logger().info(f"replay ABORTED with {sum(self.counts.values())} messages recorded: "
                               "waiting for the producers' last outputs")
        self._drain()

    def _drain(self) -> None:
        """Stopped early (ABORTED or a signal): close once the producers' last outputs are in."""
        self._aborted = True
        if self._finishing_since is None:
            self._finishing_since = time.monotonic()

    def _on_complete(self) -> None:
        self._finishing_since = time.monotonic()
        self.get_logger().info(f"replay FINISHED and every message of the player arrived "
                               f"({sum(self.counts.values())} recorded so far)")

    def _tick(self) -> None:
        now = time.monotonic()
        if self._closed_at is not None:
            if now - self._closed_at > 0.3:  # let the finished ack go out
                self.finish(self._exit_after_close)
            return
        if self._writer is None:
            return
        if self._finishing_since is None:
            self._check_incomplete(now)
            return
        if not self.params["exit_on_finished"] and not self._stopping:
            return
        waiting = self._producers_waiting()
        timeout = self.params["incomplete_timeout_s"]
        # a producer still working (not finished, acking: it heartbeats every 0.5 s) is waited
        # for however long it takes; one that went silent, or finished while its messages stay
        # missing, for incomplete_timeout_s
        working = [p for p in waiting if not self.producers[p][0]
                   and now - self._producer_seen.get(p, -math.inf) < timeout]
        if not waiting:
            if self._aborted:
                self.get_logger().info(f"closing the bag with {sum(self.counts.values())} messages "
                                       "(replay ABORTED)")
            self._close_and_finish(now)
        elif self._aborted and not working and now - max(self._finishing_since, self._last_msg) >= timeout:
            # a stop, not a failure: a readable bag with what arrived, exit 0
            self.get_logger().warning(f"replay ABORTED: producers {', '.join(waiting)} did not report "
                                      f"their last outputs within {timeout} s; closing with what arrived")
            self._close_and_finish(now)
        elif not working and now - max(self._finishing_since, self._last_msg) >= timeout:
            short = {t: (self.counts.get(t, 0), c) for t, (who, c) in self.expected().items()
                     if self.counts.get(t, 0) < c}
            self._shortfall = short
            what = ", ".join(f"{t} {got} of {pub}" for t, (got, pub) in sorted(short.items()))
            self.get_logger().error(
                f"inputs complete but producers {', '.join(waiting)} did not finish or their outputs are "
                f"missing after {self.params['incomplete_timeout_s']} s without any message"
                + (f": recorded {what}" if what else ""))
            self._close_and_finish(now, exit_code=1)

    def _check_incomplete(self, now: float) -> None:
        """FINISHED seen but messages missing: after incomplete_timeout_s of silence, give up."""
        if not self.ack.finished_seen() or self._shortfall:
            return
        if self._finished_seen_at is None:
            self._finished_seen_at = now
        if now - max(self._finished_seen_at, self._last_msg) < self.params["incomplete_timeout_s"]:
            return
        short = self.ack.shortfall()
        if not short:
            return
        self._shortfall = short
        what = ", ".join(f"{t} {got} of {pub}" for t, (got, pub) in sorted(short.items()))
        self.get_logger().error(
            f"replay FINISHED but messages are missing after {self.params['incomplete_timeout_s']} s "
            f"without any: recorded {what}"
        )
        if self.params["exit_on_finished"]:
            self._close_and_finish(now, exit_code=1)

    def _close_and_finish(self, now: float, exit_code: int = 0) -> None:
        """Close the bag, send the finished ack, and end the node (with ``exit_code``) once that
        ack has had a moment to leave (:meth:`_tick`)."""
        self._close_bag()
        self.ack.mark_finished()
        self._exit_after_close = exit_code
        self._closed_at = now

    def _close_bag(self) -> None:
        if self._writer is not None:
            if self._pending:
                self._flush_pending(max(self._times.last.values(), default=0))
            for topic, t_ns, data in self._times.flush(max(self._times.last.values(), default=0)):
                self._writer.write(topic, t_ns, data)
            writer, self._writer = self._writer, None
            writer.close()
            self._write_counts()
            total = sum(self.counts.values())
            summary = ", ".join(f"{t} {c}" for t, c in sorted(self.counts.items()))
            self.get_logger().info(
                f"closed {writer.path}: {total} messages ({summary}); restamped: {self._times.restamped}"
            )

    def _write_counts(self) -> None:
        path = self.params["counts_file"]
        if not path:
            return
        expected = self.expected()
        doc = {"topics": {t: {"recorded": self.counts[t],
                              "published": expected[t][1] if t in expected else None,
                              "publisher": expected[t][0] if t in expected else None,
                              "lost_dds": self.lost.get(t, 0)}
                          for t in sorted(self.counts)},
               "producers": {n: {"finished": f, "published": dict(sorted(c.items()))}
                             for n, (f, c) in sorted(self.producers.items())}}
        tmp = Path(path).with_name(Path(path).name + ".tmp")
        tmp.write_text(yaml.safe_dump(doc, sort_keys=False))
        tmp.replace(path)

    def _diag(self) -> DiagReport:
        now = time.monotonic()
        total = sum(self.counts.values())
        rate = self._rate.update(total, now)
        values: dict[str, object] = {
            "recorded": total,
            "rate_msgs_per_s": round(rate, 1),
            "topics": len(self._subs),
            "skipped_topics": len(self._skipped),
            "bag_time": self._times.mode,
            "restamped": self._times.restamped,
            "missing": sum(pub - got for got, pub in self._shortfall.values()),
            "lost_dds": sum(self.lost.values()),
            "faults": self.faults.count,
        }
        values.update({f"recorded {t}": c for t, c in sorted(self.counts.items())})
        values.update({f"restamped {t}": c for t, c in sorted(self._times.restamped_by_topic.items())})
        level = Diagnostics.OK
        if self._skipped or self._times.restamped:
            level = Diagnostics.WARN
        if self.faults.count or self._shortfall:
            level = Diagnostics.ERROR
        message = self.faults.last or ("incomplete" if self._shortfall else "")
        return DiagReport(level, message or ("recording" if self._writer else "closed"), values)

    def stop_requested(self) -> float:
        """SIGINT/SIGTERM (launch sends it to every node at once): as on ABORTED, keep recording
        for up to :data:`STOP_DRAIN_S` while the producers flush and report their last outputs
        (they do on the same signal), then close; a second signal closes at once."""
        if self._writer is None or self._closed_at is not None:
            return 0.0
        self.get_logger().info("stop requested: waiting for the producers' last outputs "
                               f"(at most {STOP_DRAIN_S} s)")
        self._stopping = True
        self._drain()
        return STOP_DRAIN_S

    def close(self, *, interrupted: bool = False) -> None:
        if interrupted:
            self.get_logger().info("stop requested: closing the bag")
        self._close_bag()


def main(args: Sequence[str] | None = None) -> int:
    return run_node(RecorderNode, prog="recorder", args=args,
                    help_text=lambda: usage("recorder", (__doc__ or "").split("\n\n")[0], (RecorderConfig,)))


if __name__ == "__main__":
    raise SystemExit(main())
