"""QoS profiles of the replay graph, lean event callbacks, taking what a subscription has queued,
and a steady-clock timer."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription

__all__ = [
    "ack_qos",
    "data_qos",
    "graph_name",
    "latched_qos",
    "lean_publisher_events",
    "lean_subscription_events",
    "output_qos",
    "take_queued",
    "wall_timer",
]


def _reliable(history: HistoryPolicy, depth: int, durability: DurabilityPolicy) -> QoSProfile:
    """Every profile of the graph is RELIABLE."""
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=history, depth=int(depth),
                      durability=durability)


def data_qos(depth: int) -> QoSProfile:
    """Replay data: RELIABLE, KEEP_LAST ``depth``, VOLATILE (depth > flow-control window)."""
    return _reliable(HistoryPolicy.KEEP_LAST, depth, DurabilityPolicy.VOLATILE)


def output_qos(depth: int) -> QoSProfile:
    """Estimator outputs: RELIABLE, KEEP_ALL (resource limit ``depth``), VOLATILE.

    KEEP_ALL makes a publish wait while a subscriber lags by the limit, instead of dropping
    its oldest unacknowledged samples (which KEEP_LAST does without any message-lost event
    at the reader); the waiting estimator stops acknowledging its inputs, so the player
    waits too: the recorder paces the whole graph and no output is lost.
    """
    return _reliable(HistoryPolicy.KEEP_ALL, depth, DurabilityPolicy.VOLATILE)


def latched_qos(depth: int = 1) -> QoSProfile:
    """Latched-like: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST ``depth`` (late joiners get the last)."""
    return _reliable(HistoryPolicy.KEEP_LAST, depth, DurabilityPolicy.TRANSIENT_LOCAL)


def ack_qos() -> QoSProfile:
    """Replay acks: RELIABLE, KEEP_LAST 100, VOLATILE (acks are cumulative)."""
    return data_qos(100)


def wall_timer(node: Node, period_s: float, callback: Callable[[], Any]) -> Any:
    """A timer on the steady clock: it runs also with use_sim_time before /clock arrives."""
    return node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


def lean_subscription_events(on_lost: Callable[[Any], None]) -> SubscriptionEventCallbacks:
    """Event callbacks of a data subscription: only message-lost (counted by the node).

    rclpy's default handlers (one waitable each, for incompatible QoS and type) are left
    out: every waitable is added to the executor's wait set on every wake-up, which was a
    measured part of an estimator node's CPU per message (bench/pipeline.py).
    """
    return SubscriptionEventCallbacks(message_lost=on_lost, use_default_callbacks=False)


def lean_publisher_events() -> PublisherEventCallbacks:
    """Event callbacks of a data publisher: none (see :func:`lean_subscription_events`)."""
    return PublisherEventCallbacks(use_default_callbacks=False)


def take_queued(subscription: Subscription, limit: int) -> list[Any]:
    """Up to ``limit`` messages already queued on ``subscription``, taken now, oldest first
    (raw bytes for a ``raw=True`` subscription, else message objects).

    A data callback that takes the rest of a burst itself has one executor wake-up and one
    bookkeeping pass (clock, ack count) per burst instead of per message: the wake-up, not
    the message, is what a Python node pays most for (bench/replay_throughput.py).
    """
    out: list[Any] = []
    handle, msg_type, raw = subscription.handle, subscription.msg_type, subscription.raw
    with handle:
        while len(out) < limit:
            taken = handle.take_message(msg_type, raw)
            if taken is None:
                break
            out.append(taken[0])
    return out


def graph_name(topic: str) -> str:
    """The name a node uses for a stream topic: relative (``sampex/fss`` for ``/sampex/fss``).

    Topics are named absolute in bags, acks and the stream table; nodes create their
    publishers and subscriptions under the relative name, so a namespace (``-r __ns:=/sat1``)
    or a remap moves the whole graph.  In the root namespace both are the same topic.
    """
    return topic.lstrip("/")
