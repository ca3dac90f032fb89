# C2 - Smart Hoist patient lifter, thesis ch. 4.3.2, eq. 4.39-4.52.
# C2 = (0.2 phi_v + 0.2 phi_F + 0.6 phi_delta) * phi_i * phi_a,  Cmin = 0
name: smart_hoist
title: Smart Hoist confidence (C2)
equation: "C2 = (0.2 phi_v + 0.2 phi_F + 0.6 phi_delta) * phi_i * phi_a  (4.52)"
t_ref: 0.1
signals:
  velocity: {unit: m/s, description: hoist speed}
  acceleration: {unit: m/s^2, description: hoist acceleration (penalised on its magnitude)}
  handle_force: {unit: N, description: magnitude of the operator's force on the handlebar}
  distance_left: {unit: m, description: distance from the left leg to the nearest wall}
  distance_right: {unit: m, description: distance from the right leg to the nearest wall}
  impact: {unit: "0/1", description: impact sensor triggered}
components:
  i:
    description: impact (critical); empties in one step while the sensor is triggered
    critical: true
    penalties:
      - {shape: constant, tau: 1.0, enable: [impact]}
  a:
    description: acceleration magnitude (critical)
    critical: true
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: acceleration, absolute: true, tau: 0.1, c: 3, s: 2.94, zero_at: 2, max_at: 4}
  v:
    description: velocity
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      # (4.46): c = 2.12 rounds 2.115; kept as printed
      - {shape: logistic, input: velocity, absolute: true, tau: 0.1, c: 2.12, s: 4.46, zero_at: 1.46, max_at: 2.77}
  F:
    description: operator force
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: handle_force, tau: 0.1, c: 15, s: 0.588, zero_at: 10, max_at: 20}
  delta:
    description: distance of the legs to the walls; enabled while a handlebar force is detected
    enable: ["handle_force > 1.0"]
    rewards:
      - {shape: constant, tau: 0.01}
    penalties:
      - {shape: logistic, input: distance_left, tau: 0.05, c: 0.25, s: -11.78, zero_at: 0.5, max_at: 0.0}
      - {shape: logistic, input: distance_right, tau: 0.05, c: 0.25, s: -11.78, zero_at: 0.5, max_at: 0.0}
confidence:
  c_min: 0.0
  weights: {v: 0.2, F: 0.2, delta: 0.6}
role_change:                               # table 5.1: hoist 0.8
  c_thresh: 0.8
  alpha: -0.366
  beta: -7.33
