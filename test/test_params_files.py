"""The shipped config/<node>.yaml of every estimator and of the player is generated from their
parameter specs (each parameter stated once), and the shipped file gives the defaults (the
player's: all but wait_for, which names the graph's consumers)."""

from __future__ import annotations

import subprocess
import sys

from ros_helpers import REPO

from sampex_att_ros.estimators import BUILTIN, load_estimator
from sampex_att_ros.params_file import config_from_params_file, load_params_file


def test_shipped_params_files_are_generated_from_the_configs() -> None:
    proc = subprocess.run([sys.executable, str(REPO / "tools/write_params_files.py"), "--check"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_shipped_params_files_give_the_defaults() -> None:
    for name in BUILTIN:
        spec = load_estimator(name)
        path = REPO / "config" / f"{name}.yaml"
        assert config_from_params_file(spec.config, path, node=name) == spec.config()


def test_shipped_player_params_file_gives_the_defaults_and_the_graph_consumers() -> None:
    from sampex_att_ros.nodes.player import SPECS

    values = load_params_file(REPO / "config" / "player.yaml")["/**/player"]["ros__parameters"]
    assert values.pop("wait_for") == ["recorder", *BUILTIN]
    assert values == {s.name: s.default for s in SPECS if s.name not in ("bag", "wait_for")}
    assert next(s.default for s in SPECS if s.name == "wait_for") == []  # the code default waits for none


def test_launch_tuple_tag_is_read_as_a_list(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "launch_params.yaml"
    p.write_text("/**:\n  ros__parameters:\n    wait_for: !!python/tuple\n    - recorder\n    - acs_triad\n")
    assert load_params_file(p)["/**"]["ros__parameters"]["wait_for"] == ["recorder", "acs_triad"]
