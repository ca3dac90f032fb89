# ANBOT closed loop (C4 + a 2 s minimum dwell): `pcrc up anbot_closed_loop`. The role change acts
# on the robot: pcrc-mux forwards the operator's admittance command while the human holds control
# and the path planner's while the robot does, to the UR driver's forward_velocity_controller.
# Inputs (from the UR driver / switch I/O / the lab's command sources, or
# `pcrc sim anbot --scenario exp2 -n /anbot --ros-args -p mode:=closed_loop`): nozzle/pose,
# switches, commands/operator (role HUMAN), commands/planner (role ROBOT), all Float64MultiArray
# of 6 joint velocities. Output: pcrc/authority, pcrc/robot_in_control and
# forward_velocity_controller/commands (the forwarded command, or zeros = stop).
# Beside a real UR-10: `pcrc up anbot_closed_loop --driver ur_robot_driver`.
cell: anbot_closed_loop
description: UR-10 grit-blasting robot, closed loop - the mux obeys the C4 authority (2 s dwell)
namespace: /anbot
case_study: config/anbot_closed_loop.yaml
use_sim_time: true
parameter_files: [config/params/anbot.yaml]
restart: {policy: on-failure, max_restarts: 3}
nodes:
  - {name: switches, executable: pcrc-switches, case_study: false}
  - {name: blasting, executable: pcrc-blasting, case_study: false}
  - {name: tracker_a, executable: pcrc-tracker, parameters: {component: a}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
  - name: mux
    executable: pcrc-mux
    case_study: false
    parameters:
      msg_type: float64_multi_array
      sources: [operator, planner]
      source_topics: [commands/operator, commands/planner]
      source_roles: [HUMAN, ROBOT]
      output_topic: forward_velocity_controller/commands
      output_rate: 125.0
      command_timeout: 0.1
      authority_timeout: 0.5
      authority_source: arbiter
      switch_hold: 0.2
      stop_size: 6
