# ANBOT grit-blasting with grip perception (C1 + grip component, an extension beyond the
# thesis): `pcrc up anbot_grit_blasting_grip`. Adds the TMMAS grip publisher (sensor model as
# the frame source until a hardware reader is plugged in), the hand-orientation node and the
# grip-reaction detector, whose reflex rate and grasp-lost signals feed the grip component.
cell: anbot_grit_blasting_grip
description: UR-10 grit-blasting robot with TMMAS grip perception (C1 + grip)
namespace: /anbot
case_study: config/anbot_grit_blasting_grip.yaml
use_sim_time: true
parameter_files: [config/params/anbot.yaml, config/grip.yaml]
restart: {policy: on-failure, max_restarts: 3}
compose: true  # each arbiter alone, the other nodes in one process (docs/guides/composing.md)
nodes:
  - {name: switches, executable: pcrc-switches, case_study: false}
  - {name: blasting, executable: pcrc-blasting, case_study: false}
  - {name: manipulability, executable: pcrc-manipulability, case_study: false}
  - {name: force, executable: pcrc-force, case_study: false}
  - {name: grip_publisher, executable: pcrc-grip-publisher, case_study: false}
  - {name: orientation_node, executable: pcrc-orientation, case_study: false}
  - {name: reaction_node, executable: pcrc-grip-reaction, case_study: false}
  - {name: tracker_w, executable: pcrc-tracker, parameters: {component: w}}
  - {name: tracker_theta, executable: pcrc-tracker, parameters: {component: theta}}
  - {name: tracker_p, executable: pcrc-tracker, parameters: {component: p}}
  - {name: tracker_F, executable: pcrc-tracker, parameters: {component: F}}
  - {name: tracker_grip, executable: pcrc-tracker, parameters: {component: grip}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
