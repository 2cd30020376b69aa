"""Batch (no ROS) processing of telemetry bags: the same core calls as the node graph."""
