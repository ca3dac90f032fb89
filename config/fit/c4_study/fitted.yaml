# anbot_role_change, fitted by pcrc fit from config/anbot_role_change.yaml (study fitted-all in sqlite:////work/wt/fit/out/fit/fitted.db, seed 0).
# Every value without a comment is as in config/anbot_role_change.yaml; fitted values say so beside them.
# Agreement with the labels over all sessions: 0.9994.
#
name: "anbot_role_change"
title: "ANBOT confidence-based role change (C4)"
equation: "C4 = phi_a  (5.22)"
t_ref: 0.1
signals:
  path_error:
    unit: "m"
    description: "distance from the blasting point to the expected (blue) path"
  bm:
    unit: "0/1"
    description: "movement-enable switch Bm (1 = middle position held)"
  bb:
    unit: "0/1"
    description: "blast-enable switch Bb (1 = middle position held)"
components:
  a:
    description: "blasting-path accuracy; error boundary 0.05 m"
    critical: true
    initial: 1.0
    enable:
      - "bm"
      - "bb"
    rewards:
      -
        shape: "constant"
        tau: 0.02
        absolute: false
        horizon: 2.0
        enable: []
        note: ""
    penalties:
      -  # printed c/s (or h) dropped: derived from the fitted boundaries
        shape: "logistic"
        tau: 0.2
        input: "path_error"
        absolute: false
        horizon: 2.0
        enable: []
        zero_at: 0.038960061604924656  # fitted: study fitted-all trial 32, searched 0.02..0.08 (linear), was 0.05
        max_at: 0.1
        note: ""
confidence:
  c_min: 0.0
  weights: {}
role_change:  # kA, kB derived from c_thresh (5.24)
  c_thresh: 0.773886067436587  # fitted: study fitted-all trial 32, searched 0.55..0.92 (linear), was 0.7
  w1max: 100.0
  w2max: 100.0
  w3max: 100.0
  alpha: -0.366
  beta: -7.33
  t_step: 0.1
  horizon: 2.0
  min_dwell: 0.0
