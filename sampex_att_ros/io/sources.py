"""What the player can replay: a rosbag2 bag, or a directory of MDF-style set tables.

:func:`open_replay_source` returns an object with the reading API the player uses
(``path``, ``topics``, ``message_count``, ``start_ns``, ``end_ns``,
``messages(topics, *, start_ns, stop_ns)``, ``close()``, context manager):
a :class:`~sampex_att_ros.io.bags.BagReader` for a bag, an :class:`MdfSource` for a
directory of ``<SET>_<YYYYDDD>.txt`` tables (:mod:`sampex_att_ros.io.mdf`), whose
messages are the ones :func:`~sampex_att_ros.io.telemetry_bag.write_telemetry_bag`
would store for the same streams.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import TracebackType

from .bags import BagMessage, BagReader, TopicInfo, open_bag_reader
from .errors import BagError
from .mdf import MDF_FILE_RE, iter_mdf_messages

__all__ = ["MdfSource", "is_mdf_directory", "open_replay_source"]


def is_mdf_directory(path: Path | str) -> bool:
    """True for a directory without ``metadata.yaml`` holding at least one MDF table."""
    p = Path(path)
    if not p.is_dir() or (p / "metadata.yaml").exists():
        return False
    return any(MDF_FILE_RE.match(child.name) for child in p.iterdir())


class MdfSource:
    """An MDF directory read once into memory and served in time order like a bag."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._messages = [BagMessage(*m) for m in iter_mdf_messages(self.path)]
        self._times = [m.t_ns for m in self._messages]
        counts: dict[str, TopicInfo] = {}
        for m in self._messages:
            old = counts.get(m.topic)
            counts[m.topic] = TopicInfo(m.topic, m.msgtype, (old.count if old else 0) + 1)
        self._topics = dict(sorted(counts.items()))

    @property
    def topics(self) -> dict[str, TopicInfo]:
        return dict(self._topics)

    @property
    def message_count(self) -> int:
        return len(self._messages)

    @property
    def start_ns(self) -> int:
        return self._times[0] if self._times else 0

    @property
    def end_ns(self) -> int:
        return self._times[-1] if self._times else 0

    def messages(
        self,
        topics: Iterable[str] | None = None,
        *,
        start_ns: int | None = None,
        stop_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Messages in time order; ``topics`` filters (None = all), ``[start_ns, stop_ns)`` bounds."""
        wanted = None if topics is None else set(topics)
        if wanted is not None and (missing := sorted(wanted - set(self._topics))):
            raise BagError(f"MDF directory {self.path}: no topic {', '.join(missing)}")
        lo = 0 if start_ns is None else bisect.bisect_left(self._times, start_ns)
        hi = len(self._times) if stop_ns is None else bisect.bisect_left(self._times, stop_ns)
        for m in self._messages[lo:hi]:
            if wanted is None or m.topic in wanted:
                yield m

    def close(self) -> None:
        self._messages = []
        self._times = []

    def __enter__(self) -> MdfSource:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def open_replay_source(path: Path | str) -> BagReader | MdfSource:
    """A bag reader, or an :class:`MdfSource` when ``path`` is a directory of MDF tables."""
    if is_mdf_directory(path):
        return MdfSource(path)
    return open_bag_reader(path)
