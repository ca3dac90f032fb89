# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: anbot_singularity
cell: anbot_grit_blasting
simulator: anbot/singularity
seed: 0
case_study: config/anbot_grit_blasting.yaml
live_ticks_compared: 649
ticks: 649
t_first: 10.0
t_last: 74.8
initial_authority: HUMAN
role_changes:
- t: 64.0
  to: ROBOT
min_confidence: 0.0
min_phi:
  w: 0.0
  theta: 0.694975957
  p: 0.630121368
  F: 1.0
robot_time: 10.8
