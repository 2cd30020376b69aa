"""The whole graph: player -> acs_triad, rtsf, ground_correction -> recorder.

    ros2 launch sampex_att_ros graph.launch.py bag:=BAG output:=NEW_BAG [rate:=1.0] [namespace:=sat1]

Every node reads its params file from the package's share/config (the files of
config/*.yaml), the estimators and the recorder with ``exit_on_finished`` so the launch
ends when the replay ends (FINISHED, or ABORTED on Ctrl-C).  ``namespace`` moves the
whole graph, /clock included (its nodes use relative topic names; /clock is remapped
into the namespace), so two graphs can run side by side.  The player waits for the four
consumers before it starts, so nothing is lost at any rate: its ``wait_for`` names the nodes
this launch starts (the shipped player.yaml names the same four).
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = "sampex_att_ros"
ESTIMATORS = ("acs_triad", "rtsf", "ground_correction")


def _graph(context, *args, **kwargs):  # type: ignore[no-untyped-def]
    share = get_package_share_directory(PACKAGE)
    config = os.path.join(share, "config")
    ns = LaunchConfiguration("namespace").perform(context).strip("/")
    rate = float(LaunchConfiguration("rate").perform(context))
    clock = [("/clock", f"/{ns}/clock")] if ns else []
    common = {"use_sim_time": True}
    nodes = [
        Node(package=PACKAGE, executable="recorder", name="recorder", namespace=ns, output="screen",
             parameters=[os.path.join(config, "recorder.yaml"), common,
                         {"output": LaunchConfiguration("output").perform(context),
                          "bag_time": "header", "exit_on_finished": True}],
             remappings=clock),
    ]
    for name in ESTIMATORS:
        nodes.append(Node(package=PACKAGE, executable=name, name=name, namespace=ns, output="screen",
                          parameters=[os.path.join(config, f"{name}.yaml"), common,
                                      {"exit_on_finished": True}],
                          remappings=clock))
    nodes.append(Node(package=PACKAGE, executable="player", name="player", namespace=ns, output="screen",
                      parameters=[os.path.join(config, "player.yaml"),
                                  {"bag": LaunchConfiguration("bag").perform(context), "rate": rate,
                                   "wait_for": ["recorder", *ESTIMATORS]}],
                      remappings=clock))
    return nodes


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("bag", description="bag or MDF directory to replay"),
        DeclareLaunchArgument("output", description="bag to record (a new path)"),
        DeclareLaunchArgument("rate", default_value="1.0",
                              description="replay rate (0 = as fast as possible)"),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of the whole graph"),
        OpaqueFunction(function=_graph),
    ])
