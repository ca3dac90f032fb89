# Authority changes the live jexo_assist rules published (pcrc/authority), written by
# `python -m pcrc_nodes.bags.jexo record`; a replay of the bag's inputs must give them.
scenario: jexo_mixed
cell: jexo_assist
simulator: jexo/mixed
seed: 15
duration: 22.0
authority_changes:
- t: 0.01
  to: HUMAN
  rule: A4
- t: 5.2
  to: ROBOT
  rule: A1
- t: 5.31
  to: HUMAN
  rule: A2
- t: 6.31
  to: ROBOT
  rule: A1
- t: 7.8
  to: HUMAN
  rule: A1
- t: 9.9
  to: ROBOT
  rule: A1
- t: 12.11
  to: HUMAN
  rule: A3
- t: 14.11
  to: ROBOT
  rule: A1
- t: 15.9
  to: HUMAN
  rule: A1
- t: 17.5
  to: ROBOT
  rule: A1
- t: 18.57
  to: HUMAN
  rule: A2
- t: 19.57
  to: ROBOT
  rule: A1
