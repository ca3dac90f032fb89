"""The Jexo guidance geometry in plain floats (ClosedPath) gives guidance_force's numpy values
bit for bit, so the assist cell's per-sample path distances and F_R did not change."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.jexo.controller import Guide
from pcrc_nodes.core.jexo.guidance import (
    PATH_A,
    PATH_B,
    PATHS,
    ClosedPath,
    guidance_force,
    nearest_distances,
)
from pcrc_nodes.core.jexo.params import JexoParams

PARAMS = JexoParams()
_COORD = st.one_of(
    st.floats(-3.0, 3.0, allow_nan=False),
    st.sampled_from([0.0, -0.0, 1.0, -0.3, -0.42, -0.72, 0.5, 1e-12]),  # corners, on edges
)


def _same(path: np.ndarray, x: float, y: float, standoff: float | None) -> None:
    fr, d = guidance_force(np.array([x, y]), path, PARAMS, standoff)
    line = ClosedPath(path)
    assert line.distance(x, y) == float(np.linalg.norm(d))
    assert line.guidance(x, y, PARAMS, standoff) == tuple(fr.tolist())


@settings(max_examples=300, deadline=None)
@given(_COORD, _COORD, st.one_of(st.none(), st.floats(0.4, 0.6)), st.booleans())
def test_closed_path_equals_guidance_force_bit_for_bit(
    x: float, y: float, standoff: float | None, lower: bool
) -> None:
    """|D| and F_R at any point, on both loops, equal the numpy reference exactly."""
    _same(PATH_B if lower else PATH_A, x, y, standoff)


def test_closed_path_equals_guidance_force_on_many_points() -> None:
    """Exact on 20 000 seeded points near the loops (Hypothesis explores, this covers)."""
    rng = np.random.default_rng(7)
    pts = rng.normal([0.5, -0.36], 0.5, (10_000, 2))
    pts[::5] = np.round(pts[::5], 2)  # on the grid of the corners
    for path in (PATH_A, PATH_B):
        for x, y in pts.tolist():
            _same(path, x, y, 0.51)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(_COORD, _COORD), max_size=30), st.booleans())
def test_many_points_at_once_equal_one_at_a_time(
    points: list[tuple[float, float]], lower: bool
) -> None:
    """ClosedPath.distances (numpy over all points) equals distance point by point, exactly."""
    line = ClosedPath(PATH_B if lower else PATH_A)
    xs = np.array([p[0] for p in points], dtype=float)
    ys = np.array([p[1] for p in points], dtype=float)
    assert line.distances(xs, ys) == [line.distance(x, y) for x, y in points]


def test_many_points_with_nan_equal_one_at_a_time() -> None:
    """A NaN point gives NaN both ways; the points around it are unaffected."""
    line = ClosedPath(PATH_A)
    xs, ys = np.array([0.2, np.nan, 0.7]), np.array([0.1, 0.0, np.nan])
    got = line.distances(xs, ys)
    one = [line.distance(x, y) for x, y in zip(xs.tolist(), ys.tolist(), strict=True)]
    assert np.array_equal(got, one, equal_nan=True) and np.isnan(got[1:]).all()


def test_guide_picks_the_path_the_numpy_distances_pick() -> None:
    """Guide.nearest and the distances the assist cell uses are the numpy ones."""
    g = Guide(PARAMS, (PATH_A, PATH_B))
    rng = np.random.default_rng(3)
    for p in rng.normal([0.5, -0.36], 0.4, (2000, 2)):
        ref = [float(np.linalg.norm(guidance_force(p, q, PARAMS)[1])) for q in (PATH_A, PATH_B)]
        assert g.distances(p) == ref
        assert g.nearest(p) == int(np.argmin(ref))


def test_a_degenerate_path_is_refused() -> None:
    """A repeated corner (a segment of length 0) or a non-finite corner is a ValueError."""
    with pytest.raises(ValueError, match="length 0"):
        ClosedPath(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))
    with pytest.raises(ValueError, match="finite"):
        ClosedPath(np.array([[0.0, np.nan], [1.0, 0.0]]))


def test_nearest_distances_are_the_least_distance_bit_for_bit() -> None:
    """``nearest_distances`` gives ``min`` of each path's ``distance``, float for float, for
    points near and far, on a path, midway between the two loops (a tie) and NaN."""
    rng = np.random.default_rng(11)
    xs = np.concatenate(
        [rng.uniform(-0.5, 1.5, 3000), [0.5, 0.25, 0.7, 0.0, np.nan, 0.3], rng.uniform(0, 1, 200)]
    )
    ys = np.concatenate(
        [rng.uniform(-1.0, 0.5, 3000), [-0.36, -0.3, 0.0, -0.42, 0.1, np.nan], np.full(200, -0.36)]
    )
    lines = [ClosedPath(p) for p in PATHS]
    want = [min(line.distance(x, y) for line in lines) for x, y in zip(xs, ys, strict=True)]
    got = nearest_distances(lines, xs, ys)
    assert [repr(v) for v in got] == [repr(v) for v in want]
    assert nearest_distances(lines, np.zeros(0), np.zeros(0)) == []
