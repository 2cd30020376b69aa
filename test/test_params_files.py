"""The shipped config/<node>.yaml of every estimator, the player and the recorder is generated
from their configurations (each parameter stated once), and the shipped file gives the defaults
(the player's: all but wait_for, which names the graph's consumers)."""

from __future__ import annotations

import subprocess
import sys

from ros_helpers import REPO

from sampex_att_ros.core.config_fields import Config
from sampex_att_ros.io.registry import BUILTIN, load_estimator
from sampex_att_ros.params.files import config_from_params_file, load_params_file
from sampex_att_ros.params.node_configs import (
    EstimatorNodeConfig,
    PlayerConfig,
    RecorderConfig,
    estimator_node_defaults,
)


def _defaults(config: type[Config]) -> dict[str, object]:
    """Every field's declared default as a params file gives it (lists), required ones left out."""
    return {i.name: list(i.default) if isinstance(i.default, tuple) else i.default
            for i in config.specs() if not i.required or i.default}


def test_shipped_params_files_are_generated_from_the_configs() -> None:
    proc = subprocess.run([sys.executable, str(REPO / "tools/write_params_files.py"), "--check"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_shipped_params_files_give_the_defaults() -> None:
    for name in BUILTIN:
        spec = load_estimator(name)
        path = REPO / "config" / f"{name}.yaml"
        assert config_from_params_file(spec.config, path, node=name) == spec.config()


def test_shipped_estimator_params_files_give_the_node_defaults() -> None:
    for name in BUILTIN:
        values = load_params_file(REPO / "config" / f"{name}.yaml")[f"/**/{name}"]["ros__parameters"]
        node_only = {n: values[n] for n in EstimatorNodeConfig.names()}
        assert node_only == {**_defaults(EstimatorNodeConfig), **estimator_node_defaults(name)}


def test_shipped_player_params_file_gives_the_defaults_and_the_graph_consumers() -> None:
    values = load_params_file(REPO / "config" / "player.yaml")["/**/player"]["ros__parameters"]
    assert values.pop("wait_for") == ["recorder", *BUILTIN]
    assert values == {k: v for k, v in _defaults(PlayerConfig).items() if k != "wait_for"}
    assert PlayerConfig.spec("wait_for").default == ()  # the code default waits for none


def test_shipped_recorder_params_file_gives_the_defaults() -> None:
    values = load_params_file(REPO / "config" / "recorder.yaml")["/**/recorder"]["ros__parameters"]
    assert values == _defaults(RecorderConfig)
    assert "output" not in values  # required: given by whoever starts the recorder


def test_launch_tuple_tag_is_read_as_a_list(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "launch_params.yaml"
    p.write_text("/**:\n  ros__parameters:\n    wait_for: !!python/tuple\n    - recorder\n    - acs_triad\n")
    assert load_params_file(p)["/**"]["ros__parameters"]["wait_for"] == ["recorder", "acs_triad"]
