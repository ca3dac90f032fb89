# C1 plus grip: ANBOT grit-blasting (UR-10) with a grip-fed task component.
# EXTENSION BEYOND THE THESIS: the thesis reads the operator's grip (ch. 3) and names feeding it
# into the confidence model as future work; this configuration does so. Components w, theta, p, F
# are C1 (4.8-4.38) unchanged; the weights of the non-critical components are rescaled to make room
# for `grip`:
#   C = phi_w * (0.3 + 0.7 * (0.35 phi_theta + 0.35 phi_p + 0.15 phi_F + 0.15 phi_grip))
# Signals reflex_rate and grasp_lost come from pcrc_nodes.core.grip.signal (the reaction node
# publishes them on pcrc/signals). The grip coefficients are our choice, not the thesis's.
name: anbot_grit_blasting_grip
title: ANBOT grit-blasting confidence, C1 plus grip (extension)
equation: "C = phi_w * (0.3 + 0.7 * (0.35 phi_theta + 0.35 phi_p + 0.15 phi_F + 0.15 phi_grip))  (4.38 + grip)"
t_ref: 0.1
signals:
  manipulability: {unit: "", description: "UR-10 manipulability w = sqrt(det(J J^T)) at tool0 (4.11)"}
  force: {unit: N, description: magnitude of the operator's force on the handlebars}
  blasting_angle: {unit: deg, description: "angle between nozzle axis and wall (0 = parallel, 90 = perpendicular)"}
  path_variation: {unit: deg, description: "angle between successive blasting-point velocity vectors p (4.31)"}
  bm: {unit: "0/1", description: movement-enable switch Bm}
  bb: {unit: "0/1", description: blast-enable switch Bb}
  reflex_rate: {unit: 1/min, description: "reflexive grip reactions (F_G leads F_H) per minute over the last 60 s"}
  grasp_lost: {unit: "0/1", description: "1 while Bm is held but the hand has been off the handlebar for 0.3 s"}
components:
  w:
    description: manipulability (critical)
    critical: true
    enable: [bm]
    rewards:
      - {shape: constant, tau: 0.01}      # (4.8); (4.18) misprints 0.1
    penalties:
      # Erratum (4.13): none above 0.15, maximum at 0.05 -> 0.1 / (1 + e^(58.89 (w - 0.1)))
      - {shape: logistic, input: manipulability, tau: 0.1, c: 0.1, s: -58.89, zero_at: 0.15, max_at: 0.05}
      # (4.16): mean change dw over 2 s; none at -0.005, maximum at -0.015 (4.15 swaps them)
      - {shape: logistic, input: manipulability, feature: mean_change, horizon: 2.0, tau: 0.1,
         c: -0.01, s: -588.89, zero_at: -0.005, max_at: -0.015}
  theta:
    description: blasting angle
    enable: [bm, bb]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: bell, input: blasting_angle, tau: 0.1, d: 60, g: 6, h: 1247730000, width: 20}
      - {shape: logistic, input: blasting_angle, feature: mean_abs_change, horizon: 2.0, tau: 0.1,
         c: 3.5, s: 5.8889, zero_at: 3, max_at: 4}
  p:
    description: variation in blasting path
    enable: [bm, bb]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: path_variation, tau: 0.1, c: 67.5, s: 0.1309, zero_at: 45, max_at: 90}
      # (4.36): printed s = 0.09148 gives 6 % at 30 deg rather than 5 %; kept as printed
      - {shape: logistic, input: path_variation, feature: deviation, horizon: 2.0, tau: 0.1,
         c: 60, s: 0.09148, zero_at: 30, max_at: 90}
  F:
    description: operator force
    enable: [bm]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: force, tau: 0.1, c: 75, s: 0.1178, zero_at: 50, max_at: 100}
      - {shape: logistic, input: force, feature: deviation, horizon: 2.0, tau: 0.1,
         c: 30, s: 0.2944, zero_at: 20, max_at: 40}
  grip:
    description: "operator's grip (extension beyond the thesis): reactions to unexpected robot behaviour, grasp"
    enable: [bm]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      # no penalty at one reflex a minute, maximum at four (c 2.5, s 1.963)
      - {shape: logistic, input: reflex_rate, tau: 0.1, zero_at: 1, max_at: 4}
      # hand off the bar while the movement switch is held: drains in ten 100 ms steps
      - {shape: constant, tau: 0.1, enable: [grasp_lost]}
confidence:
  c_min: 0.3
  weights: {theta: 0.35, p: 0.35, F: 0.15, grip: 0.15}
role_change:                               # table 5.1: grit-blasting 0.7
  c_thresh: 0.7
  alpha: -0.366
  beta: -7.33
