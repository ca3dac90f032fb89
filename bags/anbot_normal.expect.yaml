# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: anbot_normal
cell: anbot_grit_blasting
simulator: anbot/normal
seed: 0
case_study: config/anbot_grit_blasting.yaml
live_ticks_compared: 619
ticks: 619
t_first: 10.0
t_last: 71.8
initial_authority: HUMAN
role_changes: []
min_confidence: 0.878504287
min_phi:
  w: 1.0
  theta: 0.937237654
  p: 0.566086739
  F: 1.0
robot_time: 0.0
