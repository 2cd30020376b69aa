"""Telemetry sources: a rosbag2 bag, or a directory of MDF-style set tables.

:class:`Source` is the one reading interface (as rosbags has one for its storages):
``path``, ``topics``, ``message_count``, ``start_ns``, ``end_ns``,
``messages(topics, *, start_ns, stop_ns)``, ``table(topics)`` (those messages as one
:class:`~sampex_att_ros.io.bags.MessageTable`), ``deserialize(message)``, ``typestore_of(topic)``
(the definitions of a topic's messages), ``close()``,
context manager.  :func:`open_source` returns a
:class:`~sampex_att_ros.io.bags.BagReader` for a bag and an :class:`MdfSource` for a
directory of ``<SET>_<YYYYDDD>.txt`` tables (:mod:`sampex_att_ros.io.mdf`), whose
messages are the ones :func:`~sampex_att_ros.io.telemetry_bag.write_telemetry_bag`
would store for the same streams.  Every command that takes a bag (the player,
``process``, ``replay``, ``report``, the exports) opens it with :func:`open_source`,
so each takes an MDF directory as well.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from rosbags.typesys.store import Typestore

from ..core.errors import BagError
from .bags import BagMessage, Closable, MessageTable, TopicInfo, open_bag_reader
from .mdf import MDF_FILE_RE, iter_mdf_messages, read_mdf_metadata
from .typestore import project_typestore

__all__ = ["MdfSource", "Source", "is_mdf_directory", "open_source", "source_summary"]


class Source(Protocol):
    """What every telemetry source offers (a bag reader, an MDF directory)."""

    path: Path

    @property
    def topics(self) -> dict[str, TopicInfo]: ...

    @property
    def message_count(self) -> int: ...

    @property
    def start_ns(self) -> int: ...

    @property
    def end_ns(self) -> int: ...

    @property
    def custom_data(self) -> dict[str, str]: ...

    def messages(
        self, topics: Iterable[str] | None = None, *, start_ns: int | None = None, stop_ns: int | None = None
    ) -> Iterator[BagMessage]: ...

    def table(self, topics: Iterable[str] | None = None) -> MessageTable: ...

    def deserialize(self, message: BagMessage) -> Any: ...

    def typestore_of(self, topic: str) -> Typestore: ...

    def close(self) -> None: ...

    def __enter__(self) -> Source: ...

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None: ...


def is_mdf_directory(path: Path | str) -> bool:
    """True for a directory without ``metadata.yaml`` holding at least one MDF table."""
    p = Path(path)
    if not p.is_dir() or (p / "metadata.yaml").exists():
        return False
    return any(MDF_FILE_RE.match(child.name) for child in p.iterdir())


class MdfSource(Closable):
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

    def table(self, topics: Iterable[str] | None = None) -> MessageTable:
        """The messages of :meth:`messages` (``topics``: None = all) as one table."""
        msgs = list(self.messages(topics))
        return MessageTable.of([m.topic for m in msgs], [m.t_ns for m in msgs], [m.data for m in msgs])

    @property
    def custom_data(self) -> dict[str, str]:
        """The directory's METADATA.json side record ({} when absent)."""
        return read_mdf_metadata(self.path)

    def deserialize(self, message: BagMessage) -> Any:
        """The message object (rosbags class) of ``message``'s CDR bytes."""
        return project_typestore().deserialize_cdr(message.data, message.msgtype)

    def typestore_of(self, topic: str) -> Typestore:
        """The type store defining ``topic``'s messages: the project's (the directory's
        messages are those of the project's definitions)."""
        return project_typestore()

    def close(self) -> None:
        self._messages = []
        self._times = []


def open_source(path: Path | str) -> Source:
    """A bag reader, or an :class:`MdfSource` when ``path`` is a directory of MDF tables."""
    if is_mdf_directory(path):
        return MdfSource(path)
    return open_bag_reader(path)


def source_summary(path: Path | str) -> dict[str, TopicInfo]:
    """Topic -> (type, count) of the bag or MDF directory at ``path``; errors name it."""
    with open_source(path) as src:
        return src.topics
