# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: anbot_exp2
cell: anbot_role_change
simulator: anbot/exp2
seed: 0
case_study: config/anbot_role_change.yaml
live_ticks_compared: 767
ticks: 767
t_first: 10.0
t_last: 86.6
initial_authority: HUMAN
role_changes:
- t: 16.9
  to: ROBOT
- t: 46.1
  to: HUMAN
- t: 73.6
  to: ROBOT
- t: 82.3
  to: HUMAN
min_confidence: 0.0
min_phi:
  a: 0.0
robot_time: 37.9
