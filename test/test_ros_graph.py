"""The graph as a ROS user runs it: two graphs side by side under namespaces, SIGINT to the
player ending the whole graph cleanly, list parameters with values, a launch-written params
file (``!!python/tuple``) accepted."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from replay_bags import make_replay_bag
from ros_helpers import REPO, GraphClient, NodeProcess, Probe, next_domain_id, ros_env, until

from sampex_att_ros.io.sources import open_source, source_summary

pytestmark = pytest.mark.ros

BAG = REPO / "bags" / "default.mcap"


def _replay(out: Path, env: dict[str, str], *extra: str) -> subprocess.Popen[str]:
    # the recording only: the PS-set export and the report of DIR are not what these tests ask about
    cmd = [sys.executable, "-m", "sampex_att_ros", "replay", str(BAG), "--out", str(out),
           "--nodes", "player,acs_triad,ground_correction,recorder", "--no-psset", "--no-report", *extra]
    return subprocess.Popen(cmd, env=env, cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def test_two_graphs_side_by_side_under_namespaces(tmp_path: Path) -> None:
    env = ros_env(next_domain_id())  # one DDS domain for both graphs: only the namespaces separate them
    a = _replay(tmp_path / "a", env, "--namespace", "sat1")
    b = _replay(tmp_path / "b", env, "--namespace", "sat2")
    out_a, _ = a.communicate(timeout=400)
    out_b, _ = b.communicate(timeout=400)
    assert a.returncode == 0, out_a
    assert b.returncode == 0, out_b
    src = source_summary(BAG)
    for d in ("a", "b"):
        got = source_summary(tmp_path / d / "bag")
        for topic, info in src.items():  # every input topic complete, under its own name
            assert got[topic].count == info.count, (d, topic)
        assert got["/acs/attitude"].count > 100
        assert got["/ground/attitude"].count == src["/sampex/ephemeris"].count
        counts = yaml.safe_load((tmp_path / d / "counts.yaml").read_text())["topics"]
        assert all(c["published"] == c["recorded"] for c in counts.values() if c["published"] is not None)


def _recorded(listen: Probe, topic: str) -> int:
    """Messages on ``topic`` the recorder has recorded, by its last /diagnostics (0: none yet)."""
    diags = [d for d in listen.records("diag") if d["name"] == "recorder"]
    return int(diags[-1]["values"].get(f"recorded {topic}", 0)) if diags else 0


def test_sigint_to_the_player_ends_the_graph_cleanly(tmp_path: Path) -> None:
    env = ros_env()
    out = tmp_path / "bag"
    counts = tmp_path / "counts.yaml"
    listen = Probe("listen", tmp_path / "listen.jsonl", env)
    rec = NodeProcess("recorder", ["-p", f"output:={out}", "-p", "bag_time:=header",
                                   "-p", "use_sim_time:=true", "-p", f"counts_file:={counts}"],
                      env=env, log_path=tmp_path / "rec.log")
    acs = NodeProcess("acs_triad", ["-p", "exit_on_finished:=true", "-p", "use_sim_time:=true"],
                      env=env, log_path=tmp_path / "acs.log")
    # rate 20: the bag's 3.5 h last ~10 min, so the SIGINT always falls mid-replay
    play = NodeProcess("player", ["-p", f"bag:={BAG}", "-p", "rate:=20.0",
                                  "-p", "wait_for:=[recorder,acs_triad]"],
                       env=env, log_path=tmp_path / "play.log")
    with listen:
        assert listen.ready()
        with rec, acs, play:
            assert play.wait_for_output("playing at rate", 90), play.output
            # some telemetry and some of the estimator's outputs recorded (the recorder's diagnostics)
            some = until(lambda: _recorded(listen, "/sampex/tam") > 10
                         and _recorded(listen, "/acs/status") > 0, 120)
            assert some, (listen.records("diag")[-1:], rec.output)
            assert play.proc is not None
            os.killpg(play.proc.pid, signal.SIGINT)
            assert play.wait(timeout=30) == 0, play.output
            assert acs.wait(timeout=30) == 0, acs.output
            assert rec.wait(timeout=30) == 0, rec.output
    assert "ABORTED" in play.output and "Traceback" not in rec.output + acs.output + play.output
    with open_source(out) as bag:  # readable, with what was received
        assert bag.topics["/sampex/tam"].count > 10
        assert bag.topics["/sampex/tam"].count < source_summary(BAG)["/sampex/tam"].count
        assert "/acs/status" in bag.topics and bag.topics["/acs/status"].count > 0
    # the estimator's flush after ABORTED is recorded too: every output it published
    doc = yaml.safe_load(counts.read_text())
    assert doc["producers"]["acs_triad"]["finished"], doc["producers"]
    for topic in ("/acs/attitude", "/acs/status"):
        c = doc["topics"][topic]
        assert c["publisher"] == "acs_triad" and c["recorded"] == c["published"], (topic, c)


def test_list_parameters_have_values_and_launch_tuple_files_are_accepted(tmp_path: Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient

    env = ros_env()
    params = tmp_path / "launch_params.yaml"  # what launch_ros writes for a list argument
    params.write_text("/**:\n  ros__parameters:\n    exclude_topics: !!python/tuple\n    - /rosout\n"
                      "    - /clock\n")
    rec = NodeProcess("recorder", ["--params-file", str(params), "-p", f"output:={tmp_path / 'b'}"],
                      env=env, log_path=tmp_path / "rec.log")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    node = rclpy.create_node("param_probe", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        with rec:
            assert rec.wait_for_output("recording to", 60), rec.output
            client = AsyncParameterClient(node, "recorder")
            assert client.wait_for_services(timeout_sec=30)
            names_f = client.list_parameters()
            executor.spin_until_future_complete(names_f, timeout_sec=30)
            names = list(names_f.result().result.names)
            assert {"topics", "exclude_topics", "output"} <= set(names)
            got_f = client.get_parameters(names)
            executor.spin_until_future_complete(got_f, timeout_sec=30)
            got = got_f.result().values
            values = {n: parameter_value_to_python(v) for n, v in zip(names, got, strict=True)}
            assert values["topics"] == [] and values["exclude_topics"] == ["/rosout", "/clock"]
            assert all(v.type != 0 for v in got_f.result().values)  # every one set (not NOT_SET)
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    assert rec.proc is not None and rec.proc.returncode == 0, rec.output


def test_a_consumer_that_leaves_is_noticed_at_once(tmp_path: Path) -> None:
    # 42,000 messages: at rate 0 (~10,000 msg/s) the player is still publishing, flow-controlled
    # against the recorder, when the recorder dies
    bag = tmp_path / "in"
    make_replay_bag(bag, n_per_topic=6000, seed=9)
    env = ros_env()
    rec = NodeProcess("recorder", ["-p", f"output:={tmp_path / 'rec'}", "-p", "bag_time:=header"],
                      env=env, log_path=tmp_path / "rec.log")
    play = NodeProcess("player", ["-p", f"bag:={bag}", "-p", "rate:=0.0", "-p", "wait_for:=[recorder]",
                                  "-p", "consumer_timeout_s:=2.0", "-p", "stall_timeout_s:=60.0"],
                       env=env, log_path=tmp_path / "play.log")
    with rec, play:
        assert play.wait_for_output("playing at rate", 90), play.output
        assert rec.proc is not None
        os.killpg(rec.proc.pid, signal.SIGKILL)  # the recorder dies without a word
        t0 = time.monotonic()
        code = play.wait(timeout=60)
        waited = time.monotonic() - t0
    assert code == 1, play.output
    assert "consumer recorder left the graph" in play.output, play.output
    assert waited < 30.0, (waited, play.output)  # noticed long before stall_timeout_s (60 s)


def test_shipped_params_files_apply_under_a_namespace(tmp_path: Path) -> None:
    """config/*.yaml are keyed /**/<node>: a node moved into a namespace still takes its file
    (the player's wait_for, which differs from the code default, shows it)."""
    from sampex_att_ros.io.registry import BUILTIN

    env = ros_env()
    play = NodeProcess("player", ["-r", "__ns:=/satx", "--params-file", str(REPO / "config" / "player.yaml"),
                                  "-p", f"bag:={BAG}", "-p", "startup_timeout_s:=0.0"],
                       env=env, log_path=tmp_path / "play.log")
    with play, GraphClient(env) as ros:
        assert play.wait_for_output("waiting to start", 60), play.output
        got = ros.get_parameters("/satx/player", ["wait_for", "window"])
        assert sorted(got["wait_for"]) == sorted(["recorder", *BUILTIN]), got


#: How each node is started so that it stays up (the player paused, waiting for nobody).
_NODE_ARGS = {
    "player": ["-p", f"bag:={BAG}", "-p", "start_paused:=true", "-p", "wait_for:=[]"],
    "recorder": [],
    "acs_triad": [], "rtsf": [], "ground_correction": [],
}


@dataclass
class _RoundTrip:
    """One node's ``ros2 param list/get``, its dump, and its values when started from the dump."""

    names: list[str]
    values: dict[str, Any]
    got: dict[str, Any]
    first: NodeProcess
    again: NodeProcess


def _params_of_every_node(run: Callable[[str, NodeProcess], dict[str, Any]],
                          nodes: dict[str, NodeProcess]) -> dict[str, dict[str, Any]]:
    """``run(name, node)`` for every node, with all of them up at once (each on its own domain)."""
    with contextlib.ExitStack() as up:
        for node in nodes.values():
            up.enter_context(node)
        return {name: run(name, node) for name, node in nodes.items()}


@pytest.fixture(scope="module")
def round_trips(tmp_path_factory: pytest.TempPathFactory) -> dict[str, _RoundTrip]:
    """Every node of _NODE_ARGS started at once, each on a DDS domain of its own: its parameter
    names and values, a dump of them, and the values it reports when started from that dump
    (the nodes again all at once): the start-ups overlap instead of following each other."""
    tmp = tmp_path_factory.mktemp("param_round_trip")
    envs = {name: ros_env() for name in _NODE_ARGS}
    first = {name: NodeProcess(name, [*_NODE_ARGS[name],
                                      *(["-p", f"output:={tmp / 'bag1'}"] if name == "recorder" else [])],
                               env=envs[name], log_path=tmp / f"{name}.first.log") for name in _NODE_ARGS}

    def list_and_get(name: str, node: NodeProcess) -> dict[str, Any]:
        with GraphClient(envs[name]) as ros:
            names = ros.list_parameters(f"/{name}")
            return {"names": names, "values": ros.get_parameters(f"/{name}", names)}

    listed = _params_of_every_node(list_and_get, first)
    again: dict[str, NodeProcess] = {}
    for name, seen in listed.items():
        values = dict(seen["values"])
        if name == "recorder":
            values["output"] = str(tmp / "bag2")  # a new bag: the dump's would exist
        dump = tmp / f"{name}.dump.yaml"
        dump.write_text(yaml.safe_dump({f"/{name}": {"ros__parameters": values}}))
        seen["dumped"] = values
        again[name] = NodeProcess(name, ["--params-file", str(dump)], env=envs[name],
                                  log_path=tmp / f"{name}.again.log")

    def get(name: str, node: NodeProcess) -> dict[str, Any]:
        with GraphClient(envs[name]) as ros:
            return ros.get_parameters(f"/{name}", listed[name]["names"])

    got = _params_of_every_node(get, again)
    return {name: _RoundTrip(names=seen["names"], values=seen["dumped"], got=got[name], first=first[name],
                             again=again[name]) for name, seen in listed.items()}


@pytest.mark.parametrize("name", sorted(_NODE_ARGS))
def test_param_list_get_dump_round_trip_on_every_node(round_trips: dict[str, _RoundTrip], name: str) -> None:
    """As ``ros2 param list/get/dump``: every parameter has a value (list parameters included),
    and a dump of them is a params file the node starts from with the same values."""
    trip = round_trips[name]
    first, again, names, values = trip.first, trip.again, trip.names, trip.values
    assert first.proc is not None and first.proc.returncode == 0, first.output
    assert names and all(v is not None for v in values.values()), values  # none NOT_SET, lists included
    if name != "acs_triad":  # every other node has list parameters (topics, vectors)
        assert any(isinstance(v, list) for v in values.values()), values
    assert again.proc is not None and again.proc.returncode == 0, again.output
    assert trip.got == values
