"""MCAP message records read and written a chunk at a time, through rosbags' mcap storage.

rosbags' mcap reader and writer handle one message per call: the reader parses every
record through a BytesIO and merges the chunks with a heap; the writer makes a BytesIO and
nine small writes per record.  For a day of telemetry (~10^5 messages) that per-message
work is most of the cost of copying a bag.  Here the records of a chunk are located and
made with numpy, while rosbags keeps doing the rest: opening the files, reading the
summary and index (its ``chunks``, ``connections``), decompressing and checking a chunk
(its ``decompress``), closing a chunk (its ``close_chunk``: the Chunk, MessageIndex and
ChunkIndex records, from the pending chunk's index that :func:`write_table` fills), the
summary and metadata.yaml.

* :func:`read_table`: the messages rosbags' ``Reader.messages`` yields, in its order (file
  after file; in a file log time, then chunk start offset, then record order), found
  through each chunk's message index (MCAP MessageIndex records: log time and offset of
  every message of a channel); every indexed record is checked (a message record of that
  channel and log time, inside its chunk), else ``ReaderError`` (rosbags' class).
* :func:`write_table`: what ``Writer.write`` per message gives, byte for byte: each
  record ``05 | len u64 | channel u16 | sequence 0 u32 | log time u64 | publish time u64 |
  data``, a chunk closed once it holds more than 2**20 bytes.

Both apply only to what rosbags' mcap storage holds without per-message compression
(:func:`bulk_readable`, :func:`bulk_writable`); other bags take rosbags' iterator and
``write``.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import chain
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rosbags.interfaces import Connection
from rosbags.rosbag2 import Reader, Writer
from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.storage_mcap import McapReader, McapWriter, decompress

__all__ = ["bulk_readable", "bulk_writable", "read_table", "write_table"]

#: Message record head: opcode 0x05, record length, channel id, sequence, log time, publish time.
_MESSAGE = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                     ("log_time", "<u8"), ("publish_time", "<u8")])
_OP_MESSAGE = 0x05
_OP_MESSAGE_INDEX = 0x07
_RECORD_HEAD = 9  # opcode + uint64 length
_MESSAGE_HEAD = _MESSAGE.itemsize - _RECORD_HEAD  # channel id .. publish time (22 bytes)
_INDEX_HEAD = _RECORD_HEAD + 2 + 4  # MessageIndex: record head, channel id, byte length of its pairs
#: rosbags' McapWriter closes its pending chunk once it holds more than this many bytes.
_CHUNK_BYTES = 2**20
_CHUNK_CRC_AT = 9 + 24  # chunk record: opcode, length, start, end, uncompressed size, then crc
_CHUNK_DATA_AT = 9 + 40  # ... crc, compression string length, then the string and the data length


def _storages(reader: Reader) -> list[Any]:
    storage = reader.storage
    return list(getattr(storage, "storages", [storage]))


def bulk_readable(reader: Reader) -> bool:
    """True when every file of the open ``reader`` is indexed mcap without per-message compression."""
    if reader.compression_mode == "message":
        return False
    storages = _storages(reader)
    return bool(storages) and all(isinstance(s, McapReader) and (s.chunks or not s.connections)
                                  for s in storages)


def read_table(
    reader: Reader, connections: Sequence[Connection],
) -> tuple[NDArray[np.int64], NDArray[np.int64], list[bytes]]:
    """Every message of ``connections`` as columns: its connection (index into
    ``connections``), log time (ns), CDR bytes, in the order of ``reader.messages(connections)``;
    ``reader`` :func:`bulk_readable`."""
    which: list[NDArray[np.int64]] = []
    times: list[NDArray[np.int64]] = []
    data: list[bytes] = []
    for storage in _storages(reader):
        wanted = {  # storage channel -> index of the connection (rosbags' matching)
            x.id: k for x in storage.connections
            if (k := next((k for k, y in enumerate(connections)
                           if y.topic == x.topic and y.msgtype == x.msgtype and y.ext == x.ext
                           and (not x.digest or not y.digest or y.digest == x.digest)), None)) is not None
        }
        if wanted:
            w, t, d = _file_table(storage, wanted)
            which.append(w)
            times.append(t)
            data += d
    empty = np.zeros(0, dtype=np.int64)
    return (np.concatenate(which) if which else empty), (np.concatenate(times) if times else empty), data


def _file_table(storage: McapReader, wanted: dict[int, int]
                ) -> tuple[NDArray[np.int64], NDArray[np.int64], list[bytes]]:
    """(connection index, log time, CDR bytes) of the messages of the channels ``wanted``
    (channel id -> connection index) in one file."""
    bio = storage.bio
    assert bio is not None
    keys: list[tuple[NDArray[np.int64], ...]] = []  # (log time, chunk offset, record offset, channel)
    data: list[bytes] = []
    for chunk in storage.chunks:
        index = {cid: at for cid, at in chunk.message_index_offsets.items() if cid in wanted}
        if not any(chunk.channel_count.get(cid, 0) for cid in index):
            continue
        bio.seek(chunk.chunk_start_offset + _CHUNK_CRC_AT)
        crc = int.from_bytes(bio.read(4), "little")
        bio.seek(chunk.chunk_start_offset + _CHUNK_DATA_AT + len(chunk.compression))
        compressed = bio.read(chunk.compressed_size)
        if len(compressed) != chunk.compressed_size:
            raise ReaderError(f"Truncated chunk at offset {chunk.chunk_start_offset}: expected "
                              f"{chunk.compressed_size} bytes, got {len(compressed)}.")
        raw = decompress(compressed, chunk.compression, chunk.uncompressed_size, crc)
        cid, t_ns, offset = _indexed(bio, chunk.chunk_start_offset, index)
        head = _heads(raw, offset, chunk.chunk_start_offset)
        start = offset + _MESSAGE.itemsize
        end = offset + _RECORD_HEAD + head["length"].astype(np.int64)
        if (np.any(head["op"] != _OP_MESSAGE) or np.any(head["channel"] != cid)
                or np.any(head["log_time"].astype(np.int64) != t_ns) or np.any(end > len(raw))
                or np.any(end < start)):
            raise ReaderError(f"Chunk at offset {chunk.chunk_start_offset}: its message index does not "
                              "match its records.")
        keys.append((t_ns, np.full(t_ns.shape[0], chunk.chunk_start_offset, dtype=np.int64), offset, cid))
        data += [raw[a:b] for a, b in zip(start.tolist(), end.tolist(), strict=True)]
    if not keys:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), []
    t_all, chunk_at, offset, cid = (np.concatenate([k[j] for k in keys]) for j in range(4))
    order = np.lexsort((offset, chunk_at, t_all))
    to_connection = np.zeros(max(wanted) + 1, dtype=np.int64)
    to_connection[list(wanted)] = list(wanted.values())
    return to_connection[cid[order]], t_all[order], [data[i] for i in order.tolist()]


def _indexed(bio: Any, chunk_at: int, index: dict[int, int]
             ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """(channel, log time, offset in the chunk's records) of the indexed messages of the channels
    ``index`` (channel -> file offset of its MessageIndex record)."""
    cids, times, offsets = [], [], []
    for cid, at in index.items():
        bio.seek(at)
        head = bio.read(_INDEX_HEAD)
        if (len(head) != _INDEX_HEAD or head[0] != _OP_MESSAGE_INDEX
                or int.from_bytes(head[9:11], "little") != cid):
            raise ReaderError(f"Chunk at offset {chunk_at}: bad message index record at offset {at}.")
        nbytes = int.from_bytes(head[11:15], "little")
        pairs = bio.read(nbytes)
        if len(pairs) != nbytes or nbytes % 16:
            raise ReaderError(f"Chunk at offset {chunk_at}: truncated message index at offset {at}.")
        tv = np.frombuffer(pairs, dtype="<u8").reshape(-1, 2).astype(np.int64)
        cids.append(np.full(tv.shape[0], cid, dtype=np.int64))
        times.append(tv[:, 0])
        offsets.append(tv[:, 1])
    return np.concatenate(cids), np.concatenate(times), np.concatenate(offsets)


def _heads(raw: bytes, offset: NDArray[np.int64], chunk_at: int) -> NDArray[Any]:
    """The message record heads at ``offset`` in the chunk records ``raw``."""
    if offset.size and (offset.min() < 0 or offset.max() + _MESSAGE.itemsize > len(raw)):
        raise ReaderError(f"Chunk at offset {chunk_at}: a message index offset outside the chunk.")
    buf = np.frombuffer(raw, dtype=np.uint8)
    rows = buf[offset[:, None] + np.arange(_MESSAGE.itemsize)]
    return np.ascontiguousarray(rows).view(_MESSAGE).reshape(-1)


def bulk_writable(writer: Writer) -> bool:
    """True when the open ``writer`` writes mcap without per-message compression."""
    return isinstance(writer.storage, McapWriter) and writer.compression_mode != CompressionMode.MESSAGE


def write_table(writer: Writer, connections: Sequence[Connection], which: NDArray[np.int64],
                t_ns: NDArray[np.int64], data: Sequence[bytes]) -> None:
    """``writer.write(connections[which[i]], t_ns[i], data[i])`` for every i in order (the same
    file bytes), a chunk's records made at once; ``writer`` :func:`bulk_writable`, every
    connection one of its own."""
    storage = writer.storage
    assert isinstance(storage, McapWriter)
    for conn in connections:
        if conn not in writer.connections:
            raise ValueError(f"Tried to write to unknown connection {conn!r}.")
    n = len(data)
    t = np.asarray(t_ns, dtype=np.int64)
    if not n == t.shape[0] == which.shape[0]:
        raise ValueError(f"{which.shape[0]} connections, {t.shape[0]} times, {n} messages")
    if n == 0:
        return
    cid = np.array([c.id for c in connections], dtype=np.int64)[which]
    size = np.fromiter(map(len, data), dtype=np.int64, count=n)
    head = np.zeros(n, dtype=_MESSAGE)
    head["op"] = _OP_MESSAGE
    head["length"] = _MESSAGE_HEAD + size
    head["channel"] = cid
    head["log_time"] = head["publish_time"] = t
    heads = head.tobytes()
    width = _MESSAGE.itemsize
    end = np.cumsum(size + width)  # bytes of the records 0..i
    lo = 0
    while lo < n:
        chunk = storage.chunk
        base = chunk.bio.tell()
        before = int(end[lo - 1]) if lo else 0
        # rosbags closes the chunk after the first message that takes it past _CHUNK_BYTES
        hi = int(np.searchsorted(end, before + _CHUNK_BYTES - base, side="right")) + 1
        hi = min(max(hi, lo + 1), n)
        offset = base + np.concatenate([[0], end[lo:hi - 1] - before])
        tl = t[lo:hi]
        cl = cid[lo:hi]
        channels, seen_at = np.unique(cl, return_index=True)
        new = [c for c in channels[np.argsort(seen_at)].tolist() if c not in chunk.msgs]
        chunk.bio.write(b"".join(chain.from_iterable(
            zip([heads[i * width:(i + 1) * width] for i in range(lo, hi)], data[lo:hi], strict=True))))
        chunk.message_start_time = min(chunk.message_start_time, int(tl.min()))
        chunk.message_end_time = max(chunk.message_end_time, int(tl.max()))
        # rosbags indexes a chunk's channels in order of appearance, each's messages in order
        index = {c: np.array(chunk.msgs[c], dtype=np.int64).reshape(-1, 2) for c in [*chunk.msgs, *new]}
        for c in index:
            mask = cl == c
            index[c] = np.concatenate([index[c], np.stack([tl[mask], offset[mask]], axis=1)])
        for c in new:
            chunk.msgs[c] = []
        for c, pairs in index.items():
            chunk.msgs[c][:] = [(t_c, at) for t_c, at in pairs.tolist()]
        if chunk.bio.tell() > _CHUNK_BYTES:
            storage.close_chunk()  # rosbags' own: the Chunk, MessageIndex and ChunkIndex records
        lo = hi
    t_first, t_last = int(t.min()), int(t.max())
    storage.message_start_time = min(storage.message_start_time, t_first)
    storage.message_end_time = max(storage.message_end_time, t_last)
    writer.min_timestamp = min(writer.min_timestamp, t_first)
    writer.max_timestamp = max(writer.max_timestamp, t_last)
    for c, count in zip(*np.unique(cid, return_counts=True), strict=True):
        storage.channel_stats[int(c)] += int(count)
        writer.counts[int(c)] += int(count)
