"""Watch a live cell in Foxglove: a pip-only bridge from the ROS graph to a Foxglove WebSocket.

`frames` turns joint states into frame transforms (Pinocchio, no ROS), `scene` builds the 3-D
scene and the ROS markers of the ANBOT wall and path, `schemas` gives each topic's ros2msg
schema, `bridge` runs the rclpy side and the server, `client` is a minimal WebSocket client,
`layouts` writes the shipped Foxglove layouts and `render` a headless picture of the same data.
"""
