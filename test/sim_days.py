"""Simulated days shared by the tests of one process: ``sim_day(scenario, hours)`` simulates a
shipped scenario once (its own seed; ``hours`` None: the scenario's span) and hands every later
caller with the same arguments the same :class:`~sampex_att_ros.sim.engine.SimDay`.

The simulation is deterministic (seeded), so a cached day is the day a fresh call returns.
Its arrays are made read-only, so a caller that would modify a shared day fails instead.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np

from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.scenarios import load_scenario

__all__ = ["sim_day"]


def _freeze(value: Any, seen: set[int]) -> None:
    """Every numpy array reachable from ``value`` (dataclass fields, lists, tuples, dicts) read-only."""
    if id(value) in seen:
        return
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            _freeze(getattr(value, f.name), seen)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _freeze(v, seen)
    elif isinstance(value, dict):
        for v in value.values():
            _freeze(v, seen)


def sim_day(scenario: str, hours: float | None = None) -> SimDay:
    """The shipped scenario ``scenario`` simulated over ``hours`` (None: its whole span), read-only."""
    return _cached(scenario, None if hours is None else float(hours))


@functools.cache
def _cached(scenario: str, hours: float | None) -> SimDay:
    day = simulate(load_scenario(scenario), hours=hours)
    _freeze(day, set())
    return day
