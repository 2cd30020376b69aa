"""The nodes' parameters without ROS: each node's configuration and the ROS params files.

:mod:`.node_configs` declares the parameters of the player, the recorder and the generic
estimator node as :class:`~sampex_att_ros.core.config_fields.Config` fields, as each estimator's
configuration is declared in core; :mod:`.files` reads ROS params files as rcl does, for
the nodes and for the batch path alike.  The rclpy side (declaring a configuration's
fields on a node, checking every set) is :mod:`sampex_att_ros.nodes.params`.
"""
