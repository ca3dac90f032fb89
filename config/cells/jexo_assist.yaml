# Jexo exoskeleton assist cell (an EXTENSION BEYOND THE THESIS): `pcrc up jexo_assist`.
# The simulated exoskeleton driver (pcrc-jexo-sim; replace it by the real driver publishing the
# same topics), the grip chain fed the driver's raw TMMAS frames (grip publisher, orientation,
# reaction), the confidence chain of config/jexo_assist.yaml (trackers a and grip, aggregator,
# arbiter), the cell's rules A1-A4 with the guidance law (pcrc-jexo-assist) and pcrc-mux gating
# the guidance. The arbiter's decision is an input of the rules (its authority is remapped to
# pcrc/arbiter/authority): ROBOT = the exoskeleton guides (F_R forwarded), HUMAN = the mux's stop
# (all zeros) = transparent admittance; detected events and bad grip input override it, and
# jexo_assist publishes the cell's authority on pcrc/authority. Rules: docs/guides/exoskeleton.md
# ("Who guides"); every number below is a parameter of those rules.
cell: jexo_assist
description: Jexo exoskeleton guidance gated by confidence and grip reactions (extension)
namespace: /jexo
case_study: config/jexo_assist.yaml
use_sim_time: true
restart: {policy: on-failure, max_restarts: 3}
nodes:
  - name: jexo_simulator
    executable: pcrc-jexo-sim
    case_study: false
    parameters: {scenario: mixed, seed: 0, duration: 60.0, rate: 1.0, guidance_topic: jexo/guidance,
                 command_timeout: 0.1}
  - name: grip_publisher
    executable: pcrc-grip-publisher
    case_study: false
    parameters:
      source: topic           # the driver's raw frames, as a hardware driver delivers them
      raw_topic: jexo/grip/raw
      adopt_tare: true        # the driver's pre-session tare on grip/tare_sum
      auto_tare: false
      dead_after_s: 0.5       # A4: constant / frozen frames (sensor_ok = 0 on grip/sum)
  - name: orientation_node
    executable: pcrc-orientation
    case_study: false
    parameters: {train_subjects: 4, seed: 0, rate_hz: 10.0}
  - name: reaction_node
    executable: pcrc-grip-reaction
    case_study: false
    parameters:
      decide_s: 0.5           # decided 0.5 s after the grip onset (the offline default waits 1.2 s)
      force_search_s: 0.5     # F_H onset searched +-0.5 s around it
      rate_hz: 50.0
      switch_signal: bm
  - {name: tracker_a, executable: pcrc-tracker, parameters: {component: a}}
  - {name: tracker_grip, executable: pcrc-tracker, parameters: {component: grip}}
  - {name: aggregator, executable: pcrc-aggregator}
  - name: arbiter
    executable: pcrc-arbiter
    # No enabling switch on the Jexo. Its gate's stale -> ROBOT is no confidence decision for
    # jexo_assist (SAFE within arbiter_timeout_s of model time); a longer budget than the
    # ANBOT's keeps a loaded machine's hiccup from latching the arbiter (it then needs ~/rearm).
    parameters: {require_switch: false, confidence_budget: 2.0}
    remappings: {pcrc/authority: pcrc/arbiter/authority,
                 pcrc/robot_in_control: pcrc/arbiter/robot_in_control}
  - name: jexo_assist
    executable: pcrc-jexo-assist
    case_study: false
    parameters:
      confidence_topic: pcrc/arbiter/authority
      signal_step: 0.1         # pcrc/signals on the trackers' 0.1 s grid
      arbiter_timeout_s: 0.5  # A1: the confidence decision at most this old (model time)
      event_delay_s: 0.05     # a reaction decided at t_d is acted on from t_d + 0.05 s
      confidence_delay_s: 0.2 # the arbiter's decision stamped t_c counts from t_c + 0.2 s
      stale_s: 0.1            # A4: frames stopping
      saturated_cells: 40     # A4: saturated frame
      saturated_s: 0.2
      dead_budget_s: 0.5      # A4: constant / frozen frames (the grip publisher's budget)
      recover_s: 2.0          # A4: healthy this long before events count again
      resume_band_m: 0.05     # A1
      resume_settle_s: 0.5    # A1
      human_hold_s: 1.0       # A2
      unexpected_hold_s: 2.0  # A3
  - name: guidance_mux
    executable: pcrc-mux
    case_study: false
    parameters:
      msg_type: float64_multi_array
      sources: [guide]
      source_topics: [jexo/guidance/robot]
      source_roles: [ROBOT]
      output_topic: jexo/guidance
      output_rate: 125.0
      command_timeout: 0.1
      authority_timeout: 0.5
      authority_source: jexo_assist
      switch_hold: 0.2
      stop_size: 3
