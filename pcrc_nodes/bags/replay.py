"""Replay a recorded bag through the core, in process: the deterministic half of CI's replay."""

from __future__ import annotations

import functools
from pathlib import Path

from pcrc_nodes.bags.reader import BagContents
from pcrc_nodes.core.config.geometry import load_blasting
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult
from pcrc_nodes.core.observe.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.stream.replay import Extractors, grid_signals
from pcrc_nodes.launch.cell import ROOT

__all__ = ["anbot_geometry", "extractors_for", "replay", "replay_signals"]

_NS = 1_000_000_000


def anbot_geometry(params_file: Path | None = None) -> tuple[WallPlane, ExpectedPath]:
    """The wall and expected path of the blasting extractor's ROS parameter file (parsed once
    per file version: a replay of a short bag would otherwise spend a tenth of its time
    here)."""
    path = params_file or ROOT / "config" / "params" / "anbot.yaml"
    try:
        version = path.stat().st_mtime_ns
    except OSError:
        version = -1  # let the read below name the problem
    return _geometry(path, version)


@functools.lru_cache(maxsize=8)
def _geometry(path: Path, _version: int) -> tuple[WallPlane, ExpectedPath]:
    geometry = load_blasting(path)
    return geometry.wall(), geometry.path()


def extractors_for(bag: BagContents, step_ns: int) -> tuple[Extractors, bool]:
    """The cell's extractors for the streams in ``bag`` and whether recorded pcrc/signals are
    model input (only for cells that publish model signals directly, like the maze)."""
    streams = bag.streams
    if "nozzle/pose" in streams or "joint_states" in streams:
        wall, expected = anbot_geometry()
        return Extractors.anbot(wall, expected, step_ns), False
    if "hoist/odom" in streams:
        return Extractors.smart_hoist(), False
    return Extractors(), True


def replay_signals(
    bag: BagContents, case: CaseStudy, *, held_only: bool = True
) -> tuple[list[float], list[dict[str, float]]]:
    """The case study's signals extracted from the bag's driver data, on the live tick grid.

    ``held_only`` extracts only the driver samples some tick holds (``held_streams``), which
    gives the same ticks as extracting every sample, as the live nodes do (``False``)."""
    step_ns = round(case.role_change.t_step * _NS)
    extractors, signals = extractors_for(bag, step_ns)
    names = sorted(Pipeline(case).signals)
    streams = bag.driver_streams(signals=signals, held_ns=step_ns if held_only else None)
    return grid_signals(extractors.run_streams(streams), names, step_ns)


def replay(bag: BagContents, case: CaseStudy, *, held_only: bool = True) -> list[TickResult]:
    """The model's decisions for the bag's driver data, on the live tick grid."""
    pipe = Pipeline(case)
    times, rows = replay_signals(bag, case, held_only=held_only)
    return [pipe.step(t, row) for t, row in zip(times, rows, strict=True)]
