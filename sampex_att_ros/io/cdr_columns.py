"""Whole columns of CDR messages at once: every message of a topic decoded (or encoded) by numpy.

The messages of one topic usually share one byte layout: the same strings (frame ids) and
the same sequence lengths give every field the same offset in every message.  Such a
topic is one numpy structured array (one row a message, one field a leaf of the message
definition), whose dtype :func:`layout` derives from the definition the rosbags type
store holds (``typestore.fielddefs``) and, for the lengths of strings and sequences, from
one message (decoding) or the columns (encoding).  Nothing is typed per message type.

CDR (XCDR1, as rosbags' ``serialize_cdr`` / ``deserialize_cdr``): a 4-byte encapsulation
header (``00 01 00 00``: little-endian CDR), then the fields in definition order, each
primitive aligned to its size (bool/byte 1 ... float64 8) relative to the end of the
header; a string is a uint32 length (bytes + NUL, aligned 4), the bytes and a NUL (no
alignment after); a sequence is a uint32 count (aligned 4), then its elements (a
sequence of primitives aligned to the element size only when not empty); a fixed array
is its elements; a nested message is its fields.  Padding bytes are zero.

Columns are named by dotted paths (``header.stamp.sec``, ``sun_body.x``); a sequence's
count is ``<path>#len``, a string's length ``<path>#len``; the elements of a sequence of
strings or messages are ``<path>[j]...``.  Bools come back as numpy bool, strings as numpy
bytes (``S``) without their NUL.

:func:`decode` refuses (:class:`LayoutMismatchError`) a topic whose messages do not share the
layout of its first one (a message of another size, another string length): the caller
decodes those one by one with rosbags.  A malformed first message (truncated, a length
beyond its end, trailing bytes) raises ``ValueError`` naming the field.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from rosbags.typesys.store import Typestore

__all__ = ["CDR_HEADER_LE", "LEN", "PRIMITIVE_DTYPES", "CdrColumns", "CdrLayout", "LayoutMismatchError",
           "decode", "encode", "layout"]

#: The encapsulation header of little-endian plain CDR, as rosbags writes it.
CDR_HEADER_LE = b"\x00\x01\x00\x00"
#: Suffix of the column holding a string's length (with its NUL) or a sequence's count.
LEN = "#len"
_HEADER = "#cdr"

_NODE_BASE, _NODE_NAME, _NODE_ARRAY, _NODE_SEQUENCE = 1, 2, 3, 4  # rosbags.typesys.base.Nodetype
#: numpy dtype (little-endian) of each CDR primitive type.
PRIMITIVE_DTYPES: dict[str, str] = {
    "bool": "u1", "byte": "u1", "char": "u1", "int8": "i1", "uint8": "u1", "int16": "<i2",
    "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "int64": "<i8", "uint64": "<u8",
    "float32": "<f4", "float64": "<f8",
}
_INDEX = re.compile(r"^(.*)\[(\d+)\]$")


class LayoutMismatchError(ValueError):
    """The messages of a topic do not all share one byte layout (decode them one by one)."""


@dataclass(frozen=True)
class _Leaf:
    path: str
    offset: int  # in the message, encapsulation header included
    dtype: str
    shape: tuple[int, ...]
    kind: str  # "value", "bool", "len", "string"


@dataclass(frozen=True)
class CdrLayout:
    """One message type's byte layout for given string and sequence lengths.

    ``size``: bytes per message (header included); ``dtype``: the structured dtype of one
    message (field per leaf, at its CDR offset, itemsize ``size``); ``lengths``: the
    ``#len`` columns' values, which every message of the layout has.
    """

    msgtype: str
    size: int
    dtype: np.dtype[Any]
    leaves: tuple[_Leaf, ...]
    lengths: dict[str, int]


def _align(pos: int, n: int) -> int:
    return (pos + n - 1) & -n


LengthOf = Callable[[str, str, int], int]  # (path, "string" | "sequence", payload position) -> length


def _walk_fields(store: Typestore, msgtype: str, prefix: str, pos: int, length_of: LengthOf,
                 out: list[_Leaf]) -> int:
    try:
        fields = store.fielddefs[msgtype][1]
    except KeyError:
        raise ValueError(f"type {msgtype}: not in the type store") from None
    for name, desc in fields:
        pos = _walk(store, desc, prefix + name, pos, length_of, out)
    return pos


def _walk(store: Typestore, desc: Any, path: str, pos: int, length_of: LengthOf, out: list[_Leaf]) -> int:
    """Append the leaves of field ``path`` (rosbags field description ``desc``) at payload
    position ``pos``; the position after it."""
    node = int(desc[0])
    if node == _NODE_NAME:
        return _walk_fields(store, desc[1], path + ".", pos, length_of, out)
    if node == _NODE_BASE:
        name = desc[1][0]
        if name == "string":
            pos = _align(pos, 4)
            n = length_of(path, "string", pos)
            if n < 1:
                raise ValueError(f"field {path}: string length {n} (at least the NUL)")
            out.append(_Leaf(path + LEN, pos + 4, "<u4", (), "len"))
            out.append(_Leaf(path, pos + 8, f"S{n}", (), "string"))
            return pos + 4 + n
        if name not in PRIMITIVE_DTYPES:
            raise ValueError(f"field {path}: type {name} has no columnar form")
        size = np.dtype(PRIMITIVE_DTYPES[name]).itemsize
        pos = _align(pos, size)
        out.append(_Leaf(path, pos + 4, PRIMITIVE_DTYPES[name], (), "bool" if name == "bool" else "value"))
        return pos + size
    sub = desc[1][0]
    if node == _NODE_ARRAY:
        count = int(desc[1][1])
    elif node == _NODE_SEQUENCE:
        pos = _align(pos, 4)
        count = length_of(path, "sequence", pos)
        out.append(_Leaf(path + LEN, pos + 4, "<u4", (), "len"))
        pos += 4
    else:
        raise ValueError(f"field {path}: node type {node} has no columnar form")
    if int(sub[0]) == _NODE_BASE and sub[1][0] in PRIMITIVE_DTYPES:
        dt = PRIMITIVE_DTYPES[sub[1][0]]
        size = np.dtype(dt).itemsize
        if count:
            pos = _align(pos, size)
        out.append(_Leaf(path, pos + 4, dt, (count,), "bool" if sub[1][0] == "bool" else "value"))
        return pos + count * size
    for j in range(count):
        pos = _walk(store, sub, f"{path}[{j}]", pos, length_of, out)
    return pos


def _build(store: Typestore, msgtype: str, length_of: LengthOf, itemsize: int | None = None) -> CdrLayout:
    """The layout of ``msgtype`` with the string and sequence lengths ``length_of`` gives;
    ``itemsize`` (default: the end of the last field) the bytes per message."""
    lengths: dict[str, int] = {}

    def recorded(path: str, kind: str, pos: int) -> int:
        lengths[path + LEN] = n = length_of(path, kind, pos)
        return n

    leaves: list[_Leaf] = [_Leaf(_HEADER, 0, "V4", (), "header")]
    end = 4 + _walk_fields(store, msgtype, "", 0, recorded, leaves)
    kept = [leaf for leaf in leaves if leaf.shape != (0,)]
    dtype = np.dtype({"names": [leaf.path for leaf in kept],
                      "formats": [(leaf.dtype, leaf.shape) if leaf.shape else leaf.dtype for leaf in kept],
                      "offsets": [leaf.offset for leaf in kept],
                      "itemsize": max(end, itemsize or 0)})
    return CdrLayout(msgtype, end, dtype, tuple(leaves), lengths)


def layout(store: Typestore, msgtype: str, sample: bytes) -> CdrLayout:
    """The layout of ``msgtype`` messages shaped like ``sample`` (one message's CDR bytes).

    ValueError when ``sample`` is not such a message: not little-endian CDR, a length
    beyond its end, or more than 3 bytes after its last field (rosbags' limit)."""
    if len(sample) < 4 or sample[:2] != CDR_HEADER_LE[:2]:
        raise ValueError(f"{msgtype}: not little-endian CDR (header {sample[:4]!r})")

    def length_of(path: str, kind: str, pos: int) -> int:
        at = 4 + pos
        if at + 4 > len(sample):
            raise ValueError(f"{msgtype}: field {path}: message truncated at byte {at} of {len(sample)}")
        n = int.from_bytes(sample[at:at + 4], "little")
        if at + 4 + n > len(sample):  # every element takes at least one byte
            raise ValueError(f"{msgtype}: field {path}: {kind} length {n} beyond the message "
                             f"({len(sample)} bytes)")
        return n

    out = _build(store, msgtype, length_of, itemsize=len(sample))
    if out.size > len(sample):
        raise ValueError(f"{msgtype}: message truncated: {len(sample)} bytes, its fields need {out.size}")
    if len(sample) - out.size > 3:
        raise ValueError(f"{msgtype}: message of {len(sample)} bytes, its fields take {out.size}")
    return out


def decode(store: Typestore, msgtype: str, messages: Sequence[bytes]) -> CdrColumns:
    """Columns (path -> array, first axis the message) of ``messages`` (CDR bytes of ``msgtype``).

    Raises :class:`LayoutMismatchError` when the messages do not all have the layout of the
    first (decode those with rosbags), ValueError when the first is malformed."""
    n = len(messages)
    if n == 0:
        raise LayoutMismatchError(f"{msgtype}: no messages")
    lay = layout(store, msgtype, messages[0])
    if sys.byteorder != "little":
        raise LayoutMismatchError("columnar decoding needs a little-endian machine")
    buf = b"".join(messages)
    if len(buf) != n * lay.dtype.itemsize:
        raise LayoutMismatchError(f"{msgtype}: messages of different sizes")
    rows = np.frombuffer(buf, dtype=lay.dtype)
    head = np.frombuffer(buf, dtype=np.uint8).reshape(n, lay.dtype.itemsize)[:, :2]
    if not np.all(head == np.frombuffer(CDR_HEADER_LE[:2], dtype=np.uint8)):
        raise LayoutMismatchError(f"{msgtype}: not every message little-endian CDR")
    for path, value in lay.lengths.items():
        if not np.all(rows[path] == value):
            raise LayoutMismatchError(f"{msgtype}: field {path[:-len(LEN)]}: lengths differ between messages")
    return CdrColumns(lay, rows)


class CdrColumns(Mapping[str, Any]):
    """The columns of a block of messages of one layout, each made on first use: a leaf's
    path gives its array (rows: messages); the path of a sequence or array of strings the
    (N, k) array of its strings (str)."""

    def __init__(self, lay: CdrLayout, rows: np.ndarray) -> None:
        self._rows = rows
        self._leaves = {leaf.path: leaf for leaf in lay.leaves if leaf.kind != "header"}
        self._lengths = lay.lengths
        self._made: dict[str, np.ndarray] = {}

    def __getitem__(self, path: str) -> np.ndarray:
        made = self._made.get(path)
        if made is None:
            made = self._made[path] = self._make(path)
        return made

    def _make(self, path: str) -> np.ndarray:
        n = self._rows.shape[0]
        leaf = self._leaves.get(path)
        if leaf is None:
            count = self._lengths.get(path + LEN)
            if count is None:
                raise KeyError(path)
            parts = [self[f"{path}[{j}]"] for j in range(count)]
            if not all(p.dtype.kind == "U" for p in parts):
                raise KeyError(path)
            return np.stack(parts, axis=1) if parts else np.zeros((n, 0), dtype="U1")
        if leaf.shape == (0,):
            empty = np.bool_ if leaf.kind == "bool" else np.dtype(leaf.dtype).newbyteorder("=")
            return np.zeros((n, 0), dtype=empty)
        col: np.ndarray = self._rows[path]
        if leaf.kind == "bool":
            out: np.ndarray = col != 0
            return out
        if leaf.kind == "string":
            return np.char.decode(np.array(col), "utf-8")  # numpy bytes drop the trailing NUL
        return col.astype(np.dtype(leaf.dtype).newbyteorder("="))

    def __iter__(self) -> Iterator[str]:
        return iter(self._leaves)

    def __len__(self) -> int:
        return len(self._leaves)


def _value(columns: Mapping[str, Any], path: str) -> Any:
    """Column ``path``: given directly, or element j of a given sequence column ``base``."""
    if path in columns:
        return columns[path]
    m = _INDEX.match(path)
    if m is not None:
        base = _value(columns, m.group(1))
        j = int(m.group(2))
        if isinstance(base, (str, bytes)) or np.ndim(base) == 0:
            raise KeyError(path)
        arr = base if isinstance(base, (list, tuple)) else np.asarray(base)
        return arr[j] if isinstance(arr, (list, tuple)) or arr.ndim == 1 else arr[:, j]
    raise KeyError(path)


def _constant(msgtype: str, path: str, value: Any) -> Any:
    """The one value of a column every message shares (ValueError naming the field otherwise)."""
    if isinstance(value, (str, bytes, int)):
        return value
    arr = np.asarray(value)
    if arr.ndim == 0:
        return arr.item()
    if arr.ndim != 1 or not arr.size or np.any(arr != arr[0]):
        raise ValueError(f"{msgtype}: field {path}: one value for every message expected")
    return arr[0].item()


def _encoded(value: Any) -> bytes:
    return value if isinstance(value, bytes) else str(value).encode()


def encode(store: Typestore, msgtype: str, columns: Mapping[str, Any], n: int) -> list[bytes]:
    """The CDR bytes of ``n`` messages of ``msgtype`` from ``columns`` (path -> array of n rows,
    or one value for every row: a scalar for a scalar field, a (k,) array for an array or
    sequence field, a ``str`` for a string, a tuple of them for a sequence of strings), byte
    for byte what rosbags' ``serialize_cdr`` gives.

    ValueError (naming the field) for a missing column, a string that differs between
    rows, a value that does not fit its field's type, a column of the wrong shape."""

    def length_of(path: str, kind: str, pos: int) -> int:
        if kind == "sequence" and path + LEN in columns:
            return int(_constant(msgtype, path + LEN, columns[path + LEN]))
        try:
            value = _value(columns, path)
        except KeyError:
            raise ValueError(f"{msgtype}: no column {path}") from None
        if kind == "string":
            return len(_encoded(_constant(msgtype, path, value))) + 1
        if isinstance(value, (list, tuple)):
            return len(value)
        arr = np.asarray(value)
        if arr.ndim == 1:  # one sequence every message shares
            return int(arr.shape[0])
        if arr.ndim != 2 or arr.shape[0] != n:
            raise ValueError(f"{msgtype}: field {path}: expected (k,) or ({n}, k), got shape {arr.shape}")
        return int(arr.shape[1])

    lay = _build(store, msgtype, length_of)
    rows = np.zeros(n, dtype=lay.dtype)
    for leaf in lay.leaves:
        if leaf.shape == (0,):
            continue
        if leaf.kind == "header":
            rows[_HEADER] = np.void(CDR_HEADER_LE)
            continue
        if leaf.kind == "len":
            rows[leaf.path] = lay.lengths[leaf.path]
            continue
        value = _value(columns, leaf.path)
        if leaf.kind == "string":
            rows[leaf.path] = _encoded(_constant(msgtype, leaf.path, value))
            continue
        rows[leaf.path] = _fit(msgtype, leaf, value, n)
    raw = rows.tobytes()
    size = lay.dtype.itemsize
    return [raw[i:i + size] for i in range(0, n * size, size)]


def _fit(msgtype: str, leaf: _Leaf, value: Any, n: int) -> np.ndarray:
    """``value`` as the leaf's dtype for n rows (bools 0/1; integers checked against their range)."""
    arr = np.asarray(value)
    want = (n, *leaf.shape)
    if arr.shape not in (want, leaf.shape, ()):
        raise ValueError(f"{msgtype}: field {leaf.path}: expected shape {want}, got {arr.shape}")
    if leaf.kind == "bool":
        return np.broadcast_to(arr.astype(np.bool_).astype(np.uint8), want)
    dt = np.dtype(leaf.dtype)
    if dt.kind in "iu":
        if arr.dtype.kind == "f":
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{msgtype}: field {leaf.path}: non-finite value for {dt}")
            arr = np.trunc(arr)
        info = np.iinfo(dt)
        if arr.size and (arr.min() < info.min or arr.max() > info.max):
            raise ValueError(f"{msgtype}: field {leaf.path}: value outside {dt} ({arr.min()}..{arr.max()})")
        if arr.dtype.kind == "f":
            arr = arr.astype(np.int64) if info.min < 0 else arr.astype(np.uint64)
    return np.broadcast_to(arr.astype(dt), want)
