"""Pure, seeded simulators of the thesis's cells: numpy tracks of what each driver publishes.

Each cell module has ``simulate(scenario, seed) -> Scenario`` and a helper that turns a
scenario into the case study's model signals on the 10 Hz tick grid, the way the live
extractor nodes do.
"""

from __future__ import annotations

from pcrc_nodes.core.sim.common import Scenario, Track

__all__ = ["Scenario", "Track"]
