# ANBOT collaborative grit-blasting (C1, thesis ch. 4.3.1): `pcrc up anbot_grit_blasting`.
# Inputs: joint_states, handlebar/wrench, nozzle/pose, switches.
cell: anbot_grit_blasting
description: UR-10 grit-blasting robot, manipulability, angle, path variation and force (C1)
namespace: /anbot
case_study: config/anbot_grit_blasting.yaml
use_sim_time: true
parameter_files: [config/params/anbot.yaml]
restart: {policy: on-failure, max_restarts: 3}
compose: true  # each arbiter alone, the other nodes in one process (docs/guides/composing.md)
nodes:
  - {name: switches, executable: pcrc-switches, case_study: false}
  - {name: blasting, executable: pcrc-blasting, case_study: false}
  - {name: manipulability, executable: pcrc-manipulability, case_study: false}
  - {name: force, executable: pcrc-force, case_study: false}
  - {name: tracker_w, executable: pcrc-tracker, parameters: {component: w}}
  - {name: tracker_theta, executable: pcrc-tracker, parameters: {component: theta}}
  - {name: tracker_p, executable: pcrc-tracker, parameters: {component: p}}
  - {name: tracker_F, executable: pcrc-tracker, parameters: {component: F}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
