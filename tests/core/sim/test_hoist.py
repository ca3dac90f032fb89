"""Smart Hoist simulator: streams, scenarios and the C2 outcome of a collision."""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult
from pcrc_nodes.core.sim import hoist
from pcrc_nodes.core.sim.common import Scenario
from tests.core.sim.cache import hoist_scenario

C2 = Path(__file__).resolve().parents[3] / "config" / "smart_hoist.yaml"


def scenario(name: str, seed: int = 0) -> Scenario:
    """Each scenario is simulated once."""
    return hoist_scenario(name, seed)


@cache
def signals(name: str) -> tuple[np.ndarray, list[Mapping[str, float]]]:
    """C2 signals of a scenario on the 10 Hz grid."""
    return hoist.hoist_signals(scenario(name))


@cache
def run(name: str) -> list[TickResult]:
    """A scenario through the C2 pipeline."""
    times, rows = signals(name)
    pipe = Pipeline(load_case_study(C2))
    return [pipe.step(float(t), r) for t, r in zip(times, rows, strict=True)]


def column(name: str, key: str) -> np.ndarray:
    """One C2 signal of a scenario."""
    return np.array([r[key] for r in signals(name)[1]])


@pytest.mark.parametrize("name", hoist.SCENARIOS)
def test_streams_and_rates(name: str) -> None:
    """odom and handle wrench at 50 Hz, ranges and impact at 20 Hz."""
    tr = scenario(name).tracks
    assert set(tr) == {"odom", "range_left", "range_right", "impact", "handle_wrench"}
    assert tr["odom"].rate == pytest.approx(50.0)
    assert tr["handle_wrench"].rate == pytest.approx(50.0)
    for k in ("range_left", "range_right", "impact"):
        assert tr[k].rate == pytest.approx(20.0)
    assert set(tr["odom"].values) == {"x", "y", "yaw", "vx", "vy", "wz"}
    assert set(np.unique(tr["impact"].values["impact"])) <= {0, 1}


@pytest.mark.parametrize("name", hoist.SCENARIOS)
def test_route_goes_through_both_doorways(name: str) -> None:
    """Every run starts in room A, crosses into the corridor through door A and back into
    room B through door B, and ends in room B."""
    od = scenario(name).tracks["odom"].values
    x, y = od["x"], od["y"]
    assert x[0] < 4.0 < 4.2 < x[-1]
    assert y[0] < 4.0 and y[-1] < 4.0
    assert np.all((x > 0.0) & (x < 8.2) & (y > 0.0) & (y < 5.8))
    crossing = np.flatnonzero(np.diff(np.sign(y - 4.1)) != 0)
    for door in hoist.DOORS:
        assert np.any(np.abs(x[crossing] - door[0]) < 0.55), door


def test_normal_is_calm_and_hurried_is_not() -> None:
    """normal stays under 1.46 m/s and 2 m/s^2; hurried exceeds both."""
    assert column("normal", "velocity").max() < 1.46
    assert column("normal", "acceleration").max() < 2.0
    assert column("hurried", "velocity").max() > 1.46
    assert np.abs(column("hurried", "acceleration")).max() > 2.0
    assert column("normal", "impact").max() == 0.0
    assert column("hurried", "impact").max() == 0.0


def test_doorway_brings_the_legs_close_to_the_walls() -> None:
    """Passing the 1.2 m doorway the 0.7 m base has under 0.5 m each side."""
    d = np.minimum(column("normal", "distance_left"), column("normal", "distance_right"))
    assert 0.1 < d.min() < 0.5


def test_collision_drops_c2_to_zero_and_it_stays_there() -> None:
    """collision: C2 is high before the impact, 0 from the impact tick on."""
    times, _ = signals("collision")
    hit = column("collision", "impact")
    assert hit.any()
    first = int(np.argmax(hit > 0))
    res = run("collision")
    C = np.array([r.state.C for r in res])
    assert C[:first].min() > 0.8
    assert C[first:].max() < 1e-9
    assert res[first].phi["i"] < 1e-9
    assert 3.0 < times[first] < times[-1] - 3.0


def test_scenarios_are_seeded() -> None:
    """Same seed, same odometry; unknown names are rejected."""
    a, b = hoist.simulate("normal", 3), hoist.simulate("normal", 3)
    np.testing.assert_array_equal(a.tracks["odom"].values["x"], b.tracks["odom"].values["x"])
    with pytest.raises(ValueError, match="unknown hoist scenario"):
        hoist.simulate("sprint")
