"""Simulated days shared by the tests of one run: ``sim_day(scenario, hours)`` simulates a
shipped scenario once (its own seed; ``hours`` None: the scenario's span) and hands every later
caller with the same arguments the same :class:`~sampex_att_ros.sim.engine.SimDay`.

The simulation is deterministic (seeded), so a shared day is the day a fresh call returns.
Within a process the day is kept in memory; with :data:`shared_dir` set (test/conftest.py sets
it to a directory of the run that every pytest-xdist worker sees) the first worker to ask
simulates it and pickles it there while the others wait on a lock, then load it.  Its arrays
are made read-only, so a caller that would modify a shared day fails instead.
"""

from __future__ import annotations

import dataclasses
import fcntl
import functools
import os
import pickle
from pathlib import Path
from typing import Any

import numpy as np

from sampex_att_ros.sim.engine import SimDay, simulate
from sampex_att_ros.sim.scenarios import load_scenario

__all__ = ["shared_dir", "sim_day"]

#: Directory of the pickled days shared by the workers of a run (None: this process only).
shared_dir: Path | None = None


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


def _simulate(scenario: str, hours: float | None) -> SimDay:
    if shared_dir is None:
        return simulate(load_scenario(scenario), hours=hours)
    shared_dir.mkdir(parents=True, exist_ok=True)
    path = shared_dir / f"{scenario}_{'all' if hours is None else repr(hours)}.pickle"
    with (shared_dir / f"{path.name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if path.exists():
            day: SimDay = pickle.loads(path.read_bytes())
            return day
        day = simulate(load_scenario(scenario), hours=hours)
        partial = path.with_suffix(".partial")
        partial.write_bytes(pickle.dumps(day, protocol=pickle.HIGHEST_PROTOCOL))
        os.replace(partial, path)
        return day


@functools.cache
def _cached(scenario: str, hours: float | None) -> SimDay:
    day = _simulate(scenario, hours)
    _freeze(day, set())
    return day
