"""Reading and writing rosbag2 bags (mcap or sqlite3) through rosbags.

The bags hold CDR-serialised messages, typed by the project type store
(:func:`~sampex_att_ros.io.typestore.project_typestore`: ROS 2 Jazzy types plus
sampex_att_msgs), so ``ros2 bag`` and rosbags open them with the right message
definitions (msgdef text and RIHS01 hash).

Reading::

    with open_bag_reader(path) as bag:
        bag.topics                      # {topic: TopicInfo(topic, msgtype, count)}
        for m in bag.messages(topics=["/sampex/tam"]):
            m.topic, m.msgtype, m.t_ns, m.data   # data: CDR bytes
            msg = bag.deserialize(m)             # rosbags message object
        table = bag.table()             # every message at once: MessageTable (names, topic, t_ns, data)

Writing::

    with open_bag_writer(path, storage="mcap") as bag:
        bag.add_topic("/sampex/tam", "sensor_msgs/msg/MagneticField")
        bag.write("/sampex/tam", t_ns, cdr_bytes_or_message_object)
        bag.write_table(table)          # many messages at once (CDR bytes), as write() of each

``table`` and ``write_table`` give what ``messages`` and ``write`` give, in the same order
and with the same file bytes; on mcap bags they read and write a chunk at a time
(:mod:`~sampex_att_ros.io.mcap_chunks`) instead of a message at a time.

Every failure (missing, corrupt or truncated bag, a path that would be
overwritten, an unknown type) raises :class:`~sampex_att_ros.core.errors.BagError`
or :class:`~sampex_att_ros.core.errors.MessageDefinitionError` naming the path,
topic or type and the cause. A writer always closes a readable bag, also when
the ``with`` block ends with an exception.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, NamedTuple, Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ..core.errors import BagError, MessageDefinitionError
from . import mcap_chunks
from .typestore import CUSTOM_PACKAGE, project_typestore

__all__ = [
    "STORAGES",
    "BagMessage",
    "BagReader",
    "BagWriter",
    "MessageTable",
    "TopicInfo",
    "open_bag_reader",
    "open_bag_writer",
]

#: Storage names accepted by :func:`open_bag_writer`.
STORAGES: dict[str, StoragePlugin] = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag: name, full type name (``pkg/msg/Name``) and message count."""

    topic: str
    msgtype: str
    count: int


class BagMessage(NamedTuple):
    """One stored message: topic, full type name, bag time (ns since 1970) and CDR bytes."""

    topic: str
    msgtype: str
    t_ns: int
    data: bytes


@dataclass(frozen=True)
class MessageTable:
    """Messages as columns, in bag-time order: ``names`` the topics; per message ``topic``, the
    index of its topic in ``names``, ``t_ns`` its bag time and ``data`` its CDR bytes."""

    names: tuple[str, ...]
    topic: NDArray[np.int64]
    t_ns: NDArray[np.int64]
    data: list[bytes]

    @classmethod
    def of(cls, topics: Sequence[str], t_ns: ArrayLike, data: Sequence[bytes]) -> MessageTable:
        """The table of messages given as a topic, a time and CDR bytes each."""
        names = tuple(dict.fromkeys(topics))
        index = {name: k for k, name in enumerate(names)}
        return cls(names, np.fromiter((index[t] for t in topics), dtype=np.int64, count=len(topics)),
                   np.asarray(t_ns, dtype=np.int64).reshape(-1), list(data))

    @property
    def topics(self) -> list[str]:
        """The topic of each message."""
        return [self.names[k] for k in self.topic.tolist()]

    def of_topic(self, name: str) -> list[bytes]:
        """The CDR bytes of the messages of topic ``name``, in order."""
        if name not in self.names:
            return []
        return [self.data[i] for i in np.flatnonzero(self.topic == self.names.index(name)).tolist()]

    def __len__(self) -> int:
        return len(self.data)


def _cause(exc: BaseException) -> str:
    """One line: the library's message, whitespace collapsed."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text.rstrip(".")


class Closable:
    """A context manager whose ``with`` block ends with :meth:`close`, also on an exception
    (a writer's bag stays readable)."""

    def close(self) -> None:
        raise NotImplementedError

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class _BagFile(Closable):
    """What a bag reader and writer share: the path and closing the rosbags handle once."""

    path: Path
    _closed: bool

    def _close_once(self, handle: Reader | Writer) -> None:
        """Close ``handle`` on the first call (later calls do nothing); BagError on failure."""
        if self._closed:
            return
        self._closed = True
        try:
            handle.close()
        except Exception as exc:
            raise BagError(f"bag {self.path}: cannot close: {_cause(exc)}") from exc


class BagReader(_BagFile):
    """An open bag; use :func:`open_bag_reader` (a context manager)."""

    def __init__(self, path: Path | str, *, typestore: Typestore | None = None) -> None:
        self.path = Path(path)
        self.typestore = typestore if typestore is not None else project_typestore()
        if not self.path.exists():
            raise BagError(f"bag {self.path}: no such file or directory")
        try:
            self._reader = Reader(self.path)
            self._reader.open()
        except Exception as exc:  # rosbags, yaml, sqlite3 and mcap raise many kinds
            raise BagError(f"bag {self.path}: cannot open: {_cause(exc)}") from exc
        self._closed = False
        try:
            self._topics = self._read_topics()
        except Exception as exc:
            self.close()
            raise BagError(f"bag {self.path}: cannot read its topics: {_cause(exc)}") from exc
        self._own_stores = self._older_definitions()

    def _older_definitions(self) -> dict[str, Typestore]:
        """Topic -> a type store of the bag's own definition, for sampex_att_msgs types the
        bag recorded with an older definition than the project's (fields added since).

        Such messages deserialise with their recorded layout; the converters give the
        missing fields their documented fill values (NaN, empty).
        """
        out: dict[str, Typestore] = {}
        for conn in self._reader.connections:
            data = getattr(getattr(conn, "msgdef", None), "data", "") or ""
            if not conn.msgtype.startswith(f"{CUSTOM_PACKAGE}/") or not data:
                continue
            try:
                ours = self.typestore.generate_msgdef(conn.msgtype)[0]
            except Exception:  # a type the project does not define: deserialize() refuses it
                continue
            if ours.strip() == data.strip():
                continue
            try:
                store = get_typestore(Stores.ROS2_JAZZY)
                store.register(get_types_from_msg(data, conn.msgtype))
            except Exception as exc:
                raise BagError(
                    f"bag {self.path}: topic {conn.topic}: cannot parse its recorded definition of "
                    f"{conn.msgtype}: {_cause(exc)}"
                ) from exc
            out[conn.topic] = store
        return out

    def _read_topics(self) -> dict[str, TopicInfo]:
        topics: dict[str, TopicInfo] = {}
        for conn in self._reader.connections:
            old = topics.get(conn.topic)
            if old is not None and old.msgtype != conn.msgtype:
                raise BagError(
                    f"bag {self.path}: topic {conn.topic} has two types, {old.msgtype} and {conn.msgtype}"
                )
            count = conn.msgcount + (old.count if old is not None else 0)
            topics[conn.topic] = TopicInfo(conn.topic, conn.msgtype, count)
        return dict(sorted(topics.items()))

    # -- metadata ---------------------------------------------------------------------------
    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topics in the bag, sorted by name."""
        return dict(self._topics)

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self._topics.values())

    @property
    def custom_data(self) -> dict[str, str]:
        """The bag metadata's ``custom_data`` (rosbag2 v6+; empty when absent)."""
        storage = getattr(self._reader, "storage", None)
        meta = getattr(storage, "metadata", None)
        data = getattr(meta, "custom", None) if meta is not None else None
        return {str(k): str(v) for k, v in (data or {}).items()}

    @property
    def start_ns(self) -> int:
        """Time of the first message (ns); 0 for an empty bag."""
        return int(self._reader.start_time) if self.message_count else 0

    @property
    def end_ns(self) -> int:
        """Time of the last message (ns); 0 for an empty bag."""
        return int(self._reader.end_time) - 1 if self.message_count else 0

    # -- messages ---------------------------------------------------------------------------
    def messages(
        self,
        topics: Iterable[str] | None = None,
        *,
        start_ns: int | None = None,
        stop_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Messages in time order; ``topics`` filters (None = all), ``[start_ns, stop_ns)`` bounds.

        A topic asked for that the bag does not hold raises :class:`BagError`; a bag that
        turns out truncated or corrupt while reading raises :class:`BagError` too. On a
        full-range read (no bounds) the messages read per topic are compared at the end
        with the bag's own counts (its index/metadata): a reader that stops early on a
        damaged file without an error of its own is caught this way
        (``BagError: ... corrupt: read N of M messages on TOPIC``).
        """
        if self._closed:
            raise BagError(f"bag {self.path}: reader is closed")
        conns = self._connections(topics)
        if not conns:
            return
        it = self._reader.messages(conns, start=start_ns, stop=stop_ns)
        verify = start_ns is None and stop_ns is None
        read: dict[int, int] = dict.fromkeys((c.id for c in conns), 0)
        while True:
            try:
                conn, t_ns, data = next(it)
            except StopIteration:
                break
            except Exception as exc:
                raise BagError(f"bag {self.path}: corrupt or truncated: {_cause(exc)}") from exc
            read[conn.id] += 1
            yield BagMessage(conn.topic, conn.msgtype, int(t_ns), bytes(data))
        if verify:
            self._check_counts(conns, read)

    def table(self, topics: Iterable[str] | None = None) -> MessageTable:
        """Every message of ``topics`` (None: all) as one :class:`MessageTable`: those of
        :meth:`messages` in its order, an mcap bag read a chunk at a time
        (:mod:`~sampex_att_ros.io.mcap_chunks`); the same checks and errors."""
        if self._closed:
            raise BagError(f"bag {self.path}: reader is closed")
        conns = self._connections(topics)
        if not mcap_chunks.bulk_readable(self._reader):
            msgs = list(self.messages(topics))
            return MessageTable.of([m.topic for m in msgs], [m.t_ns for m in msgs], [m.data for m in msgs])
        if not conns:
            return MessageTable.of([], [], [])
        try:
            which, t_ns, data = mcap_chunks.read_table(self._reader, conns)
        except Exception as exc:
            raise BagError(f"bag {self.path}: corrupt or truncated: {_cause(exc)}") from exc
        count = np.bincount(which, minlength=len(conns))
        self._check_counts(conns, {c.id: int(n) for c, n in zip(conns, count.tolist(), strict=True)})
        names = tuple(dict.fromkeys(c.topic for c in conns))
        topic = np.array([names.index(c.topic) for c in conns], dtype=np.int64)[which]
        return MessageTable(names, topic, t_ns, data)

    def _connections(self, topics: Iterable[str] | None) -> list[Any]:
        """The bag's connections of ``topics`` (None: all); BagError naming a topic it lacks."""
        conns = list(self._reader.connections)
        if topics is None:
            return conns
        wanted = set(topics)
        missing = sorted(wanted - set(self._topics))
        if missing:
            raise BagError(f"bag {self.path}: no topic {', '.join(missing)} (has {', '.join(self._topics)})")
        return [c for c in conns if c.topic in wanted]

    def _check_counts(self, conns: list[Any], read: dict[int, int]) -> None:
        got: dict[str, list[int]] = {}
        for c in conns:
            n = got.setdefault(c.topic, [0, 0])
            n[0] += read.get(c.id, 0)
            n[1] += int(c.msgcount)
        short = [f"read {a} of {b} messages on {t}" for t, (a, b) in sorted(got.items()) if a != b]
        if short:
            raise BagError(f"bag {self.path}: corrupt: {'; '.join(short)}")

    def deserialize(self, message: BagMessage) -> Any:
        """The rosbags message object of ``message`` (raises MessageDefinitionError/BagError)."""
        if message.msgtype not in self.typestore.types:
            raise MessageDefinitionError(
                f"bag {self.path}: topic {message.topic}: type {message.msgtype} has no definition"
            )
        store = self.typestore_of(message.topic)
        try:
            return store.deserialize_cdr(message.data, message.msgtype)
        except Exception as exc:
            raise BagError(
                f"bag {self.path}: topic {message.topic}: cannot deserialise {message.msgtype}: {_cause(exc)}"
            ) from exc

    def typestore_of(self, topic: str) -> Typestore:
        """The type store defining ``topic``'s messages: the bag's own definition for a
        sampex_att_msgs type recorded with an older one, else the reader's."""
        return self._own_stores.get(topic, self.typestore)

    def close(self) -> None:
        """Close the bag; safe to call twice."""
        self._close_once(self._reader)


class BagWriter(_BagFile):
    """A new bag being written; use :func:`open_bag_writer` (a context manager)."""

    def __init__(
        self, path: Path | str, *, storage: str = "mcap", typestore: Typestore | None = None
    ) -> None:
        self.path = Path(path)
        self.storage = storage
        self.typestore = typestore if typestore is not None else project_typestore()
        if storage not in STORAGES:
            raise BagError(
                f"bag {self.path}: unknown storage {storage!r} (expected one of {', '.join(STORAGES)})"
            )
        if self.path.exists() or self.path.is_symlink():
            raise BagError(f"bag {self.path}: already exists, not overwriting")
        try:
            self._writer = Writer(self.path, version=Writer.VERSION_LATEST, storage_plugin=STORAGES[storage])
            self._writer.open()
        except Exception as exc:
            raise BagError(f"bag {self.path}: cannot create: {_cause(exc)}") from exc
        self._conns: dict[str, Any] = {}
        self._types: dict[str, str] = {}
        self._counts: dict[str, int] = {}
        self._closed = False

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topics added so far with the number of messages written."""
        return {t: TopicInfo(t, self._types[t], self._counts[t]) for t in sorted(self._conns)}

    def add_topic(
        self, topic: str, msgtype: str, *, msgdef: str | None = None, rihs01: str | None = None
    ) -> None:
        """Declare ``topic`` of type ``msgtype`` (``pkg/msg/Name``).

        The definition and hash come from the type store unless both ``msgdef`` (ros2msg
        text) and ``rihs01`` are given. Adding a topic twice with the same type is a no-op.
        """
        self._check_open()
        if topic in self._conns:
            if self._types[topic] != msgtype:
                raise BagError(
                    f"bag {self.path}: topic {topic} already added as {self._types[topic]}, not {msgtype}"
                )
            return
        if (msgdef is None or rihs01 is None) and msgtype not in self.typestore.types:
            raise MessageDefinitionError(f"bag {self.path}: topic {topic}: type {msgtype} has no definition")
        try:
            if msgdef is not None and rihs01 is not None:
                conn = self._writer.add_connection(topic, msgtype, msgdef=msgdef, rihs01=rihs01)
            else:
                conn = self._writer.add_connection(topic, msgtype, typestore=self.typestore)
        except Exception as exc:
            raise BagError(f"bag {self.path}: cannot add topic {topic} ({msgtype}): {_cause(exc)}") from exc
        self._conns[topic] = conn
        self._types[topic] = msgtype
        self._counts[topic] = 0

    def write(self, topic: str, t_ns: int, data: bytes | bytearray | memoryview | object) -> None:
        """Append one message: CDR bytes, or a rosbags message object of the topic's type."""
        self._check_open()
        conn = self._conns.get(topic)
        if conn is None:
            raise BagError(f"bag {self.path}: topic {topic} was not added")
        if not isinstance(data, (bytes, bytearray, memoryview)):
            try:
                data = self.typestore.serialize_cdr(data, self._types[topic])
            except Exception as exc:
                raise BagError(
                    f"bag {self.path}: topic {topic}: cannot serialise as {self._types[topic]}: {_cause(exc)}"
                ) from exc
        self._writer.write(conn, int(t_ns), data if isinstance(data, bytes) else bytes(data))
        self._counts[topic] += 1

    def write_table(self, table: MessageTable) -> None:
        """Append the messages of ``table`` in its order, as :meth:`write` of each (CDR bytes)
        would; the same bag, an mcap chunk's records made at once
        (:mod:`~sampex_att_ros.io.mcap_chunks`)."""
        self._check_open()
        missing = [name for name in table.names if name not in self._conns]
        if missing:
            raise BagError(f"bag {self.path}: topic {missing[0]} was not added")
        if not mcap_chunks.bulk_writable(self._writer):
            for topic, t, d in zip(table.topics, table.t_ns.tolist(), table.data, strict=True):
                self.write(topic, t, d)
            return
        conns = [self._conns[name] for name in table.names]
        try:
            mcap_chunks.write_table(self._writer, conns, table.topic, table.t_ns, table.data)
        except Exception as exc:
            raise BagError(f"bag {self.path}: cannot write: {_cause(exc)}") from exc
        for name, count in zip(table.names, np.bincount(table.topic, minlength=len(conns)).tolist(),
                               strict=True):
            self._counts[name] += count

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` (strings) in the bag metadata (rosbag2 ``custom_data``)."""
        self._check_open()
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f"bag {self.path}: custom data key and value must be strings, got {key!r}")
        self._writer.set_custom_data(key, value)

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"bag {self.path}: writer is closed")

    def close(self) -> None:
        """Finish the bag (index and metadata.yaml); safe to call twice."""
        self._close_once(self._writer)


def open_bag_reader(path: Path | str, *, typestore: Typestore | None = None) -> BagReader:
    """Open an existing bag (a rosbag2 directory, or a single .mcap/.db3 file)."""
    return BagReader(path, typestore=typestore)


def open_bag_writer(
    path: Path | str, *, storage: str = "mcap", typestore: Typestore | None = None
) -> BagWriter:
    """Create a new bag directory at ``path`` (refuses an existing path)."""
    return BagWriter(path, storage=storage, typestore=typestore)
