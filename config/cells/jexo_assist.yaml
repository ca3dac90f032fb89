# Jexo exoskeleton assist cell (an EXTENSION BEYOND THE THESIS): `pcrc up jexo_assist`.
# The simulated exoskeleton driver (pcrc-jexo-sim; replace it by the real driver publishing the
# same topics), the cell's rules A1-A4 with the guidance law (pcrc-jexo-assist: the authority
# source), and pcrc-mux gating the guidance: ROBOT = the exoskeleton guides (F_R forwarded),
# HUMAN = the mux's stop (all zeros) = transparent admittance. Rules: README "Exoskeleton cell
# (extension)"; every number below is a parameter of those rules.
cell: jexo_assist
description: Jexo exoskeleton guidance gated by grip reactions (extension)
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
  - name: jexo_assist
    executable: pcrc-jexo-assist
    case_study: false
    parameters:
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
