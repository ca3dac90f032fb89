"""The registry of pcrc's node executables that can run composed: what the launcher validates
cells against and what ``pcrc-container`` builds its nodes from."""

from __future__ import annotations

__all__ = ["COMPOSABLE"]

#: Executables whose node can run in a composed group (``pcrc-container``): executable ->
#: ``module:NodeClass``. The players (``pcrc-sim``, ``pcrc-signal-player``) are not: they shut
#: their context down when their stream ends, which would stop the whole group.
COMPOSABLE: dict[str, str] = {
    "pcrc-tracker": "pcrc_nodes.nodes.tracker_node:TrackerNode",
    "pcrc-aggregator": "pcrc_nodes.nodes.aggregator_node:AggregatorNode",
    "pcrc-arbiter": "pcrc_nodes.nodes.arbiter_node:ArbiterNode",
    "pcrc-manipulability": "pcrc_nodes.nodes.manipulability_node:ManipulabilityNode",
    "pcrc-force": "pcrc_nodes.nodes.force_node:ForceNode",
    "pcrc-blasting": "pcrc_nodes.nodes.blasting_node:BlastingNode",
    "pcrc-switches": "pcrc_nodes.nodes.switch_node:SwitchNode",
    "pcrc-hoist": "pcrc_nodes.nodes.hoist_node:HoistNode",
    "pcrc-grip-publisher": "pcrc_nodes.nodes.grip_publisher:GripPublisher",
    "pcrc-orientation": "pcrc_nodes.nodes.orientation_node:OrientationNode",
    "pcrc-grip-reaction": "pcrc_nodes.nodes.reaction_node:ReactionNode",
}
