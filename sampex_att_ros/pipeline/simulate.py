"""A simulated telemetry span written to a bag and MDF tables (``sampex-att simulate``)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import MdfError
from ..io.mdf import write_mdf
from ..io.telemetry_bag import write_telemetry_bag
from ..io.telemetry_streams import TelemetryStreams
from ..sim.engine import SimDay, simulate
from ..sim.scenarios import Scenario, load_scenario
from .process import refuse_existing, remove_path

__all__ = ["SimulatedSpan", "simulate_to_bag"]


@dataclass(frozen=True)
class SimulatedSpan:
    """What :func:`simulate_to_bag` made: the scenario and its simulated day, the message count
    per topic of the bag, the MDF files written, and wall times (s) of the whole run and of
    the simulation alone."""

    scenario: Scenario
    day: SimDay
    counts: dict[str, int]
    mdf_files: list[Path]
    elapsed_s: float
    simulation_s: float


def _prepare_mdf_dir(mdf: Path) -> Path | None:
    """Check (and create) the MDF directory before anything runs.

    Returns the topmost directory created here (to remove on failure), or None.
    """
    if mdf.is_symlink() and not mdf.exists():
        raise MdfError(f"MDF directory {mdf}: is a dangling symbolic link")
    if mdf.exists():
        if not mdf.is_dir():
            raise MdfError(f"MDF directory {mdf}: exists and is not a directory")
        if any(mdf.iterdir()):
            raise MdfError(f"MDF directory {mdf}: already exists and is not empty, not overwriting")
        return None
    top = mdf
    while not top.parent.exists() and top.parent != top:
        top = top.parent
    try:
        mdf.mkdir(parents=True)
    except OSError as exc:
        raise MdfError(f"MDF directory {mdf}: cannot create it: {exc.strerror or exc}") from exc
    return top


def simulate_to_bag(
    scenario_name: str | Path,
    out: Path,
    *,
    seed: int | None = None,
    hours: float | None = None,
    mdf: Path | None = None,
    storage: str = "mcap",
) -> SimulatedSpan:
    """Simulate the scenario ``scenario_name`` (name or YAML file,
    :func:`sampex_att_ros.sim.engine.simulate`) and write every stream of the contract to the
    bag ``out`` (``storage`` mcap or sqlite3) and, with ``mdf``, the MDF-style set tables there.

    ``seed`` None: the scenario's; ``hours`` None: the whole scenario, else its first hours.
    An existing bag, or an MDF directory that is not a directory, is not empty or cannot be
    created, is refused before anything runs (errors start with "bag ..." / "MDF directory
    ..."); if writing fails half way, the bag and the MDF directory created here are removed.
    """
    refuse_existing(out)
    scenario = load_scenario(scenario_name)
    mdf_created = _prepare_mdf_dir(mdf) if mdf is not None else None
    try:
        t0 = time.perf_counter()
        day = simulate(scenario, seed=seed, hours=hours)
        t_sim = time.perf_counter() - t0
        streams = TelemetryStreams.from_sim_day(day)
        tam_noise = getattr(getattr(scenario.sensors, "tam", None), "noise_T", None)
        counts = write_telemetry_bag(out, streams, storage=storage, tam_noise_T=tam_noise)
        mdf_files: list[Path] = []
        if mdf is not None:
            try:
                mdf_files = write_mdf(mdf, streams)
            except OSError as exc:
                raise MdfError(f"MDF directory {mdf}: cannot write the tables: {exc}") from exc
        elapsed = time.perf_counter() - t0
    except BaseException:
        remove_path(out)
        if mdf_created is not None:
            remove_path(mdf_created)
        raise
    return SimulatedSpan(scenario=scenario, day=day, counts=counts, mdf_files=mdf_files,
                         elapsed_s=elapsed, simulation_s=t_sim)
