"""Helpers for tests that start DDS participants.

Every test that talks DDS uses :func:`ros_env` (a unique ROS_DOMAIN_ID and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and starts node processes with
:class:`NodeProcess`, which runs them in their own session and stops them with
SIGINT to the process group.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType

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


class NodeProcess:
    """A node (``python -m sampex_att_ros.nodes.<name>``) in its own session.

    ``with NodeProcess("player", ["-p", "bag:=x"], env=env) as proc: ...`` starts it;
    leaving the block sends SIGINT to its process group and waits; ``wait()`` returns
    the exit code and ``output`` holds what it printed (stdout and stderr merged).
    """

    def __init__(
        self,
        node: str,
        ros_args: Sequence[str] = (),
        *,
        env: dict[str, str],
        log_path: Path | None = None,
    ) -> None:
        self.node = node
        self.cmd = [sys.executable, "-m", f"sampex_att_ros.nodes.{node}", "--ros-args", *ros_args]
        self.env = env
        self.log_path = log_path
        self._log = None
        self.proc: subprocess.Popen[bytes] | None = None

    def __enter__(self) -> NodeProcess:
        self.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def start(self) -> None:
        import tempfile

        if self.log_path is None:
            fd, name = tempfile.mkstemp(prefix=f"{self.node}-", suffix=".log")
            os.close(fd)
            self.log_path = Path(name)
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(
            self.cmd, env=self.env, stdout=self._log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True, cwd=str(REPO),
        )

    def wait(self, timeout: float) -> int:
        """Exit code after the process ends by itself within ``timeout`` seconds."""
        assert self.proc is not None
        return self.proc.wait(timeout=timeout)

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout: float = 20.0) -> int | None:
        """SIGINT to the group, then SIGKILL after ``timeout``; returns the exit code."""
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        if self._log is not None:
            self._log.close()
            self._log = None
        return self.proc.returncode

    @property
    def output(self) -> str:
        if self.log_path is None or not self.log_path.exists():
            return ""
        return self.log_path.read_text(errors="replace")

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
