"""Helpers for tests that start DDS participants.

Every test that talks DDS uses :func:`ros_env` (a unique ROS_DOMAIN_ID and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and starts node processes with
:class:`NodeProcess`, which runs them in their own session and stops them with
SIGINT to the process group.
"""

from __future__ import annotations

import itertools
import os
import time
from collections.abc import Sequence
from pathlib import Path

from sampex_att_ros.commands.node_process import NodeProcess as _NodeProcess

__all__ = ["REPO", "NodeProcess", "next_domain_id", "ros_env"]

REPO = Path(__file__).resolve().parents[1]
# Domain ids 0-101 and 215-232 are safe on Linux; each pytest worker takes its own block.
_counter = itertools.count(10 + (os.getpid() % 8) * 10)


def next_domain_id() -> int:
    """A ROS_DOMAIN_ID not used by any other test of this run."""
    return next(_counter) % 100 + 1


def ros_env(domain_id: int | None = None) -> dict[str, str]:
    """Environment for a node process: isolated domain, localhost discovery, repo importable."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(next_domain_id() if domain_id is None else domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["PYTHONUNBUFFERED"] = "1"
    return env


class NodeProcess(_NodeProcess):
    """The package's node launcher, run from the repository, with a readiness poll for tests."""

    def __init__(
        self,
        node: str,
        ros_args: Sequence[str] = (),
        *,
        env: dict[str, str],
        log_path: Path | None = None,
    ) -> None:
        super().__init__(node, ros_args, env=env, log_path=log_path, cwd=REPO)

    def stop(self, timeout: float = 20.0) -> int | None:
        return super().stop(timeout)

    def wait_for_output(self, text: str, timeout: float) -> bool:
        """True once ``text`` appears in the output (polls; for readiness, not for timing)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.output:
                return True
            if not self.running():
                return text in self.output
            time.sleep(0.05)
        return False
