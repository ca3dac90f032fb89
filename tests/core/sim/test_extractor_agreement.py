"""The simulators' 10 Hz signal helpers agree with the live extractors fed the same streams."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

import numpy as np
import pytest

from pcrc_nodes.core.observe.extract import (
    BlastingExtractor,
    ForceExtractor,
    HoistExtractor,
    ManipulabilityExtractor,
    SignalSample,
    SwitchExtractor,
)
from pcrc_nodes.core.sim import anbot, hoist
from pcrc_nodes.core.sim.common import Track
from tests.core.sim.cache import anbot_scenario, hoist_scenario

_NS = 1_000_000_000
_STEP = _NS // 10


def _stamps(tr: Track) -> list[int]:
    return [round(float(t) * _NS) for t in tr.times]


def _held(samples: Iterable[SignalSample], ticks: np.ndarray) -> dict[str, np.ndarray]:
    """Per signal, the latest sample at or before each tick (ns)."""
    by: dict[str, list[tuple[int, float]]] = defaultdict(list)
    for stamp, name, value in samples:
        by[name].append((stamp, value))
    out = {}
    for name, pairs in by.items():
        pairs.sort(key=lambda p: p[0])
        st = np.array([p[0] for p in pairs])
        val = np.array([p[1] for p in pairs])
        idx = np.searchsorted(st, ticks, side="right") - 1
        out[name] = val[np.clip(idx, 0, None)]
    return out


@pytest.mark.parametrize("name", ["exp2", "normal"])
def test_anbot_signals_match_the_live_extractors(name: str) -> None:
    """manipulability, force, blasting angle, path error, path variation and switches."""
    sc = anbot_scenario(name)
    times, rows = anbot.anbot_signals(sc)
    ticks = np.round(times * _NS).astype(np.int64)
    tr = sc.tracks
    samples: list[SignalSample] = []
    man = ManipulabilityExtractor(anbot.arm())
    for s, q in zip(
        _stamps(tr["joint_states"]), tr["joint_states"].values["position"], strict=True
    ):
        samples += man.feed(s, q)
    force = ForceExtractor()
    for s, f in zip(
        _stamps(tr["handlebar_wrench"]), tr["handlebar_wrench"].values["force"], strict=True
    ):
        samples += force.feed(s, f)
    blast = BlastingExtractor(anbot.WALL, anbot.EXPECTED_LOOP, _STEP)
    pose = tr["nozzle_pose"]
    for s, p, o in zip(
        _stamps(pose), pose.values["position"], pose.values["orientation"], strict=True
    ):
        samples += blast.feed(s, p, o)
    sw = SwitchExtractor({"bm": (0, 1), "bb": (2, 3)})
    switches = tr["switches"]
    for s, bm, bb in zip(
        _stamps(switches), switches.values["bm"], switches.values["bb"], strict=True
    ):
        buttons = []
        for state in (int(bm), int(bb)):
            buttons += [int(state == 1), int(state == 2)]
        samples += sw.feed(s, buttons)
    live = _held(samples, ticks[:-1])  # the last tick's path variation waits for a later pose
    for key in (
        "manipulability",
        "force",
        "blasting_angle",
        "path_error",
        "path_variation",
        "bm",
        "bb",
    ):
        mine = np.array([r[key] for r in rows[:-1]])
        np.testing.assert_allclose(live[key], mine, atol=1e-9, err_msg=key)


def test_hoist_signals_match_the_live_extractor() -> None:
    """velocity, acceleration, handle force, leg distances and impact."""
    sc = hoist_scenario("collision")
    times, rows = hoist.hoist_signals(sc)
    ticks = np.round(times * _NS).astype(np.int64)
    tr = sc.tracks
    ex = HoistExtractor()
    samples: list[SignalSample] = []
    od = tr["odom"]
    for s, vx, vy in zip(_stamps(od), od.values["vx"], od.values["vy"], strict=True):
        samples += ex.odometry(s, float(vx), float(vy))
    for side in ("left", "right"):
        r = tr[f"range_{side}"]
        for s, m in zip(_stamps(r), r.values["range"], strict=True):
            samples += ex.range(s, side, float(m))
    for s, hit in zip(_stamps(tr["impact"]), tr["impact"].values["impact"], strict=True):
        samples += ex.impact(s, bool(hit))
    for s, f in zip(_stamps(tr["handle_wrench"]), tr["handle_wrench"].values["force"], strict=True):
        samples += ex.handle(s, f)
    live = _held(samples, ticks)
    for key in rows[0]:
        mine = np.array([r[key] for r in rows])
        np.testing.assert_allclose(live[key], mine, atol=1e-9, err_msg=key)
