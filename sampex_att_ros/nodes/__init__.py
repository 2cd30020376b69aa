"""Thin rclpy nodes: they convert, gate and publish; the math lives in core."""
