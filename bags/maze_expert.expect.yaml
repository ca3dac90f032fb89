# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: maze_expert
cell: teleop_maze
simulator: maze/expert
seed: 0
case_study: config/teleop_maze.yaml
live_ticks_compared: 258
ticks: 261
t_first: 10.0
t_last: 36.0
initial_authority: HUMAN
role_changes: []
min_confidence: 1.0
min_phi:
  D: 1.0
  f: 1.0
  p: 1.0
robot_time: 0.0
