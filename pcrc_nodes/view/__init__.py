"""Watch a live cell in Foxglove: a pip-only bridge from the ROS graph to a Foxglove WebSocket.

`frames` turns joint states into frame transforms (Pinocchio, no ROS; `jexo` is the Jexo
exoskeleton's, from ``config/urdf/jexo.urdf``), `scene` builds the 3-D scene and the ROS markers
of the wall and the paths (ANBOT or Jexo), `derive` feeds them (and the Jexo's F_G) from a
cell's streams, `schemas` gives each topic's ros2msg schema, `bridge` runs the rclpy side and
the server, `export` adds the derived channels to a bag, `client` is a minimal WebSocket client,
`layouts` writes the shipped Foxglove layouts and `render` a headless picture of the same data.
"""
