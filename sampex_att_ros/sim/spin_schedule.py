"""Spin-up and spin-down schedules on the Table A1 times (seed 000 Appendix A).

A scenario names a Table A1 row by the day of its first column (``"1996/239"``: the row
whose spin-up started on 1996/239) and a transition (``spin_up`` or ``spin_down``); the
pointing-mode segments come from that row of ``config/spin_table_a1.yaml``
(:func:`sampex_att_ros.io.spin_table_file.load_spin_table`), never from re-typed numbers:

- spin_up: the non-spin mode until the spin-up start (column 1), SPIN_UP with
  ``ramp_s = full spin reached - spin-up start`` (columns 2 - 1), then SPIN;
- spin_down: SPIN until the spin-down start (column 3), SPIN_DOWN with
  ``ramp_s = spin-down complete - spin-down start`` (columns 4 - 3), then the
  non-spin mode.

Segment starts are offsets (s) from the scenario start; a transition that starts
before the span starts the span in its middle phase.  The truth event
KIND_SPIN_TRANSITION spans the Table A1 interval of the transition (value = the row's
0-based index in the table file).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.errors import ScenarioError
from ..core.ground.spin_rates import SpinTable, SpinTransition
from ..core.streams.truth import KIND_SPIN_TRANSITION, SimEvent

__all__ = ["SpinTransitionSpec", "find_row", "spin_transition_events", "table_a1_segments"]

TRANSITIONS = ("spin_up", "spin_down")


@dataclass(frozen=True)
class SpinTransitionSpec:
    """A Table A1 transition used by a scenario: row index, kind, [start_s, end_s] UTC."""

    row_index: int
    row_day: str
    transition: str
    start_s: float
    end_s: float


def _day_label(t_s: float) -> str:
    import time as _time

    tm = _time.gmtime(t_s)
    return f"{tm.tm_year}/{tm.tm_yday:03d}"


def find_row(table: SpinTable, row_day: str) -> tuple[int, SpinTransition]:
    """The row whose spin-up start (first column) falls on ``row_day`` (``YYYY/DDD``)."""
    for i, row in enumerate(table.rows):
        if row.spin_up_start_s is not None and _day_label(row.spin_up_start_s) == row_day:
            return i, row
    known = [_day_label(r.spin_up_start_s) for r in table.rows if r.spin_up_start_s is not None]
    raise ScenarioError(f"Table A1 has no row starting on {row_day!r} (rows: {', '.join(known)})")


def table_a1_segments(
    table: SpinTable,
    *,
    row_day: str,
    transition: str,
    t0_s: float,
    duration_s: float,
    non_spin_mode: str,
    spin_rate_rps: float,
) -> tuple[list[tuple[float, str, dict[str, float]]], SpinTransitionSpec]:
    """Mode segments ``(start offset s, mode name, params)`` of the span and the transition.

    See the module docstring.  Raises ScenarioError naming the row when the row lacks the
    columns the transition needs or the transition does not overlap the span.
    """
    if transition not in TRANSITIONS:
        raise ScenarioError(f"spin transition {transition!r}: expected one of {', '.join(TRANSITIONS)}")
    index, row = find_row(table, row_day)
    if transition == "spin_up":
        a, b = row.spin_up_start_s, row.full_spin_s
    else:
        a, b = row.spin_down_start_s, row.spin_down_complete_s
    if a is None or b is None:
        raise ScenarioError(f"Table A1 row {row_day}: the {transition} times are not known")
    t1 = t0_s + duration_s
    if not (a < t1 and b > t0_s):
        raise ScenarioError(f"Table A1 row {row_day}: {transition} does not overlap the span")
    spin = {"spin_rate_rps": spin_rate_rps}
    ramp = {"ramp_s": b - a, "spin_rate_rps": spin_rate_rps}
    before, during, after = (
        (non_spin_mode, {}), ("spin_up", ramp), ("spin", spin)
    ) if transition == "spin_up" else (("spin", spin), ("spin_down", ramp), (non_spin_mode, {}))
    segs: list[tuple[float, str, dict[str, float]]] = []
    if a > t0_s:
        segs.append((0.0, before[0], dict(before[1])))
    segs.append((max(0.0, a - t0_s), during[0], dict(during[1])))
    if b < t1:
        segs.append((b - t0_s, after[0], dict(after[1])))
    return segs, SpinTransitionSpec(index, row_day, transition, float(a), float(b))


def spin_transition_events(
    specs: tuple[SpinTransitionSpec, ...], *, t0: float, t1: float
) -> list[SimEvent]:
    """One KIND_SPIN_TRANSITION event per transition overlapping [t0, t1) (Table A1 times)."""
    return [
        SimEvent(
            KIND_SPIN_TRANSITION,
            s.start_s,
            s.end_s,
            float(s.row_index),
            f"{s.transition.replace('_', '-')} of Table A1 row {s.row_day} (seed 000 Appendix A)",
        )
        for s in specs
        if s.start_s < t1 and s.end_s > t0
    ]
