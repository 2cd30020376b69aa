"""The installed layout: console scripts, ros2-run launchers, ament index marker.

These check the non-editable install that `make test` (tools/setup.sh) puts into the venv.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from ros_helpers import ros_env

from sampex_att_ros.io.registry import BUILTIN

PREFIX = Path(sys.prefix)
# every registered estimator is a node; `estimator NAME` is the generic one
NODES = ("player", "recorder", *BUILTIN, "estimator")
HINT = "the package is not installed into this interpreter's prefix; run `make test` (it runs tools/setup.sh)"


def _require(path: Path) -> Path:
    if not path.exists():
        pytest.fail(f"{path} missing: {HINT}")
    return path


@pytest.mark.parametrize("script", [*NODES, "sampex-att"])
def test_console_scripts_exist(script: str) -> None:
    path = _require(PREFIX / "bin" / script)
    assert os.access(path, os.X_OK), f"{path} is not executable"


@pytest.mark.parametrize("node", NODES)
def test_ros2_run_launchers_exist(node: str) -> None:
    path = _require(PREFIX / "lib" / "sampex_att_ros" / node)
    assert path.is_file() and os.access(path, os.X_OK), f"{path} is not an executable file"


@pytest.mark.parametrize("node", BUILTIN)
def test_every_registered_estimator_script_runs_the_generic_node(node: str) -> None:
    from sampex_att_ros.io.registry import load_estimator

    assert load_estimator(node).name == node
    script = _require(PREFIX / "bin" / node).read_text()
    assert "from sampex_att_ros.nodes.estimator import program_main" in script, script


def test_ament_index_marker() -> None:
    _require(PREFIX / "share" / "ament_index" / "resource_index" / "packages" / "sampex_att_ros")


@pytest.mark.ros
def test_launcher_reaches_the_node(tmp_path: Path) -> None:
    launcher = _require(PREFIX / "lib" / "sampex_att_ros" / "player")
    missing = tmp_path / "nonexistent"
    env = ros_env()
    env.pop("PYTHONPATH", None)  # the installed package, not the source tree
    proc = subprocess.run(
        [str(launcher), "--ros-args", "-p", f"bag:={missing}"],
        env=env,
        cwd=str(tmp_path),
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out
    assert f"player: error: bag {missing}: no such file or directory" in out
    assert "Traceback" not in out


@pytest.mark.ros
@pytest.mark.parametrize("node", BUILTIN)
def test_estimator_launcher_runs_the_estimator_it_is_named_after(node: str, tmp_path: Path) -> None:
    """The ros2-run launcher of each estimator reaches the generic estimator node, which takes
    the estimator from the program's name: a bad override is refused naming that node."""
    launcher = _require(PREFIX / "lib" / "sampex_att_ros" / node)
    env = ros_env()
    env.pop("PYTHONPATH", None)
    proc = subprocess.run([str(launcher), "--ros-args", "-p", "no_such_parameter:=1"], env=env,
                          cwd=str(tmp_path), capture_output=True, text=True, timeout=60, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out
    assert f"{node}: error: parameter no_such_parameter: not a parameter of node {node}" in out
    assert "Traceback" not in out


def test_launch_files_installed_and_the_xml_twin_starts_the_same_graph() -> None:
    """The XML front end includes the Python launch file (so both start the nodes the registry
    names when the launch runs); the Python file starts every registered estimator with
    exit_on_finished and each node with its shipped params file."""
    import ast
    import xml.etree.ElementTree as ET

    share = PREFIX / "share" / "sampex_att_ros"
    py = _require(share / "launch" / "graph.launch.py")
    root = ET.parse(_require(share / "launch" / "graph.launch.xml")).getroot()
    assert [i.get("file") for i in root.iter("include")] == \
        ["$(find-pkg-share sampex_att_ros)/launch/graph.launch.py"]
    assert not list(root.iter("node"))
    tree = ast.parse(py.read_text())
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert "estimator_names" in called  # the registry, read when the launch runs
    for name in ("player", "recorder", *BUILTIN):
        assert (share / "config" / f"{name}.yaml").is_file()
