"""Node cores without ROS: tracker tick loop, aggregator join, arbiter gate and watchdog."""
