"""Driver profiles (``config/drivers/*.yaml``): a cell overlay mapping pcrc's inputs and its
mux output onto a real robot driver's own topic names, frames and types.

A profile names pcrc executables (``pcrc-blasting``, ``pcrc-mux`` ...), not node names, so one
profile applies to every cell that runs them: each node of the cell started from a listed
executable gets the profile's ROS 2 parameters (overriding the cell's) and remappings (added to
the cell's). Executables the cell does not run are skipped. A profile may also set
``use_sim_time`` (a real driver publishes no ``/clock``: false).
``pcrc up CELL --driver NAME`` applies one.
"""

from __future__ import annotations

from pathlib import Path

from pcrc_nodes.core.config.base import load
from pcrc_nodes.core.config.cell import DriverNode, DriverProfile
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, Cell, validation_context

__all__ = ["DriverNode", "DriverProfile", "apply_driver", "load_driver"]


def load_driver(name_or_path: str) -> tuple[DriverProfile, Path]:
    """Load a profile by path or by name (``config/drivers/<name>.yaml``), validated."""
    p = Path(name_or_path)
    if not p.suffix:
        p = ROOT / "config" / "drivers" / f"{name_or_path}.yaml"
    if not p.exists():
        known = sorted(f.stem for f in (ROOT / "config" / "drivers").glob("*.yaml"))
        raise ConfigError(f"{name_or_path}: no such driver profile; shipped: {', '.join(known)}")
    profile = load(p, DriverProfile, what="driver profile", context=validation_context())
    return profile, p


def apply_driver(cell: Cell, profile: DriverProfile) -> Cell:
    """``cell`` with the profile's parameters and remappings on the nodes it concerns."""
    nodes = []
    for spec in cell.nodes:
        over = profile.nodes.get(spec.executable)
        if over is None:
            nodes.append(spec)
            continue
        nodes.append(
            spec.model_copy(
                update={
                    "parameters": {**spec.parameters, **over.parameters},
                    "remappings": {**spec.remappings, **over.remappings},
                }
            )
        )
    update: dict[str, object] = {"nodes": nodes}
    if profile.use_sim_time is not None:
        update["use_sim_time"] = profile.use_sim_time
    return cell.model_copy(update=update)
