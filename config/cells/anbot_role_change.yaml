# ANBOT confidence-based role change (C4, thesis ch. 5): `pcrc up anbot_role_change`.
# Inputs (from the UR driver / switch I/O, or `pcrc sim anbot --scenario exp2`):
# nozzle/pose, switches. Output: pcrc/authority, pcrc/robot_in_control.
cell: anbot_role_change
description: UR-10 grit-blasting robot, blasting-path accuracy only (C4 = phi_a)
namespace: /anbot
case_study: config/anbot_role_change.yaml
use_sim_time: true
parameter_files: [config/params/anbot.yaml]
restart: {policy: on-failure, max_restarts: 3}
compose: true  # each arbiter alone, the other nodes in one process (docs/guides/composing.md)
nodes:
  - {name: switches, executable: pcrc-switches, case_study: false}
  - {name: blasting, executable: pcrc-blasting, case_study: false}
  - {name: tracker_a, executable: pcrc-tracker, parameters: {component: a}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
