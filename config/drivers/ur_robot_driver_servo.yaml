# Driver profile: as ur_robot_driver.yaml, but the mux drives MoveIt Servo's twist input
# (servo_node's ~/delta_twist_cmds, geometry_msgs/TwistStamped) instead of the joint-velocity
# controller: the command sources then publish TwistStamped, and the stop is a zero twist in
# frame_id. `pcrc up CELL --driver ur_robot_driver_servo`.
driver: ur_robot_driver_servo
description: ROS 2 UR driver with MoveIt Servo, twist commands to /servo_node/delta_twist_cmds
use_sim_time: false
nodes:
  pcrc-manipulability:
    remappings: {joint_states: /joint_states}
  pcrc-force:
    remappings: {handlebar/wrench: /force_torque_sensor_broadcaster/wrench}
  pcrc-blasting:
    parameters:
      base_pose: [0.8, -1.15, 0.6, 0.0, 0.0, -0.7071067811865475, 0.7071067811865476]
      tool_offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
      pose_frame: base
    remappings: {nozzle/pose: /tcp_pose_broadcaster/pose}
  pcrc-mux:
    parameters:
      msg_type: twist_stamped
      output_topic: /servo_node/delta_twist_cmds
      frame_id: tool0   # the frame Servo reads the twist in (its robot_link_command_frame)
