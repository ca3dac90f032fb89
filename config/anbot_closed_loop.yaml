# C4 - ANBOT role-change experiments (thesis ch. 5, eq. 5.20-5.24), for the closed-loop cell
# (config/cells/anbot_closed_loop.yaml): C4 exactly as printed plus a minimum dwell between the
# model's role changes. C4 = phi_a: one critical component, the blasting-path accuracy a.
name: anbot_closed_loop
title: ANBOT confidence-based role change, closed loop (C4 + 2 s minimum dwell)
equation: "C4 = phi_a  (5.22)"
t_ref: 0.1
signals:
  path_error: {unit: m, description: distance from the blasting point to the expected (blue) path}
  bm: {unit: "0/1", description: movement-enable switch Bm (1 = middle position held)}
  bb: {unit: "0/1", description: blast-enable switch Bb (1 = middle position held)}
components:
  a:
    description: blasting-path accuracy; error boundary 0.05 m
    critical: true
    initial: 1.0
    enable: [bm, bb]                      # G = Bm * Bb  (5.20)
    rewards:
      - {shape: constant, tau: 0.02}
    penalties:
      # 0.2 / (1 + exp(-117.778 (a - 0.075))): none at 0.05 m, maximum at 0.1 m
      - {shape: logistic, input: path_error, tau: 0.2, c: 0.075, s: 117.778, zero_at: 0.05, max_at: 0.1}
confidence:
  weights: {}
role_change:                               # (5.23), (5.24)
  c_thresh: 0.7
  w1max: 100
  w2max: 100
  w3max: 100
  alpha: -0.366
  beta: -7.33
  t_step: 0.1
  horizon: 2.0
  # Extension beyond the thesis: at least t_H = 2 s (the control value's horizon, n_C = 20
  # ticks) between two changes of the model's decision, so each decision is taken on a window
  # of confidence samples all recorded under the controller the previous one chose (docs/guides/closed-loop.md,
  # "Minimum dwell").
  min_dwell: 2.0
