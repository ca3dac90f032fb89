# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: hoist_normal
cell: smart_hoist
simulator: hoist/normal
seed: 0
case_study: config/smart_hoist.yaml
live_ticks_compared: 302
ticks: 302
t_first: 10.0
t_last: 40.1
initial_authority: HUMAN
role_changes: []
min_confidence: 0.890201198
min_phi:
  i: 1.0
  a: 1.0
  v: 1.0
  F: 1.0
  delta: 0.817001996
robot_time: 0.0
