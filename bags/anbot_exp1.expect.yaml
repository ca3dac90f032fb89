# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: anbot_exp1
cell: anbot_role_change
simulator: anbot/exp1
seed: 0
case_study: config/anbot_role_change.yaml
live_ticks_compared: 683
ticks: 683
t_first: 10.0
t_last: 78.2
initial_authority: HUMAN
role_changes: []
min_confidence: 1.0
min_phi:
  a: 1.0
robot_time: 0.0
