"""Simulated scenarios shared by the simulator tests, each generated once per session."""

from __future__ import annotations

from functools import cache

from pcrc_nodes.core.sim import anbot, hoist
from pcrc_nodes.core.sim.common import Scenario


@cache
def anbot_scenario(name: str, seed: int = 0) -> Scenario:
    """An ANBOT scenario."""
    return anbot.simulate(name, seed)


@cache
def hoist_scenario(name: str, seed: int = 0) -> Scenario:
    """A Smart Hoist scenario."""
    return hoist.simulate(name, seed)
