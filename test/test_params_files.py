"""The shipped config/<node>.yaml of every estimator is generated from its configuration
fields (each parameter stated once), and the shipped file gives the defaults."""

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


def test_launch_tuple_tag_is_read_as_a_list(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = tmp_path / "launch_params.yaml"
    p.write_text("/**:\n  ros__parameters:\n    wait_for: !!python/tuple\n    - recorder\n    - acs_triad\n")
    assert load_params_file(p)["/**"]["ros__parameters"]["wait_for"] == ["recorder", "acs_triad"]
