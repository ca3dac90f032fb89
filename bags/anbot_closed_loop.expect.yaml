# Decisions a replay of the bag beside this file must reproduce (written by
# `pcrc scenarios record` from the live run, checked by `pcrc scenarios check`).
scenario: anbot_closed_loop
cell: anbot_closed_loop
simulator: anbot/exp2 (closed_loop)
seed: 0
case_study: config/anbot_closed_loop.yaml
live_ticks_compared: 779
ticks: 779
t_first: 10.0
t_last: 87.8
initial_authority: HUMAN
role_changes:
- t: 16.1
  to: ROBOT
- t: 18.5
  to: HUMAN
- t: 20.5
  to: ROBOT
- t: 24.0
  to: HUMAN
- t: 26.0
  to: ROBOT
- t: 29.8
  to: HUMAN
- t: 32.4
  to: ROBOT
- t: 34.5
  to: HUMAN
- t: 36.5
  to: ROBOT
- t: 39.9
  to: HUMAN
- t: 41.9
  to: ROBOT
- t: 45.2
  to: HUMAN
- t: 73.4
  to: ROBOT
- t: 77.0
  to: HUMAN
- t: 79.0
  to: ROBOT
- t: 82.4
  to: HUMAN
min_confidence: 0.0
min_phi:
  a: 0.0
robot_time: 25.5
