"""Spin-day steps of the ground correction (seed 000 sections 3 and 6), as pure functions.

- :func:`sunline_off_axis_rad`: the bad-quaternion test (section 3: bad quaternions
  "were easily recognized by an isolated jump in the sunline direction to well off the
  spacecraft Y axis"): the modelled sunline rotated into the body by the AS quaternion,
  its angle from +Y.
- :func:`straighten_rs_stamp` / :class:`RsStraightener`: RS stamp jitter (section 3:
  "separations of the time stamps by, e.g., 6, 6, 5, 7, 6, 6 seconds ... one RS set's
  time stamp had to be adjusted by one second to restore the continuous 6-second
  cadence"), without touching "the gradual clock drift" (which shows as a single 5 or
  7 s spacing that the next spacing does not undo).
- :func:`spin_attitude`: the attitude at an RS midpoint (stamp + 3 s) from the two
  quaternions bracketing it: slerp when at most 6 s apart (flag 100, section 3); across
  a longer gap (section 6) the rotation axis between the bracketing quaternions and a
  rate tuned so that whole turns at 0.1053 rad/s plus the residual angle span the gap
  (flag 101; 102 when the axis is more than 2.5 deg off +Y; 103 when more than 1100 s).
- :func:`spin_propagate`: the one-sided rule where a gap has no far side (before the
  first or after the last usable quaternion): the MDF generator's own coast rule,
  "rotating at a constant rate of 0.1053 radians per second about its Y axis from the
  last available quaternion" (section 6), flagged 103 (an unbounded gap).

Quaternions are ``q_gei_body`` (x, y, z, w) tuples, times UTC s, rates rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..kit.quat import Quat, Vec3, angle, dot, q_conj, q_exp, q_log, q_mul, q_slerp, rot_gei_to_body, unit
from .records import FLAG_SPIN_GAP, FLAG_SPIN_GAP_AXIS, FLAG_SPIN_LONG_GAP, FLAG_SPIN_UPDATE

__all__ = [
    "RsStraightener",
    "SpinGap",
    "spin_attitude",
    "spin_gap",
    "spin_propagate",
    "straighten_rs_stamp",
    "sunline_off_axis_rad",
]

TWO_PI = 2.0 * math.pi


def sunline_off_axis_rad(q_gei_body: Quat, sun_gei: Vec3, axis_body: Vec3) -> float:
    """Angle (rad) between the body sunline ``A(q) sun_gei`` and ``axis_body`` (unit)."""
    return angle(rot_gei_to_body(q_gei_body, sun_gei), axis_body)


def straighten_rs_stamp(
    prev_s: float, stamp_s: float, next_s: float, *, period_s: float, tick_s: float, max_off_s: float
) -> float:
    """The straightened stamp of one RS set from its (straightened) predecessor and raw successor.

    ``before = stamp - prev - period`` and ``after = next - stamp - period``: a stamp
    early against both neighbours' cadence (``before <= -tick/2`` and ``after >=
    +tick/2``, e.g. spacings 5, 7) moves later, one late against both moves earlier,
    by the smaller offset in whole ticks; a single uncompensated 5 or 7 s spacing (the
    clock drift crossing a tick) is left alone, and so are spacings off by more than
    ``max_off_s`` (data gaps).
    """
    before = stamp_s - prev_s - period_s
    after = next_s - stamp_s - period_s
    if abs(before) > max_off_s or abs(after) > max_off_s:
        return stamp_s
    half = 0.5 * tick_s
    if before <= -half and after >= half:
        return stamp_s + tick_s * max(1.0, round(min(-before, after) / tick_s))
    if before >= half and after <= -half:
        return stamp_s - tick_s * max(1.0, round(min(before, -after) / tick_s))
    return stamp_s


class RsStraightener:
    """Streaming :func:`straighten_rs_stamp` over RS stamps in increasing order.

    A stamp is final when its successor arrives, or once the stream time ``now_s``
    is more than ``period + max_off`` past it (any later successor would then be a
    gap, which leaves the stamp alone: the same answer as waiting), or at the end.
    :meth:`push` / :meth:`advance` / :meth:`flush` return ``(raw stamp, straightened
    stamp, key)`` of the stamps that became final; ``key`` is the caller's payload.
    """

    def __init__(self, *, period_s: float, tick_s: float, max_off_s: float) -> None:
        self._period = period_s
        self._tick = tick_s
        self._max_off = max_off_s
        self._prev: float | None = None   # straightened predecessor of the held stamp
        self._held: tuple[float, object] | None = None
        self.corrected = 0

    @property
    def held_s(self) -> float | None:
        """Raw stamp waiting for its successor (None if none)."""
        return None if self._held is None else self._held[0]

    def _finish(self, nxt: float | None) -> tuple[float, float, object]:
        assert self._held is not None
        raw, key = self._held
        out = raw
        if self._prev is not None and nxt is not None:
            out = straighten_rs_stamp(self._prev, raw, nxt, period_s=self._period,
                                      tick_s=self._tick, max_off_s=self._max_off)
        if out != raw:
            self.corrected += 1
        self._prev = out
        self._held = None
        return raw, out, key

    def push(self, stamp_s: float, key: object) -> list[tuple[float, float, object]]:
        done = [self._finish(stamp_s)] if self._held is not None else []
        self._held = (stamp_s, key)
        return done

    def advance(self, now_s: float) -> list[tuple[float, float, object]]:
        if self._held is not None and now_s - self._held[0] > self._period + self._max_off:
            return [self._finish(None)]
        return []

    def flush(self) -> list[tuple[float, float, object]]:
        return [self._finish(None)] if self._held is not None else []


@dataclass(frozen=True)
class SpinGap:
    """The rotation across a gap (seed 000 section 6).

    ``axis_body`` unit rotation axis in sampex_body (of the earlier quaternion), oriented
    with the nominal spin sense; ``rate_rps`` the tuned rate (> 0 about that axis);
    ``turns`` the whole turns; ``residual_rad`` the angle beyond them, [0, 2 pi);
    ``axis_off_rad`` the axis' angle from the nominal spin axis.
    """

    axis_body: Vec3
    rate_rps: float
    turns: int
    residual_rad: float
    axis_off_rad: float


def spin_gap(q0: Quat, t0_s: float, q1: Quat, t1_s: float, *, spin_axis_body: Vec3,
             spin_rate_rps: float) -> SpinGap:
    """Axis and tuned rate between ``q0`` at ``t0_s`` and ``q1`` at ``t1_s > t0_s``.

    ``dq = q0^-1 q1`` is the body-frame rotation between them (``R(q1) = R(q0) R(dq)``):
    axis ``a`` and angle ``theta`` in [0, pi]; if ``a`` points against the nominal spin
    axis the same rotation is ``-a`` by ``2 pi - theta``.  The number of whole turns is
    the one that brings ``2 pi k + theta`` closest to ``spin_rate * (t1 - t0)``
    (k >= 0), and the tuned rate is ``(2 pi k + theta) / (t1 - t0)``.
    """
    u = unit(spin_axis_body)
    assert u is not None
    axis, theta = q_log(q_mul(q_conj(q0), q1))
    if theta < 1e-12:
        axis = u
    if dot(axis, u) < 0.0:
        axis = (-axis[0], -axis[1], -axis[2])
        theta = TWO_PI - theta
    dt = t1_s - t0_s
    turns = max(0, round((spin_rate_rps * dt - theta) / TWO_PI))
    rate = (TWO_PI * turns + theta) / dt
    return SpinGap(axis, rate, int(turns), theta, angle(axis, u))


def spin_propagate(q0: Quat, t0_s: float, t_s: float, axis_body: Vec3, rate_rps: float) -> Quat:
    """``q0`` turned by ``rate (t - t0)`` about ``axis_body`` (body frame): ``q0 exp(.)``."""
    th = rate_rps * (t_s - t0_s)
    return q_mul(q0, q_exp((axis_body[0] * th, axis_body[1] * th, axis_body[2] * th)))


def spin_attitude(
    q0: Quat, t0_s: float, q1: Quat, t1_s: float, t_s: float, *, max_update_gap_s: float,
    long_gap_s: float, axis_tol_rad: float, spin_axis_body: Vec3, spin_rate_rps: float,
) -> tuple[Quat, int]:
    """(attitude at ``t_s``, base flag) between bracketing quaternions ``t0 <= t <= t1``.

    ``t1 - t0 <= max_update_gap_s``: slerp, flag 100.  Else :func:`spin_gap` and the
    rotation at the tuned rate from ``q0``: 101, 102 when the axis is more than
    ``axis_tol_rad`` off the spin axis, 103 when ``t1 - t0 > long_gap_s``.
    """
    dt = t1_s - t0_s
    if dt <= max_update_gap_s:
        return q_slerp(q0, q1, (t_s - t0_s) / dt), FLAG_SPIN_UPDATE
    gap = spin_gap(q0, t0_s, q1, t1_s, spin_axis_body=spin_axis_body, spin_rate_rps=spin_rate_rps)
    q = spin_propagate(q0, t0_s, t_s, gap.axis_body, gap.rate_rps)
    if dt > long_gap_s:
        flag = FLAG_SPIN_LONG_GAP
    elif gap.axis_off_rad > axis_tol_rad:
        flag = FLAG_SPIN_GAP_AXIS
    else:
        flag = FLAG_SPIN_GAP
    return q, flag
