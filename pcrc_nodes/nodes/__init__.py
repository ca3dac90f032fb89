"""Thin rclpy adapters around the pure core: one node, one job, one process each."""
