"""core, sim and the bag I/O import with rclpy and every ROS message package made unimportable."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from ros_helpers import REPO

BLOCKED = (
    "rclpy",
    "rpyutils",
    "rosidl_runtime_py",
    "rosidl_parser",
    "rosidl_generator_py",
    "builtin_interfaces",
    "std_msgs",
    "geometry_msgs",
    "sensor_msgs",
    "nav_msgs",
    "diagnostic_msgs",
    "rosgraph_msgs",
    "rcl_interfaces",
    "sampex_att_msgs",
    "action_msgs",
    "unique_identifier_msgs",
    "type_description_interfaces",
)

SCRIPT = textwrap.dedent(
    """
    import importlib, importlib.abc, pkgutil, sys

    BLOCKED = set(sys.argv[1].split(","))

    class Blocker(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ImportError(f"blocked for this test: {name}")
            return None

    sys.meta_path.insert(0, Blocker())
    for name in BLOCKED:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
        else:
            raise SystemExit(f"blocker failed for {name}")

    imported = []
    for pkg_name in ("sampex_att_ros.core", "sampex_att_ros.sim"):
        pkg = importlib.import_module(pkg_name)
        imported.append(pkg_name)
        for info in pkgutil.walk_packages(pkg.__path__, prefix=pkg_name + "."):
            importlib.import_module(info.name)
            imported.append(info.name)
    for name in ("sampex_att_ros.io.bags", "sampex_att_ros.io.typestore"):
        importlib.import_module(name)
        imported.append(name)
    leaked = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
    if leaked:
        raise SystemExit(f"ROS modules loaded: {leaked}")
    print("OK", len(imported))
    """
)


def test_core_sim_and_bags_import_without_ros() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, ",".join(BLOCKED)],
        cwd=str(REPO),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("OK ")
    assert int(proc.stdout.split()[1]) >= 4
