"""Bag time, free of ROS: of recorded messages (the recorder's ``bag_time`` rule) and of a
replay (the player's :class:`PlayClock`).

``receipt`` (default, rosbag2's semantics): a message is stored at the node clock when
it arrives. ``header``: a message whose type starts with a std_msgs/Header or a
builtin_interfaces/Time is stored at that stamp, so a replayed telemetry bag keeps its
bag times at any replay speed; other messages at receipt.

Either way the order of each topic is kept: readers return a bag in time order, so a
message whose time would be earlier than the last one stored on its topic (a stamp
that jitters back, a clock that steps back) is stored at that last time instead; in
``header`` mode a zero stamp is treated the same, and zero-stamped messages that lead
a topic wait for its first real stamp. Every such message is counted in
:attr:`BagClock.restamped`. (Both storages return messages of equal time in the order
they were written.)

:class:`PlayClock` is the player's schedule at a rate > 0: when each bag time is due on the
wall clock, with pause and resume (bag time stands still while paused).
"""

from __future__ import annotations

import struct

from ..params.node_configs import BAG_TIMES

__all__ = ["STAMP_FIRST_TYPES", "BagClock", "PlayClock", "clock_cdr", "leading_stamp_ns"]

#: First field types whose stamp gives the bag time with ``bag_time:=header``.
STAMP_FIRST_TYPES = frozenset({"std_msgs/msg/Header", "builtin_interfaces/msg/Time"})


_CDR_LE = b"\x00\x01\x00\x00"


def clock_cdr(t_ns: int) -> bytes:
    """CDR (little endian) of rosgraph_msgs/Clock at ``t_ns`` ns since 1970 (the player's /clock)."""
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return _CDR_LE + struct.pack("<iI", sec, nsec)


def leading_stamp_ns(data: bytes) -> int | None:
    """The stamp (ns) that leads a CDR message starting with a Header or Time, or None.

    CDR: a 4-byte encapsulation header (byte 1 odd = little endian), then int32 sec and
    uint32 nanosec.
    """
    if len(data) < 12:
        return None
    sec, nsec = struct.unpack("<iI" if data[1] & 1 else ">iI", data[4:12])
    if sec < 0 or nsec >= 1_000_000_000:
        return None
    return int(sec) * 1_000_000_000 + int(nsec)


class BagClock:
    """Chooses the bag time of each message; keeps per-topic order; counts restamps."""

    def __init__(self, mode: str = "receipt") -> None:
        if mode not in BAG_TIMES:
            raise ValueError(f"bag_time must be one of {', '.join(BAG_TIMES)} (got {mode!r})")
        self.mode = mode
        self.stamped: set[str] = set()
        self.last: dict[str, int] = {}
        self.held: dict[str, list[bytes]] = {}
        self.restamped = 0
        self.restamped_by_topic: dict[str, int] = {}

    def add_topic(self, topic: str, first_field_type: str | None) -> None:
        """Declare ``topic``; in header mode it is stamped when its first field is a stamp."""
        if self.mode == "header" and first_field_type in STAMP_FIRST_TYPES:
            self.stamped.add(topic)

    def uses_header(self, topic: str) -> bool:
        return topic in self.stamped

    def _restamp(self, topic: str) -> None:
        self.restamped += 1
        self.restamped_by_topic[topic] = self.restamped_by_topic.get(topic, 0) + 1

    def place(self, topic: str, data: bytes, receipt_ns: int) -> list[tuple[int, bytes]]:
        """The ``(t_ns, data)`` to write now for one arriving message, in order (maybe none)."""
        last = self.last.get(topic)
        if topic in self.stamped:
            stamp = leading_stamp_ns(data)
            if not stamp:  # zero or unreadable stamp
                self._restamp(topic)
                if last is None:
                    self.held.setdefault(topic, []).append(data)
                    return []
                return [(last, data)]
            t = stamp
        else:
            t = int(receipt_ns)
        if last is not None and t < last:
            self._restamp(topic)
            t = last
        out = [(t, d) for d in self.held.pop(topic, [])]
        out.append((t, data))
        self.last[topic] = t
        return out

    def flush(self, fallback_ns: int) -> list[tuple[str, int, bytes]]:
        """Messages still held (topics that never got a real stamp), at ``fallback_ns``."""
        out = [(topic, int(fallback_ns), d) for topic, msgs in self.held.items() for d in msgs]
        self.held.clear()
        return out


class PlayClock:
    """Wall-clock schedule of bag time at a rate > 0, with pause and resume (as rosbag2 play's).

    Anchored at ``(wall0, bag0)`` with ``rate``, bag time ``b`` is due at wall time
    ``wall0 + (b - bag0) / rate`` (seconds of a monotonic clock; bag times in ns).  The
    player anchors it at its first message and again at the next message after a rate
    change.  :meth:`pause` freezes bag time where it is; :meth:`resume` re-anchors there, so
    the replay continues from where it stopped and no bag time passes while paused.
    Paused before it is anchored (``start_paused``), it simply stays unanchored.
    """

    def __init__(self) -> None:
        self.rate = 0.0
        self.paused = False
        self._anchor: tuple[float, int] | None = None
        self._frozen_ns: int | None = None

    @property
    def anchored(self) -> bool:
        return self._anchor is not None

    def anchor(self, wall: float, bag_ns: int, rate: float) -> None:
        """Bag time ``bag_ns`` is due at ``wall``; from there bag time runs at ``rate`` (> 0)."""
        if rate <= 0:
            raise ValueError(f"PlayClock: rate must be > 0 (got {rate})")
        self.rate = float(rate)
        self._anchor = (float(wall), int(bag_ns))
        self._frozen_ns = int(bag_ns) if self.paused else None  # anchored while paused: frozen there

    def bag_now(self, wall: float) -> int | None:
        """Bag time (ns) at wall time ``wall``: frozen while paused; None before the anchor."""
        if self._anchor is None:
            return None
        if self._frozen_ns is not None:
            return self._frozen_ns
        wall0, bag0 = self._anchor
        return bag0 + round((wall - wall0) * self.rate * 1e9)

    def due(self, bag_ns: int) -> float | None:
        """Wall time at which ``bag_ns`` is due; None while paused or before the anchor."""
        if self._anchor is None or self.paused:
            return None
        wall0, bag0 = self._anchor
        return wall0 + (int(bag_ns) - bag0) / 1e9 / self.rate

    def pause(self, wall: float) -> None:
        """Stop bag time at ``wall`` (no-op when already paused)."""
        if self.paused:
            return
        self._frozen_ns = self.bag_now(wall)
        self.paused = True

    def resume(self, wall: float) -> None:
        """Let bag time run again from where :meth:`pause` stopped it (no-op when running)."""
        if not self.paused:
            return
        self.paused = False
        if self._frozen_ns is not None:
            self._anchor = (float(wall), self._frozen_ns)
        self._frozen_ns = None
