"""The per-sample blasting geometry in plain floats equals, bit for bit, the numpy expressions it
replaced (the same sums in the same order): blasting point and angle, the nearest point of the
expected path and the path variation, over Hypothesis-drawn poses, walls and paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.model.windows import path_variation_deg
from pcrc_nodes.core.observe.blasting import (
    ExpectedPath,
    PathVariation,
    WallPlane,
    blasting_angle_deg,
    blasting_uv,
    pose_geometry,
    quat_axis_z,
)
from pcrc_nodes.core.observe.extract import BlastingExtractor

_F = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
VEC3 = st.tuples(_F, _F, _F)
QUAT = st.tuples(_F, _F, _F, _F).filter(lambda q: math.sqrt(sum(x * x for x in q)) > 1e-3)


def _wall(angle: float, origin: tuple[float, float, float]) -> WallPlane:
    c, s = math.cos(angle), math.sin(angle)
    return WallPlane(np.array(origin), np.array([c, s, 0.0]), np.array([0.0, 0.0, 1.0]))


# --- the numpy expressions the float code replaced (the reference) ---------------------------


def _axis_ref(q: tuple[float, ...]) -> np.ndarray:
    x, y, z, w = np.asarray(q, dtype=float)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)])


def _point_ref(p: np.ndarray, d: np.ndarray, wall: WallPlane) -> np.ndarray | None:
    n = wall.normal
    denom = float(d @ n)
    if abs(denom) < 1e-9 * max(1.0, float(np.linalg.norm(d))):
        return None
    t = float((wall.origin - p) @ n) / denom
    if t < 0:
        return None
    q = p + t * d - wall.origin
    return np.array([q @ wall.u, q @ wall.v])


def _nearest_ref(path: ExpectedPath, p: np.ndarray) -> tuple[float, int, float, list[float]]:
    a, d = path.vertices[:-1], path.vertices[1:] - path.vertices[:-1]
    len2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / len2, 0.0, 1.0)
    proj = a + t[:, None] * d
    dist = np.linalg.norm(proj - p, axis=1)
    i = int(np.argmin(dist))
    s0 = np.concatenate([[0.0], np.cumsum(np.sqrt(len2))[:-1]])
    return (
        float(dist[i]),
        int(path.sections[i]),
        float(s0[i] + t[i] * math.sqrt(len2[i])),
        [*proj[i].tolist()],
    )


@settings(max_examples=400, deadline=None)
@given(QUAT, VEC3, st.floats(-math.pi, math.pi), VEC3)
def test_point_and_angle_equal_the_numpy_expressions(
    q: tuple[float, ...], p: tuple[float, ...], angle: float, origin: tuple[float, float, float]
) -> None:
    wall = _wall(angle, origin)
    ref_axis = _axis_ref(q)
    axis = quat_axis_z(np.array(q))
    assert list(axis) == ref_axis.tolist()
    ref = _point_ref(np.array(p), ref_axis, wall)
    got = blasting_uv(np.array(p), axis, wall)
    assert (got is None) == (ref is None)
    if ref is not None:
        assert list(got or ()) == ref.tolist()
    nd = float(np.linalg.norm(ref_axis))
    ref_angle = math.degrees(math.asin(min(1.0, abs(float(ref_axis @ wall.normal)) / nd)))
    assert blasting_angle_deg(axis, wall) == ref_angle


@settings(max_examples=400, deadline=None)
@given(st.tuples(_F, _F), _F, _F, st.floats(0.1, 5.0), st.floats(0.1, 5.0))
def test_nearest_equals_the_numpy_expressions(
    p: tuple[float, float], left: float, bottom: float, width: float, height: float
) -> None:
    path = ExpectedPath.rectangle_loop(left, bottom, width, height)
    near = path.nearest(p)
    assert (near.distance, near.section, near.s, near.point.tolist()) == _nearest_ref(
        path, np.array(p)
    )


@settings(max_examples=200, deadline=None)
@given(st.lists(st.one_of(st.none(), st.tuples(_F, _F)), min_size=2, max_size=40))
def test_path_variation_of_tuples_equals_that_of_arrays(
    points: list[tuple[float, float] | None],
) -> None:
    """Tuples take the float path; lists take numpy's (as before): the same p each tick."""
    fast, slow = PathVariation(), PathVariation()
    for k, b in enumerate(points):
        assert fast.update(k * 0.1, b) == slow.update(k * 0.1, None if b is None else [*b])


@given(st.tuples(_F, _F), st.tuples(_F, _F))
def test_path_variation_deg_of_tuples_equals_that_of_arrays(
    a: tuple[float, float], b: tuple[float, float]
) -> None:
    assert path_variation_deg(a, b) == path_variation_deg(np.array(a), np.array(b))


@pytest.mark.parametrize("bad", [[0.0, float("nan"), 1.0], (1.0, 2.0), [1, 2, 3, 4]])
def test_bad_vectors_keep_their_errors(bad: object) -> None:
    wall = _wall(0.0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="nozzle position: expected 3 finite numbers"):
        blasting_uv(bad, (0.0, 1.0, 0.0), wall)  # type: ignore[arg-type]


def test_a_stamp_days_ahead_costs_bounded_work() -> None:
    """A pose stamped days after the last one (a stamp the wire-range probe drew: sec
    12 310 934) gives at most ``max_catch_up`` path-variation ticks, the newest, not one per
    0.1 s of the gap (10^8 of them stalled the blasting node for minutes)."""
    from pcrc_nodes.core.observe.extract import BlastingExtractor

    wall = _wall(0.0, (0.0, 0.0, 0.0))
    ex = BlastingExtractor(wall, ExpectedPath.rectangle_loop(0.2, 0.3, 1.1, 0.7), 100_000_000)
    q = (0.7071067811865476, 0.0, 0.0, 0.7071067811865476)  # the nozzle along +y: at the wall
    ex.feed(1_000_000_000, np.array([0.5, -1.0, 0.6]), np.array(q))
    late = 12_310_934 * 1_000_000_000 + 12_310_934
    out = ex.feed(late, np.array([0.5, -1.0, 0.7]), np.array(q))
    ticks = [t for t, name, _ in out if name == "path_variation"]
    assert len(ticks) == 100 and ticks[-1] == late // 100_000_000 * 100_000_000
    assert ex.hold.skipped == (late - 1_000_000_000) // 100_000_000 - 100


# --- many poses at once (a replay's batch form) -------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(VEC3, QUAT), min_size=1, max_size=40),
    st.floats(-math.pi, math.pi),
    VEC3,
)
def test_pose_geometry_is_the_one_pose_geometry(
    poses: list[tuple[tuple[float, ...], tuple[float, ...]]],
    angle: float,
    origin: tuple[float, float, float],
) -> None:
    """pose_geometry gives, pose by pose, quat_axis_z + blasting_uv + blasting_angle_deg, and
    nearest_many the nearest distance and section, to the last bit (misses included)."""
    wall = _wall(angle, origin)
    path = ExpectedPath.rectangle_loop(-1.0, -0.5, 2.0, 1.0)
    pos = np.array([p for p, _ in poses])
    ori = np.array([q for _, q in poses])
    geo = pose_geometry(pos, ori, wall)
    assert geo is not None
    dist, sec = path.nearest_many(np.where(geo.hits, geo.u, 0.0), np.where(geo.hits, geo.v, 0.0))
    for k, (p, q) in enumerate(poses):
        axis = quat_axis_z(q)
        uv = blasting_uv(p, axis, wall)
        assert repr(geo.angle[k]) == repr(blasting_angle_deg(axis, wall))
        assert bool(geo.hits[k]) is (uv is not None)
        if uv is not None and all(map(math.isfinite, uv)):
            assert (repr(float(geo.u[k])), repr(float(geo.v[k]))) == (repr(uv[0]), repr(uv[1]))
            near = path.nearest(uv)
            assert (repr(dist[k]), sec[k]) == (repr(near.distance), near.section)


def test_pose_geometry_refuses_what_one_pose_refuses() -> None:
    """A pose the one-pose code raises on (not finite, a zero quaternion) gives None: the
    extractor then feeds the poses one at a time, which raise as before."""
    wall = _wall(0.3, (0.0, 1.0, 0.0))
    good = ([0.1, 0.0, 0.2], [0.0, 0.7071067811865476, 0.0, 0.7071067811865476])
    for bad in (([np.nan, 0.0, 0.0], good[1]), (good[0], [0.0, 0.0, 0.0, 0.0])):
        pos, ori = np.array([good[0], bad[0]]), np.array([good[1], bad[1]])
        assert pose_geometry(pos, ori, wall) is None
        ex = BlastingExtractor(wall, ExpectedPath.rectangle_loop(0, 0, 1, 1), 100_000_000)
        with pytest.raises(ValueError):
            ex.feed_many([1, 2], pos, ori)
