"""ament_python package sampex_att_ros (installable by colcon and by pip)."""

import ast
import sys
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "sampex_att_ros"
HERE = Path(__file__).resolve().parent


def _registered_estimators() -> list[str]:
    """The names of sampex_att_ros.io.registry.BUILTIN (read without importing the package)."""
    tree = ast.parse((HERE / PACKAGE / "io" / "registry.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", None) == "BUILTIN":
            return list(ast.literal_eval(node.value))
    raise RuntimeError("sampex_att_ros/io/registry.py defines no BUILTIN registry")


def _launchers(nodes: list[str]) -> list[str]:
    """Shell launchers for `ros2 run` in a pip-installed prefix (build/ros2_launchers/<node>)."""
    out_dir = HERE / "build" / "ros2_launchers"
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for node in nodes:
        path = out_dir / node
        path.write_text(
            "#!/bin/sh\n"
            f"# Launcher for `ros2 run {PACKAGE} {node}` in a pip-installed prefix (the console script).\n"
            f'exec "$(dirname "$(readlink -f "$0")")/../../bin/{node}" "$@"\n'
        )
        path.chmod(0o755)
        paths.append(str(path.relative_to(HERE)))
    return paths


ESTIMATORS = _registered_estimators()
NODES = ["player", "recorder", *ESTIMATORS, "estimator"]

data_files = [
    ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
    (f"share/{PACKAGE}", ["package.xml"]),
    (f"share/{PACKAGE}/config", sorted(glob("config/*.yaml"))),
    (f"share/{PACKAGE}/config/scenarios", sorted(glob("config/scenarios/*.yaml"))),
    (f"share/{PACKAGE}/msg_defs", sorted(glob("msg_defs/msg/*.msg"))),
    (f"share/{PACKAGE}/launch", sorted(glob("launch/*.launch.py") + glob("launch/*.launch.xml"))),
]
# With pip (a wheel) setup.cfg's install_scripts does not apply, so the launchers that
# `ros2 run` looks for at <prefix>/lib/sampex_att_ros/<node> are shipped as data files.
# colcon installs the console scripts there itself (setup.cfg) and must not get these.
if "bdist_wheel" in sys.argv:
    data_files.append((f"lib/{PACKAGE}", _launchers(NODES)))

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    data_files=data_files,
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="sampex_att_ros maintainers",
    maintainer_email="maintainers@sampex-att-ros.invalid",
    description="Replay SAMPEX telemetry and reproduce its attitude systems as a ROS 2 node graph.",
    license="Apache-2.0",
    entry_points={
        # the player and recorder have a module each; every estimator runs the one generic
        # estimator node, which reads the estimator's name from the program's name
        "console_scripts": [f"{node} = {PACKAGE}.nodes.{node}:main" for node in ("player", "recorder")]
        + [f"{name} = {PACKAGE}.nodes.estimator:program_main" for name in ESTIMATORS]
        # `estimator NAME`: an estimator joined through the registry's environment variable
        + [f"estimator = {PACKAGE}.nodes.estimator:main"]
        + ["sampex-att = sampex_att_ros.commands.cli:main"],
    },
)
