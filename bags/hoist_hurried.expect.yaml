# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: hoist_hurried
cell: smart_hoist
simulator: hoist/hurried
seed: 0
case_study: config/smart_hoist.yaml
live_ticks_compared: 108
ticks: 108
t_first: 10.0
t_last: 20.7
initial_authority: HUMAN
role_changes:
- t: 16.5
  to: ROBOT
- t: 20.6
  to: HUMAN
min_confidence: 0.712306729
min_phi:
  i: 1.0
  a: 0.938528832
  v: 0.574746033
  F: 0.0
  delta: 0.946325904
robot_time: 4.1
