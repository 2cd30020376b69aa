"""ament_python package sampex_att_ros (installable by colcon and by pip)."""

import sys
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "sampex_att_ros"
NODES = ["player", "recorder", "acs_triad"]

data_files = [
    ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
    (f"share/{PACKAGE}", ["package.xml"]),
    (f"share/{PACKAGE}/config", sorted(glob("config/*.yaml"))),
    (f"share/{PACKAGE}/config/scenarios", sorted(glob("config/scenarios/*.yaml"))),
    (f"share/{PACKAGE}/msg_defs", sorted(glob("msg_defs/msg/*.msg"))),
]
# With pip (a wheel) setup.cfg's install_scripts does not apply, so the launchers that
# `ros2 run` looks for at <prefix>/lib/sampex_att_ros/<node> are shipped as data files.
# colcon installs the console scripts there itself (setup.cfg) and must not get these.
if "bdist_wheel" in sys.argv:
    data_files.append((f"lib/{PACKAGE}", [f"resource/lib/{node}" for node in NODES]))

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
        "console_scripts": [f"{node} = {PACKAGE}.nodes.{node}:main" for node in NODES]
        + ["sampex-att = sampex_att_ros.cli:main"],
    },
)
