# Jexo exoskeleton assist: path tracking plus grip (EXTENSION BEYOND THE THESIS).
# The thesis's Jexo experiments (ch. 3.3) give the physics and the grip reactions; it names the
# open problem (the exoskeleton should not fight a human who leaves the path on purpose) as
# future work. Component `a` is C4's path accuracy with the blasting-style boundary (no penalty
# at 0.05 m, maximum at 0.1 m, 5.22); `grip` is the grip component of
# anbot_grit_blasting_grip. The grip coefficients are our choice, not the thesis's.
#   C = phi_a * (0.3 + 0.7 * phi_grip)
# The cell's handover rules A1-A4 (README "Exoskeleton cell (extension)") run in pcrc-jexo-assist;
# this case study is the confidence model of the same signals for trackers and the arbiter.
name: jexo_assist
title: Jexo exoskeleton guidance, path accuracy plus grip (extension)
equation: "C = phi_a * (0.3 + 0.7 * phi_grip)  (5.22 + grip)"
t_ref: 0.1
signals:
  path_error: {unit: m, description: distance from the laser point to the nearest path}
  bm: {unit: "0/1", description: "1 while the operator holds the handlebar (grasped)"}
  reflex_rate: {unit: 1/min, description: "reflexive grip reactions (F_G leads F_H) per minute over the last 60 s"}
  grasp_lost: {unit: "0/1", description: "1 while Bm is held but the hand has been off the handlebar for 0.3 s"}
components:
  a:
    description: path-tracking accuracy; blasting boundary 0.05 m as in C4
    critical: true
    initial: 1.0
    enable: [bm]
    rewards:
      - {shape: constant, tau: 0.02}
    penalties:
      - {shape: logistic, input: path_error, tau: 0.2, c: 0.075, s: 117.778, zero_at: 0.05, max_at: 0.1}
  grip:
    description: "operator's grip (extension): reactions to unexpected exoskeleton behaviour, grasp"
    enable: [bm]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: reflex_rate, tau: 0.1, zero_at: 1, max_at: 4}
      - {shape: constant, tau: 0.1, enable: [grasp_lost]}
confidence:
  c_min: 0.3
  weights: {grip: 1.0}
role_change:
  c_thresh: 0.7
  alpha: -0.366
  beta: -7.33
  t_step: 0.1
  horizon: 2.0
