"""Suite-wide: the collection order, and where the simulated days of sim_days are shared.

Collection order: the modules that hold a ``slow`` test first, then those that
start DDS participants (``ros``), then the rest, each module's tests kept together and in
their own order.  ``--dist loadscope --no-loadscope-reorder`` (tools/test.sh) hands whole
modules to the workers in this order, so the long modules start first and the short ones fill
in at the end, and the workers finish close together instead of one waiting while the other
runs a long module (xdist's own order, most tests first, hands out the few long tests last).
"""

from __future__ import annotations

import os

import pytest
import sim_days


def _rank(items: list[pytest.Item]) -> int:
    """0: a module with a slow test; 1: one with a ros test; 2: any other."""
    if any(item.get_closest_marker("slow") for item in items):
        return 0
    if any(item.get_closest_marker("ros") for item in items):
        return 1
    return 2


def pytest_collection_modifyitems(
    session: pytest.Session, config: pytest.Config, items: list[pytest.Item]
) -> None:
    modules: dict[str, list[pytest.Item]] = {}
    for item in items:
        modules.setdefault(item.nodeid.split("::", 1)[0], []).append(item)
    ordered = sorted(modules.values(), key=_rank)  # stable: collection order within a rank
    items[:] = [item for group in ordered for item in group]


@pytest.fixture(scope="session", autouse=True)
def _sim_days_shared_by_the_workers(tmp_path_factory: pytest.TempPathFactory) -> None:
    """sim_days.sim_day pickles its days where every worker of this run finds them: the parent
    of the workers' own base directories under pytest-xdist, the run's base directory without."""
    base = tmp_path_factory.getbasetemp()
    sim_days.shared_dir = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "sim_days"
