# Authority changes the live jexo_assist rules published (pcrc/authority), written by
# `python -m pcrc_nodes.bags.jexo record`; a replay of the bag's inputs must give them.
scenario: jexo_disturbance
cell: jexo_assist
simulator: jexo/disturbance
seed: 4
duration: 20.0
authority_changes:
- t: 0.01
  to: HUMAN
  rule: A4
- t: 4.1
  to: ROBOT
  rule: A1
- t: 4.89
  to: HUMAN
  rule: A3
- t: 6.89
  to: ROBOT
  rule: A1
- t: 9.07
  to: HUMAN
  rule: A3
- t: 11.07
  to: ROBOT
  rule: A1
