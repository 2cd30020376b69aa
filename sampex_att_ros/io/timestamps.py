"""Stamps: float seconds ``t_s`` <-> integer nanoseconds <-> builtin_interfaces/Time.

Time: a stamp is (sec, nanosec), ``t_s`` float64 seconds UTC since 1970.
:func:`t_s_to_stamp` rounds to the nearest nanosecond.  A float64 ``t_s`` of
2026 (~1.8e9 s) has a resolution of 2**-22 s (~0.24 us), so ``t_s -> stamp ->
t_s`` is exact for any ``t_s >= 2**23 s`` (after April 1970), and ``stamp ->
t_s -> stamp`` is exact for the stamps that :func:`t_s_to_stamp` produced (an
arbitrary nanosecond stamp of 2026 is not representable as float64).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.arrays import FloatArray

__all__ = ["NS_PER_S", "ns_to_t_s", "stamp_ns", "stamp_to_t_s", "t_s_to_ns", "t_s_to_stamp"]

NS_PER_S = 1_000_000_000
_INT32_MIN, _INT32_MAX = -(2**31), 2**31 - 1


def t_s_to_ns(t_s: ArrayLike) -> NDArray[np.int64]:
    """Integer nanoseconds since 1970 of float seconds ``t_s`` (any shape), nearest ns.

    Computed as ``floor(t) * 1e9 + rint((t - floor(t)) * 1e9)``: the subtraction is
    exact, and for ``t >= 2**22 s`` the product cannot misround (its exact value is a
    dyadic rational far from a half-integer), so this is the correctly rounded ns.
    Raises ``ValueError`` for non-finite times or a second outside int32
    (``builtin_interfaces/Time.sec``).
    """
    t = np.asarray(t_s, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError(f"t_s: expected finite times, got {t[~np.isfinite(t)].ravel()[:3]}")
    sec = np.floor(t)
    if t.size and (sec.min() < _INT32_MIN or sec.max() > _INT32_MAX):
        raise ValueError(f"t_s: outside the int32 seconds of builtin_interfaces/Time: {t.min()}..{t.max()}")
    ns = np.rint((t - sec) * 1e9).astype(np.int64)
    out: NDArray[np.int64] = sec.astype(np.int64) * NS_PER_S + ns
    return out


def ns_to_t_s(t_ns: ArrayLike) -> FloatArray:
    """Float seconds of integer nanoseconds (any shape): ``sec + nanosec / 1e9``, one rounding."""
    ns = np.asarray(t_ns, dtype=np.int64)
    sec, nsec = np.divmod(ns, NS_PER_S)
    out: FloatArray = sec.astype(np.float64) + nsec.astype(np.float64) / 1e9
    return out


def t_s_to_stamp(t_s: float) -> tuple[int, int]:
    """(sec, nanosec) of ``t_s`` rounded to the nearest ns; nanosec in [0, 1e9)."""
    ns = int(t_s_to_ns(t_s))
    sec, nsec = divmod(ns, NS_PER_S)
    return sec, nsec


def stamp_ns(stamp: Any) -> int:
    """Integer ns of a ``builtin_interfaces/Time`` (rosbags or rclpy)."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def stamp_to_t_s(stamp: Any) -> float:
    """Float seconds of a ``builtin_interfaces/Time`` (inverse of :func:`t_s_to_stamp`)."""
    return float(ns_to_t_s(stamp_ns(stamp)))
