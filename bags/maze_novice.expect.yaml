# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: maze_novice
cell: teleop_maze
simulator: maze/novice
seed: 0
case_study: config/teleop_maze.yaml
live_ticks_compared: 419
ticks: 419
t_first: 10.0
t_last: 51.8
initial_authority: HUMAN
role_changes: []
min_confidence: 0.593246718
min_phi:
  D: 0.879233115
  f: 0.0
  p: 0.425
robot_time: 0.0
