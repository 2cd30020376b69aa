"""Helpers for tests that start DDS participants.

Every test that talks DDS uses :func:`ros_env` (a ROS_DOMAIN_ID unique within the run,
across pytest-xdist workers too, and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) and starts
node processes with :class:`NodeProcess`, which runs them in their own session and stops
them with SIGINT to the process group.  :class:`GraphClient` is an rclpy node of the test process
on the same domain (its own context) that calls services and sets parameters, as
``ros2 service call`` and ``ros2 param set`` would; :class:`Probe` runs test/replay_probe.py
(a listener of /clock, /replay/status and /diagnostics, or a fake consumer or publisher).
"""

from __future__ import annotations

import itertools
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from sampex_att_ros.pipeline.node_process import NodeProcess as _NodeProcess

__all__ = ["REPO", "GraphClient", "NodeProcess", "Probe", "next_domain_id", "ros_env", "until"]

REPO = Path(__file__).resolve().parents[1]
PROBE = str(REPO / "test" / "replay_probe.py")


def _worker() -> tuple[int, int]:
    """(index, count) of this pytest-xdist worker (``gw<index>`` of PYTEST_XDIST_WORKER_COUNT);
    (0, 1) in a run without workers."""
    name = os.environ.get("PYTEST_XDIST_WORKER", "")
    if name.startswith("gw") and name[2:].isdigit():
        return int(name[2:]), max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
    return 0, 1


# Domain ids 1-100 (0-101 and 215-232 are safe on Linux): the workers of one run interleave
# (worker w of n takes the run's offset + w, + w + n, + w + 2n, ... mod 100), so no two of
# its tests share a domain; the offset (from the run's id, or the process id without
# workers) keeps two runs on one host apart most of the time.
_WORKER, _WORKERS = _worker()
_RUN_OFFSET = (int(os.environ["PYTEST_XDIST_TESTRUNUID"], 16) if os.environ.get("PYTEST_XDIST_TESTRUNUID")
               else os.getpid()) % 100 // _WORKERS * _WORKERS
_counter = itertools.count()


def next_domain_id() -> int:
    """A ROS_DOMAIN_ID not used by any other test of this run (its worker's next one)."""
    slot = _RUN_OFFSET + _WORKER + _WORKERS * next(_counter)
    return slot % (100 // _WORKERS * _WORKERS) + 1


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
    """The package's node launcher, run from the repository, with a readiness poll for tests
    (a registered estimator's name runs the generic estimator node on it)."""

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


def until(ready: Callable[[], bool], timeout: float = 60.0) -> bool:
    """Poll ``ready()`` until true (for readiness, never for timing)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if ready():
            return True
        time.sleep(0.05)
    return ready()


class Probe:
    """test/replay_probe.py in its own session (stopped with SIGINT like a node)."""

    def __init__(self, mode: str, out: Path, env: dict[str, str], *args: str) -> None:
        self.out = out
        self.proc = NodeProcess("probe", env=env, log_path=out.with_suffix(".log"))
        self.proc.cmd = [sys.executable, PROBE, mode, "--out", str(out), *args]

    def __enter__(self) -> Probe:
        self.proc.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.proc.stop()

    def ready(self) -> bool:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.out.exists() and '"ready"' in self.out.read_text():
                return True
            if not self.proc.running():
                raise AssertionError(self.proc.output)
            time.sleep(0.05)
        return False

    def records(self, kind: str) -> list[dict[str, Any]]:
        rows = [json.loads(x) for x in self.out.read_text().splitlines() if x.strip()]
        return [r for r in rows if r["kind"] == kind]


class GraphClient:
    """``with GraphClient(env) as ros: ros.trigger("/player/pause")``: a node on ``env``'s domain."""

    def __init__(self, env: dict[str, str], name: str = "test_client") -> None:
        self.domain_id = int(env["ROS_DOMAIN_ID"])
        self.name = name

    def __enter__(self) -> GraphClient:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # as ros_env's processes
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=self.domain_id)
        self.node = rclpy.create_node(self.name, context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        import rclpy

        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)

    def _result(self, future: Any, what: str, timeout: float) -> Any:
        return self._query(lambda: future, what, timeout, attempt_s=timeout)

    def _query(self, request: Any, what: str, timeout: float, attempt_s: float = 5.0) -> Any:
        """The answer to a read-only request (``request()`` sends it, returns its future), sent
        again every ``attempt_s`` until ``timeout``: a service whose response writer has not yet
        matched the new client drops the response ("failed to send response (timeout)", a
        discovery race of Fast DDS services), and a list or get can simply be asked again."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            future = request()
            self.executor.spin_until_future_complete(future, timeout_sec=min(attempt_s, max(left, 0.0)))
            if future.done():
                return future.result()
            if time.monotonic() >= deadline:
                raise AssertionError(f"{what}: no answer within {timeout} s")

    def trigger(self, service: str, timeout: float = 30.0) -> tuple[bool, str]:
        """Call std_srvs/srv/Trigger ``service``; (success, message)."""
        from std_srvs.srv import Trigger

        client = self.node.create_client(Trigger, service)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise AssertionError(f"service {service}: not available within {timeout} s")
            answer = self._result(client.call_async(Trigger.Request()), f"service {service}", timeout)
            return bool(answer.success), str(answer.message)
        finally:
            self.node.destroy_client(client)

    def set_parameter(self, node: str, name: str, value: Any, timeout: float = 30.0) -> tuple[bool, str]:
        """Set parameter ``name`` of ``node``; (successful, reason)."""
        from rclpy.parameter import Parameter
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(self.node, node)
        if not client.wait_for_services(timeout_sec=timeout):
            raise AssertionError(f"node {node}: parameter services not available within {timeout} s")
        answer = self._result(client.set_parameters([Parameter(name, value=value)]),
                              f"set {node} {name}", timeout)
        result = answer.results[0]
        return bool(result.successful), str(result.reason)

    def get_parameters(self, node: str, names: list[str], timeout: float = 30.0) -> dict[str, Any]:
        """Values of parameters ``names`` of ``node`` (a full name: namespace included)."""
        from rclpy.parameter import parameter_value_to_python
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(self.node, node)
        if not client.wait_for_services(timeout_sec=timeout):
            raise AssertionError(f"node {node}: parameter services not available within {timeout} s")
        answer = self._query(lambda: client.get_parameters(names), f"get {node} {names}", timeout)
        return {n: parameter_value_to_python(v) for n, v in zip(names, answer.values, strict=True)}

    def list_parameters(self, node: str, timeout: float = 30.0) -> list[str]:
        """Every parameter name of ``node`` (as ``ros2 param list``)."""
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(self.node, node)
        if not client.wait_for_services(timeout_sec=timeout):
            raise AssertionError(f"node {node}: parameter services not available within {timeout} s")
        answer = self._query(client.list_parameters, f"list {node}", timeout)
        return sorted(answer.result.names)
