# Authority changes the live jexo_assist rules published (pcrc/authority), written by
# `python -m pcrc_nodes.bags.jexo record`; a replay of the bag's inputs must give them.
scenario: jexo_guided
cell: jexo_assist
simulator: jexo/guided
seed: 3
duration: 15.0
authority_changes:
- t: 0.01
  to: HUMAN
  rule: A4
- t: 4.8
  to: ROBOT
  rule: A1
- t: 7.4
  to: HUMAN
  rule: A1
