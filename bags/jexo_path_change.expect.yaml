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
- t: 5.1
  to: ROBOT
  rule: A1
- t: 5.23
  to: HUMAN
  rule: A2
- t: 6.23
  to: ROBOT
  rule: A1
- t: 7.8
  to: HUMAN
  rule: A1
- t: 12.55
  to: ROBOT
  rule: A1
- t: 14.3
  to: HUMAN
  rule: A1
- t: 16.8
  to: ROBOT
  rule: A1
- t: 19.0
  to: HUMAN
  rule: A1
