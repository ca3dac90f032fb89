"""The extractors' batch forms (a replay's, a stream at a time) give their per-sample
samples, in order, floats to the last bit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pcrc_nodes.core.observe.extract import (
    ForceExtractor,
    HoistExtractor,
    ManipulabilityExtractor,
    SwitchExtractor,
)
from pcrc_nodes.core.observe.kinematics import UR10


def _bits(samples: list[Any]) -> list[tuple[Any, ...]]:
    return [(s, n, repr(v), type(s), type(v)) for s, n, v in samples]


def test_manipulability_many_is_one_by_one() -> None:
    """J J^T and det over a stack give each pose's w, near-singular and zero poses included."""
    rng = np.random.default_rng(2)
    q = rng.uniform(-3.2, 3.2, (400, 6))
    q[:3] = [0.0] * 6, [0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0], [1e-9] * 6
    ex = ManipulabilityExtractor(UR10())
    stamps = list(range(100, 500))
    want = [x for k, s in enumerate(stamps) for x in ex.feed(s, q[k])]
    assert _bits(ex.feed_many(stamps, q)) == _bits(want)
    assert ex.robot.manipulability_many(np.zeros((0, 6))) == []


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # the 1e308 row
@pytest.mark.parametrize("cls", [ForceExtractor, HoistExtractor])
def test_force_norms_many_are_one_by_one(cls: type) -> None:
    """|F| of each wrench, at every scale and for zero, huge and NaN forces."""
    rng = np.random.default_rng(4)
    f = rng.standard_normal((500, 3)) * rng.choice([1e-200, 1e-3, 1.0, 1e3, 1e200], (500, 1))
    f[:3] = [0.0, 0.0, 0.0], [np.nan, 1.0, 2.0], [1e308, 1e308, 0.0]
    stamps = list(range(500))
    if cls is ForceExtractor:
        ex = ForceExtractor("force")
        want = [x for k, s in enumerate(stamps) for x in ex.feed(s, f[k])]
        got = ex.feed_many(stamps, f)
    else:
        want = [x for k, s in enumerate(stamps) for x in HoistExtractor.handle(s, f[k])]
        got = HoistExtractor.handle_many(stamps, f)
    assert _bits(got) == _bits(want)


def test_switches_many_are_one_by_one() -> None:
    """Each switch's enable with the panic contact winning, every button combination; rows
    too short for a switch raise as one at a time does."""
    ex = SwitchExtractor({"bm": (0, 1), "bb": (2, 3), "x": (4, -1)})
    rows = np.array([[(k >> i) & 1 for i in range(5)] for k in range(32)] * 3, dtype=np.int64)
    stamps = list(range(len(rows)))
    want = [x for k, s in enumerate(stamps) for x in ex.feed(s, rows[k].tolist())]
    assert _bits(ex.feed_many(stamps, rows)) == _bits(want)
    with pytest.raises(ValueError):
        ex.feed_many([0], np.zeros((1, 4), dtype=np.int64))


def test_odometry_many_is_one_by_one() -> None:
    """Speed and acceleration of each odometry sample, repeated and backward stamps included
    (no acceleration across them), as one at a time gives them."""
    rng = np.random.default_rng(6)
    vx, vy = rng.standard_normal(300).tolist(), rng.standard_normal(300).tolist()
    stamps = sorted(rng.integers(0, 10**9, 300).tolist())
    stamps[10] = stamps[9]
    stamps[20] = stamps[19] - 5
    one, many = HoistExtractor(), HoistExtractor()
    want = [x for s, a, b in zip(stamps, vx, vy, strict=True) for x in one.odometry(s, a, b)]
    assert _bits(many.odometry_many(stamps, vx, vy)) == _bits(want)
