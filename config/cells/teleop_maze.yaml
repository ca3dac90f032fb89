# Teleoperation in a simulated maze (C3, thesis ch. 4.3.3): `pcrc up teleop_maze`.
# The teleop rig publishes the model signals directly on pcrc/signals.
cell: teleop_maze
description: Phantom Omni teleoperation through a two-section maze (C3)
namespace: /maze
case_study: config/teleop_maze.yaml
use_sim_time: true
parameter_files: [config/params/no_switch.yaml]
restart: {policy: on-failure, max_restarts: 3}
compose: true  # each arbiter alone, the other nodes in one process (docs/guides/composing.md)
nodes:
  - {name: tracker_D, executable: pcrc-tracker, parameters: {component: D}}
  - {name: tracker_f, executable: pcrc-tracker, parameters: {component: f}}
  - {name: tracker_p, executable: pcrc-tracker, parameters: {component: p}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
