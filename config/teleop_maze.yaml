# C3 - teleoperation in a simulated maze (Phantom Omni), thesis ch. 4.3.3, eq. 4.53-4.61.
# C3 = 0.5 phi_D + 0.3 phi_f + 0.2 phi_p,  Cmin = 0, all non-critical
name: teleop_maze
title: Teleoperated maze confidence (C3)
equation: "C3 = 0.5 phi_D + 0.3 phi_f + 0.2 phi_p  (4.61)"
t_ref: 0.1
signals:
  control_error: {unit: "", description: control error D between the commanded and actual tool position}
  feedback_force: {unit: N, description: tactile (force) feedback magnitude f}
  section: {unit: "1/2", description: maze section the tool is in}
  section_time: {unit: s, description: time spent in the current section}
  in_environment: {unit: "0/1", description: tool inside the virtual environment}
components:
  D:
    description: control error
    enable: [in_environment]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: control_error, tau: 0.1, c: 0.2, s: 29.44, zero_at: 0.1, max_at: 0.3}
  f:
    description: tactile feedback
    enable: [in_environment]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: feedback_force, tau: 0.1, c: 6, s: 0.98, zero_at: 3, max_at: 9}
  p:
    description: progress against the expert's section times (8 s, 16.5 s)
    rewards:
      - {shape: one_shot, tau: 0.6, enable: ["section >= 2"]}
    penalties:
      - {shape: constant, tau: 0.005, enable: ["section == 1", "section_time > 8.0"]}
      - {shape: constant, tau: 0.005, enable: ["section == 2", "section_time > 16.5"]}
confidence:
  c_min: 0.0
  weights: {D: 0.5, f: 0.3, p: 0.2}
role_change:                               # table 5.1: teleoperation 0.4
  c_thresh: 0.4
  alpha: -0.366
  beta: -7.33
