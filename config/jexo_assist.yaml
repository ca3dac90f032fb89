# Jexo exoskeleton assist: path tracking plus grip (EXTENSION BEYOND THE THESIS).
# The thesis's Jexo experiments (ch. 3.3) give the physics and the grip reactions; it names the
# open problem (the exoskeleton should not fight a human who leaves the path on purpose) as
# future work. Component `a` is C4's path accuracy with the blasting-style boundary (no penalty
# at 0.05 m, maximum at 0.1 m, 5.22); `grip` is the grip component of
# anbot_grit_blasting_grip. The grip coefficients are our choice, not the thesis's.
#   C = phi_a * (0.3 + 0.7 * phi_grip)
# The cell (config/cells/jexo_assist.yaml) runs it: trackers a and grip, the aggregator and the
# arbiter; the arbiter's decision (Omega < 0: ROBOT = the exoskeleton guides; Omega >= 0: HUMAN =
# the guidance yields) is an input of the rules A1-A4 in pcrc-jexo-assist, which override it on
# detected events and bad grip input (docs/guides/exoskeleton.md).
# Signals: path_error, bm and accountable from pcrc-jexo-assist; reflex_rate from the reaction
# node. A detected human-started change (A2) or unexpected event (A3) sets accountable = 0 for
# its hold, so the deviation is not penalised (the component neither gains nor loses).
# No grasp_lost penalty: the Jexo's operator holds the handlebar lightly while guided (the grasp
# detector does not call a 15 % grip a grasp), which is not a lost grasp.
name: jexo_assist
title: Jexo exoskeleton guidance, path accuracy plus grip (extension)
equation: "C = phi_a * (0.3 + 0.7 * phi_grip)  (5.22 + grip)"
t_ref: 0.1
signals:
  path_error: {unit: m, description: distance from the laser point to the nearest path}
  bm: {unit: "0/1", description: "1 while the grip input is healthy (A4 OK): the operator's hand is readable"}
  accountable: {unit: "0/1", description: "0 during an A2/A3 hold: the deviation is not the operator's to answer for"}
  reflex_rate: {unit: 1/min, description: "reflexive grip reactions (F_G leads F_H) per minute over the last 60 s"}
components:
  a:
    description: path-tracking accuracy; blasting boundary 0.05 m as in C4
    critical: true
    initial: 1.0
    enable: [bm, accountable]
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
confidence:
  c_min: 0.3
  weights: {grip: 1.0}
role_change:
  c_thresh: 0.7
  alpha: -0.366
  beta: -7.33
  t_step: 0.1
  horizon: 2.0
