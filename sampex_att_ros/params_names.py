"""Names of the ROS-standard parameters, without importing rclpy.

Shared by the nodes (which accept start values for them) and the batch path
(``sampex-att process --acs-params``, which skips them when it reads a node's
params file), so both read a params file the same way.
"""

from __future__ import annotations

__all__ = ["ROS_STANDARD_PARAMETERS", "ROS_STANDARD_PREFIXES", "is_ros_standard"]

#: Parameters every rclpy node understands; start values for them are always accepted.
ROS_STANDARD_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
#: Prefixes of ROS-standard parameter families (declared lazily by rclpy).
ROS_STANDARD_PREFIXES = ("qos_overrides.",)


def is_ros_standard(name: str) -> bool:
    """Whether ``name`` (dotted, as rcl flattens nested params-file keys) is ROS-standard."""
    return name in ROS_STANDARD_PARAMETERS or name.startswith(ROS_STANDARD_PREFIXES)
