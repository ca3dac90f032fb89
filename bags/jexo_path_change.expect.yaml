# Authority changes the live jexo_assist rules published (pcrc/authority), written by
# `python -m pcrc_nodes.bags.jexo record`; a replay of the bag's inputs must give them.
scenario: jexo_path_change
cell: jexo_assist
simulator: jexo/path_change
seed: 5
duration: 20.0
authority_changes:
- t: 0.01
  to: HUMAN
  rule: A4
- t: 2.02
  to: ROBOT
  rule: A1
- t: 5.19
  to: HUMAN
  rule: A2
- t: 6.19
  to: ROBOT
  rule: A1
- t: 11.51
  to: HUMAN
  rule: A2
- t: 12.51
  to: ROBOT
  rule: A1
