"""In-process replay helpers: columns of samples, and extracting only the samples some tick
holds gives exactly the ticks of extracting them all."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.observe.blasting import ExpectedPath, WallPlane
from pcrc_nodes.core.observe.extract import BlastingExtractor, ForceExtractor, SwitchExtractor
from pcrc_nodes.core.stream.replay import Columns, Extractors, grid_signals, held_samples
from pcrc_nodes.core.stream.ticks import TickGrid

MS = 1_000_000
STEP = 100 * MS


def test_columns_read_as_a_sequence_of_samples() -> None:
    """Indexing, slicing, iteration and take give (stamp, fields) like a list of samples."""
    c = Columns([1, 5, 9], {"force": np.arange(9.0).reshape(3, 3), "b": np.array([1, 0, 1])})
    assert len(c) == 3
    stamp, f = c[1]
    assert stamp == 5 and f["force"].tolist() == [3.0, 4.0, 5.0] and f["b"] == 0
    assert [s for s, _ in c] == [1, 5, 9]
    assert c[1:].stamps.tolist() == [5, 9]
    assert c.take(np.array([True, False, True])).stamps.tolist() == [1, 9]
    with pytest.raises(ValueError, match="2 values for 3 stamps"):
        Columns([1, 2, 3], {"x": np.zeros(2)})


def test_held_mask_keeps_the_latest_sample_before_each_tick() -> None:
    """A sample is kept when a tick lies in [its stamp, the next stamp); the last always."""
    g = TickGrid(STEP)
    stamps = [10 * MS, 50 * MS, 100 * MS, 130 * MS, 199 * MS, 250 * MS, 260 * MS]
    # tick 100 is held by 100 (on the grid), tick 200 by 199; 10, 50, 130 and 250 hold none
    assert g.held_mask(stamps).tolist() == [False, False, True, False, True, False, True]
    with pytest.raises(ValueError, match="increase strictly"):
        g.held_mask([1, 1])


def _extractors() -> Extractors:
    wall = WallPlane(np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    path = ExpectedPath.rectangle_loop(0.2, 0.2, 0.6, 0.6)
    return Extractors(
        blasting=BlastingExtractor(wall, path, STEP),
        force=ForceExtractor("force"),
        switches=SwitchExtractor({"bm": (0, 1)}),
    )


def _stream(rng: np.random.Generator, field: str) -> list[tuple[int, dict[str, Any]]]:
    """About 3 s of samples at a random period (3-150 ms) with jitter below it, from a
    random offset, with random values."""
    period = int(rng.integers(3 * MS, 150 * MS))
    n = int(3_000 * MS // period)
    stamps = int(rng.integers(0, 300 * MS)) + np.arange(n) * period + rng.integers(0, period, n)
    out = []
    for s in stamps.tolist():
        if field == "force":
            f: dict[str, Any] = {"force": rng.uniform(-50, 50, 3)}
        elif field == "buttons":
            f = {"buttons": [int(rng.integers(0, 2)), 0]}
        else:  # the nozzle looks along -y at the wall (+90 deg about x), from anywhere
            f = {
                "position": np.array([rng.uniform(0, 1), 0.5, rng.uniform(0, 1)]),
                "orientation": np.array([np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)]),
            }
        out.append((s, f))
    return out


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_extracting_only_held_samples_gives_the_same_ticks(seed: int) -> None:
    """Random streams (any rates, offsets, jitter): the ticks and every held signal from the
    held samples equal those from every sample, bit for bit, the path variation included; and
    so do the ticks whether the engine is asked after every sample or less often."""
    rng = np.random.default_rng(seed)
    streams = {
        "handlebar/wrench": _stream(rng, "force"),
        "switches": _stream(rng, "buttons"),
        "nozzle/pose": _stream(rng, "pose"),
    }
    names = ["bm", "blasting_angle", "force", "path_error", "path_variation", "section"]
    every_sample = [(s, k, f) for k, v in streams.items() for s, f in v]
    full = grid_signals(_extractors().run(every_sample), names, STEP, every=1)
    held = grid_signals(_extractors().run(held_samples(streams, STEP)), names, STEP)
    assert len(full[0]) >= 20 and any(r["path_variation"] for r in full[1])
    assert held == full
    as_columns = {
        k: Columns([s for s, _ in v], {n: np.array([f[n] for _, f in v]) for n in v[0][1]})
        for k, v in streams.items()
    }
    assert grid_signals(_extractors().run(held_samples(as_columns, STEP)), names, STEP) == full
    # asking the engine for due ticks less often than after every sample changes nothing
    for every in (2, 7, 10**6):
        assert grid_signals(_extractors().run(every_sample), names, STEP, every=every) == full
