"""Pure numpy/scipy algorithms. Never imports rclpy or any ROS message package."""
