# Smart Hoist patient lifter (C2, thesis ch. 4.3.2): `pcrc up smart_hoist`.
# Inputs: hoist/odom, hoist/range_left, hoist/range_right, hoist/impact, hoist/handle_wrench.
cell: smart_hoist
description: patient hoist pushed by a carer (C2)
namespace: /hoist
case_study: config/smart_hoist.yaml
use_sim_time: true
parameter_files: [config/params/no_switch.yaml]
restart: {policy: on-failure, max_restarts: 3}
compose: true  # each arbiter alone, the other nodes in one process (docs/guides/composing.md)
nodes:
  - {name: extractor, executable: pcrc-hoist, case_study: false}
  - {name: tracker_i, executable: pcrc-tracker, parameters: {component: i}}
  - {name: tracker_a, executable: pcrc-tracker, parameters: {component: a}}
  - {name: tracker_v, executable: pcrc-tracker, parameters: {component: v}}
  - {name: tracker_F, executable: pcrc-tracker, parameters: {component: F}}
  - {name: tracker_delta, executable: pcrc-tracker, parameters: {component: delta}}
  - {name: aggregator, executable: pcrc-aggregator}
  - {name: arbiter, executable: pcrc-arbiter}
