"""A node process of this package, in its own session, stopped by SIGINT to its group.

``python -m sampex_att_ros.nodes.<name> --ros-args ...`` with stdout and stderr
merged into a log file. Used by :mod:`sampex_att_ros.pipeline.replay` and by the tests (DESIGN
section 9: start node processes with their own session and stop them with SIGINT
to the process group).
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType
from typing import IO

from ..io.registry import estimator_names

__all__ = ["NodeProcess"]


class NodeProcess:
    """``with NodeProcess("player", ["-p", "bag:=x"], env=env) as p: ...`` runs the node.

    ``module`` and ``args`` (before ``--ros-args``) select what runs; by default
    ``sampex_att_ros.nodes.<node>``, and for an estimator of the registry the generic
    estimator node running it (``sampex_att_ros.nodes.estimator <node>``).

    Leaving the block (or :meth:`stop`) sends SIGINT to the process group, waits, and
    SIGKILLs after ``timeout``; :attr:`output` is what the node printed.
    """

    def __init__(
        self,
        node: str,
        ros_args: Sequence[str] = (),
        *,
        env: dict[str, str],
        log_path: Path | None = None,
        cwd: Path | None = None,
        module: str | None = None,
        args: Sequence[str] = (),
    ) -> None:
        self.node = node
        if module is None and node in estimator_names():
            module, args = "sampex_att_ros.nodes.estimator", [node]
        module = module or f"sampex_att_ros.nodes.{node}"
        self.cmd = [sys.executable, "-m", module, *args, "--ros-args", *ros_args]
        self.env = env
        self.log_path = log_path
        self.cwd = cwd
        self._log: IO[bytes] | None = None
        self.proc: subprocess.Popen[bytes] | None = None

    def __enter__(self) -> NodeProcess:
        self.start()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()

    def start(self) -> None:
        if self.log_path is None:
            fd, name = tempfile.mkstemp(prefix=f"{self.node}-", suffix=".log")
            os.close(fd)
            self.log_path = Path(name)
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(
            self.cmd, env=self.env, stdout=self._log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True,
            cwd=None if self.cwd is None else str(self.cwd),
        )

    def poll(self) -> int | None:
        """Exit code, or None while running."""
        return None if self.proc is None else self.proc.poll()

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def wait(self, timeout: float) -> int:
        """Exit code after the process ends by itself within ``timeout`` seconds."""
        assert self.proc is not None
        return self.proc.wait(timeout=timeout)

    def stop(self, timeout: float = 15.0) -> int | None:
        """SIGINT to the group, SIGKILL after ``timeout``; returns the exit code."""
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

    def tail(self, n: int = 8) -> str:
        """The last ``n`` lines of the output, indented."""
        return "\n".join("    " + line for line in self.output.splitlines()[-n:])

