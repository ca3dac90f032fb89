# Driver profile: pcrc beside the ROS 2 UR driver (Universal_Robots_ROS2_Driver, ros2_control),
# with its own names and types as set in ur_robot_driver/config/ur_controllers.yaml:
#   /joint_states                              sensor_msgs/JointState   joint_state_broadcaster
#   /tcp_pose_broadcaster/pose                 geometry_msgs/PoseStamped  pose_broadcaster, frame
#                                              'base' (the controller's base = base_link turned
#                                              180 deg about z), the pose of tool0_controller
#                                              (the TCP set on the pendant)
#   /force_torque_sensor_broadcaster/wrench    geometry_msgs/WrenchStamped, frame
#                                              tool0_controller (on Jazzy the broadcaster ignores
#                                              the 'topic_name: ft_data' in that file)
#   /forward_velocity_controller/commands      std_msgs/Float64MultiArray, 6 joint velocities
#                                              (rad/s, joint order of the controller's 'joints')
# The enabling switches on the UR's digital inputs arrive as ur_msgs/IOStates on
# /io_and_status_controller/io_states, which the pip wheels cannot load: a relay in the lab's
# full ROS install republishes them as sensor_msgs/Joy on <namespace>/switches (docs/guides/ur10.md,
# "Beside a real UR-10").
#
# A cell overlay, keyed by pcrc executable: `pcrc up anbot_closed_loop --driver ur_robot_driver`
# (also anbot_role_change, anbot_grit_blasting). Names are absolute: the driver runs in the root
# namespace, the pcrc cell in its own (/anbot).
driver: ur_robot_driver
description: ROS 2 UR driver (ros2_control), commands to forward_velocity_controller
use_sim_time: false   # the driver publishes no /clock; stamps are the driver's clock
nodes:
  pcrc-manipulability:
    remappings: {joint_states: /joint_states}
  pcrc-force:
    remappings: {handlebar/wrench: /force_torque_sensor_broadcaster/wrench}
  pcrc-blasting:
    parameters:
      # T_wall_base: where the controller's 'base' frame sits in the wall frame (x y z m,
      # qx qy qz qw). These are ANBOT's simulated placement (base_link at 0.8, -1.15, 0.6 turned
      # +90 deg, so 'base' is turned -90 deg); measure your own cell's.
      base_pose: [0.8, -1.15, 0.6, 0.0, 0.0, -0.7071067811865475, 0.7071067811865476]
      # T_tcp_nozzle: the nozzle tip in tool0_controller; identity when the pendant's TCP is
      # set to the nozzle tip (the axis along the nozzle = the TCP's +z).
      tool_offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
      pose_frame: base   # a pose in any other frame is rejected and counted
    remappings: {nozzle/pose: /tcp_pose_broadcaster/pose}
  pcrc-mux:
    parameters:
      msg_type: float64_multi_array
      output_topic: /forward_velocity_controller/commands
      stop_size: 6
