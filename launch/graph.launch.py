"""The whole graph: player -> every registered estimator -> recorder.

    ros2 launch sampex_att_ros graph.launch.py bag:=BAG output:=DIR [rate:=R] [namespace:=sat1]

``output`` is a new directory laid out as ``sampex-att replay`` leaves it: DIR/bag (the
recording) and DIR/counts.yaml (published vs recorded per topic), so ``sampex-att report
DIR`` and ``sampex-att export-psset DIR/bag`` take it as they are. Every node reads its
params file from the package's share/config (the files of config/*.yaml); the estimators
(every one of the registry ``sampex_att_ros.io.registry``, those joined through its
environment variable included) and the recorder run with ``exit_on_finished``, so the launch
ends when the replay ends (FINISHED, or ABORTED on Ctrl-C). A node that exits with an error
ends the whole launch at once, the reason naming the node. ``namespace`` moves the whole
graph, /clock included (its nodes use relative topic names; /clock is remapped into the
namespace), so two graphs can run side by side. The player waits for the consumers this
launch starts (the shipped player.yaml names the same ones), so nothing is lost at any rate.
graph.launch.xml is the same graph in launch's XML front end (it includes this file).
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription
from sampex_att_ros.io.registry import BUILTIN, estimator_names
from sampex_att_ros.params.node_configs import PlayerConfig

PACKAGE = "sampex_att_ros"


def _end_on_failure(event, context):  # type: ignore[no-untyped-def]
    """A node exited with an error: end the launch naming it, with a non-zero exit code (launch
    reports an exception raised here and exits 1; a Shutdown event would exit 0).  Exits while
    the launch is already ending (nodes stopped by SIGINT) are not failures."""
    if event.returncode != 0 and not context.is_shutdown:
        raise RuntimeError(f"node {event.action.node_name} exited with code {event.returncode}")
    return None


def _graph(context, *args, **kwargs):  # type: ignore[no-untyped-def]
    share = get_package_share_directory(PACKAGE)
    config = os.path.join(share, "config")
    ns = LaunchConfiguration("namespace").perform(context).strip("/")
    rate = float(LaunchConfiguration("rate").perform(context))
    # the recorder creates DIR and refuses an existing DIR/bag (the launch then ends, naming it)
    out_dir = os.path.abspath(LaunchConfiguration("output").perform(context))
    clock = [("/clock", f"/{ns}/clock")] if ns else []
    common = {"use_sim_time": True}
    nodes = [
        Node(package=PACKAGE, executable="recorder", name="recorder", namespace=ns, output="screen",
             parameters=[os.path.join(config, "recorder.yaml"), common,
                         {"output": os.path.join(out_dir, "bag"),
                          "counts_file": os.path.join(out_dir, "counts.yaml"),
                          "bag_time": "header", "exit_on_finished": True}],
             remappings=clock),
    ]
    estimators = estimator_names()
    for name in estimators:
        # a built-in estimator has its own executable; one joined through the registry's
        # environment variable runs as the generic `estimator NAME` node with its own
        # params file, if the package ships one
        own = name in BUILTIN
        params = os.path.join(config, f"{name}.yaml")
        nodes.append(Node(package=PACKAGE, executable=name if own else "estimator",
                          arguments=[] if own else [name], name=name, namespace=ns, output="screen",
                          parameters=[*([params] if os.path.exists(params) else []), common,
                                      {"exit_on_finished": True}],
                          remappings=clock))
    nodes.append(Node(package=PACKAGE, executable="player", name="player", namespace=ns, output="screen",
                      parameters=[os.path.join(config, "player.yaml"),
                                  {"bag": LaunchConfiguration("bag").perform(context), "rate": rate,
                                   "wait_for": ["recorder", *estimators]}],
                      remappings=clock))
    return [*nodes, RegisterEventHandler(OnProcessExit(on_exit=_end_on_failure))]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument("bag", description="bag or MDF directory to replay"),
        DeclareLaunchArgument("output", description="output directory: gets DIR/bag and DIR/counts.yaml"),
        DeclareLaunchArgument("rate", default_value=repr(PlayerConfig.spec("rate").default),
                              description="the player's rate: " + PlayerConfig.spec("rate").description),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of the whole graph"),
        OpaqueFunction(function=_graph),
    ])
