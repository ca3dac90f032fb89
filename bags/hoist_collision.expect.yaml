# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: hoist_collision
cell: smart_hoist
simulator: hoist/collision
seed: 0
case_study: config/smart_hoist.yaml
live_ticks_compared: 301
ticks: 301
t_first: 10.0
t_last: 40.0
initial_authority: HUMAN
role_changes:
- t: 29.0
  to: ROBOT
min_confidence: 0.0
min_phi:
  i: 0.0
  a: 1.0
  v: 1.0
  F: 1.0
  delta: 0.808923642
robot_time: 11.0
