"""Blasting geometry on a wall: blasting point, blasting angle, path variation, path error.

A wall is a plane with 2-D coordinates ``(u, v)`` (m) along two orthonormal in-plane axes;
its normal ``u x v`` points out of the wall, towards the robot. The nozzle axis is the +z
axis of the nozzle pose; the blasting point is where it meets the wall. The blasting angle is
the angle between the axis and the wall: 0 deg parallel, 90 deg perpendicular (thesis 4.3.1).
The path variation p (4.31) is the angle between successive blasting-point velocities, and the
path error a (5.18) is the distance from the blasting point to the expected path polyline.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcrc_nodes.core.model.windows import path_variation_deg

__all__ = [
    "ExpectedPath",
    "Nearest",
    "PathVariation",
    "PoseFrames",
    "PoseGeometry",
    "WallPlane",
    "blasting_angle_deg",
    "blasting_point",
    "blasting_uv",
    "matrix_from_quat_xyzw",
    "nozzle_axis",
    "pose_from_xyz_quat",
    "pose_geometry",
    "quat_axis_z",
]

FloatArray = NDArray[np.float64]

#: Below this cosine the nozzle axis counts as parallel to the wall (no blasting point).
_PARALLEL = 1e-9


def _vec(x: ArrayLike, n: int, what: str) -> FloatArray:
    a = np.asarray(x, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: expected {n} finite numbers, got {a.tolist()!r}")
    return a


def _floats(x: ArrayLike, n: int, what: str) -> list[float]:
    """``x`` as ``n`` finite Python floats, with the checks and errors of `_vec`. A 1-D float
    array, a list or a tuple of floats is read without building an array: the geometry of every
    pose sample is computed in plain floats, each sum in the order numpy's dot and norm take it
    for these lengths (a left-to-right sum, no fused multiply-add), so the results are the
    same bit for bit, at a fraction of the cost of numpy's per-call overhead on 2- and
    3-vectors."""
    vals: list[float] | None = None
    if isinstance(x, np.ndarray):
        if type(x) is np.ndarray and x.shape == (n,) and x.dtype == np.float64:
            vals = x.tolist()
    elif (
        isinstance(x, (list, tuple))
        and type(x) in (list, tuple)
        and len(x) == n
        and all(isinstance(v, float) for v in x)
    ):
        vals = [float(v) for v in x]
    if vals is None or not all(map(math.isfinite, vals)):
        out: list[float] = _vec(x, n, what).tolist()  # (or its error)
        return out
    return vals


def _two_floats(x: object) -> tuple[float, float] | None:
    """``x`` as 2 Python floats if it is a 2-vector of floats (a tuple or a float array),
    checked for nothing else; None otherwise."""
    if type(x) is tuple and len(x) == 2 and all(isinstance(v, float) for v in x):
        return float(x[0]), float(x[1])
    if type(x) is np.ndarray and x.shape == (2,) and x.dtype == np.float64:
        a, b = x.tolist()
        return a, b
    return None


def _dot3(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@dataclass(frozen=True, slots=True, eq=False)
class WallPlane:
    """A wall plane through ``origin`` spanned by the unit axes ``u`` (along) and ``v`` (up)."""

    origin: FloatArray = field(default_factory=lambda: np.zeros(3))
    u: FloatArray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    v: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    _normal: FloatArray = field(init=False, repr=False, default_factory=lambda: np.zeros(3))
    #: origin, u, v and the normal as Python floats (the per-sample geometry reads these)
    _f: tuple[tuple[float, ...], ...] = field(init=False, repr=False, default=())

    def __post_init__(self) -> None:
        o, u, v = (
            _vec(x, 3, n) for x, n in ((self.origin, "origin"), (self.u, "u"), (self.v, "v"))
        )
        with np.errstate(over="ignore"):  # a huge axis has an infinite norm: not a unit one
            unit = abs(np.linalg.norm(u) - 1) <= 1e-6 and abs(np.linalg.norm(v) - 1) <= 1e-6
        if not unit:
            raise ValueError("wall axes u and v must be unit vectors")
        if abs(float(u @ v)) > 1e-6:
            raise ValueError("wall axes u and v must be orthogonal")
        object.__setattr__(self, "origin", o)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "v", v)
        n = np.array(
            [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        )
        object.__setattr__(self, "_normal", n)
        object.__setattr__(self, "_f", tuple(tuple(a.tolist()) for a in (o, u, v, n)))

    @property
    def normal(self) -> FloatArray:
        """Unit normal ``u x v``, pointing out of the wall (computed once: it is on the hot path
        of every pose sample)."""
        return self._normal

    def to_wall(self, p: ArrayLike) -> FloatArray:
        """2-D wall coordinates ``(u, v)`` of a 3-D point (projected onto the plane)."""
        d = np.asarray(p, dtype=float) - self.origin
        return np.array([d @ self.u, d @ self.v])

    def wall_uv(self, p: Sequence[float]) -> tuple[float, float]:
        """`to_wall` of a point given as 3 floats, in plain floats (the same values)."""
        o, u, v, _n = self._f
        d = (p[0] - o[0], p[1] - o[1], p[2] - o[2])
        return _dot3(d, u), _dot3(d, v)

    def to_world(self, uv: ArrayLike) -> FloatArray:
        """3-D point of the wall at 2-D coordinates ``uv``."""
        a = np.asarray(uv, dtype=float)
        return np.asarray(self.origin + a[..., :1] * self.u + a[..., 1:2] * self.v)

    def distance(self, p: ArrayLike) -> float:
        """Signed distance of a 3-D point from the wall (> 0 in front of it)."""
        return float((np.asarray(p, dtype=float) - self.origin) @ self.normal)


def _unit_quat(q: ArrayLike) -> tuple[float, float, float, float]:
    x, y, z, w = _floats(q, 4, "quaternion")
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n < 1e-9:
        raise ValueError("quaternion has zero norm")
    return x / n, y / n, z / n, w / n


def matrix_from_quat_xyzw(q: ArrayLike) -> FloatArray:
    """Rotation matrix of a quaternion (x, y, z, w); it is normalised first."""
    x, y, z, w = _unit_quat(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_axis_z(q: ArrayLike) -> tuple[float, float, float]:
    """The third column of `matrix_from_quat_xyzw` (the +z axis), as 3 floats."""
    x, y, z, w = _unit_quat(q)
    return 2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)


def pose_from_xyz_quat(values: Sequence[float], what: str = "pose") -> FloatArray:
    """A 4x4 pose from ``[x, y, z, qx, qy, qz, qw]`` (m; a unit quaternion, |q| within 1e-3
    of 1, normalised)."""
    a = _vec(values, 7, what)
    norm = float(np.linalg.norm(a[3:]))
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f"{what}: quaternion {a[3:].tolist()} is not unit (|q| = {norm:.4f})")
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat_xyzw(a[3:])
    T[:3, 3] = a[:3]
    return T


@dataclass(frozen=True, slots=True, eq=False)
class PoseFrames:
    """Where an incoming tool pose lives, so the nozzle pose in the wall frame is
    ``T_wall_nozzle = base @ T_pose @ tool``.

    ``base`` is the pose of the incoming pose's header frame in the wall frame (T_wall_base:
    for the UR driver's ``tcp_pose_broadcaster/pose`` the controller's ``base`` frame, which is
    ``base_link`` turned by 180 deg about z); ``tool`` the pose of the nozzle tip in the frame
    the incoming pose describes (T_tcp_nozzle: the TCP set on the pendant, ``tool0_controller``;
    identity when the pendant's TCP is the nozzle tip). Both identity: poses already are the
    nozzle in the wall frame (the simulators' ``nozzle/pose``).
    """

    base: FloatArray = field(default_factory=lambda: np.eye(4))
    tool: FloatArray = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        for name in ("base", "tool"):
            T = np.asarray(getattr(self, name), dtype=float)
            R = T[:3, :3] if T.shape == (4, 4) else None
            if (
                R is None
                or not np.all(np.isfinite(T))
                or not np.allclose(R @ R.T, np.eye(3), atol=1e-6)
                or not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0])
            ):
                raise ValueError(f"{name}: expected a 4x4 rigid transform, got {T.tolist()!r}")
            object.__setattr__(self, name, T)

    @property
    def identity(self) -> bool:
        """True when poses pass unchanged."""
        return bool(np.array_equal(self.base, np.eye(4)) and np.array_equal(self.tool, np.eye(4)))

    def nozzle_in_wall(
        self, position: ArrayLike, orientation_xyzw: ArrayLike
    ) -> tuple[FloatArray, FloatArray]:
        """(nozzle position, nozzle rotation matrix) in the wall frame of one incoming pose."""
        T = np.eye(4)
        T[:3, :3] = matrix_from_quat_xyzw(orientation_xyzw)
        T[:3, 3] = _vec(position, 3, "position")
        W = self.base @ T @ self.tool
        return W[:3, 3], W[:3, :3]


def nozzle_axis(orientation_xyzw: ArrayLike) -> FloatArray:
    """The nozzle axis: the +z axis of the nozzle orientation."""
    return matrix_from_quat_xyzw(orientation_xyzw)[:, 2]


def blasting_point(position: ArrayLike, axis: ArrayLike, wall: WallPlane) -> FloatArray | None:
    """Wall coordinates where the ray ``position + t axis`` (t >= 0) meets the wall, or None
    when the axis is parallel to the wall or points away from it."""
    uv = blasting_uv(position, axis, wall)
    return None if uv is None else np.array(uv)


def blasting_uv(
    position: ArrayLike, axis: ArrayLike, wall: WallPlane
) -> tuple[float, float] | None:
    """`blasting_point` as 2 floats (or None)."""
    p = _floats(position, 3, "nozzle position")
    d = _floats(axis, 3, "nozzle axis")
    o, _u, _v, n = wall._f
    denom = _dot3(d, n)
    if abs(denom) < _PARALLEL * max(1.0, math.sqrt(_dot3(d, d))):
        return None
    t = _dot3((o[0] - p[0], o[1] - p[1], o[2] - p[2]), n) / denom
    if t < 0:
        return None
    return wall.wall_uv((p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2]))


def blasting_angle_deg(axis: ArrayLike, wall: WallPlane) -> float:
    """Angle (deg) between the nozzle axis and the wall: 0 parallel, 90 perpendicular."""
    d = _floats(axis, 3, "nozzle axis")
    nd = math.sqrt(_dot3(d, d))
    if nd < 1e-12:
        raise ValueError("nozzle axis has zero length")
    s = min(1.0, abs(_dot3(d, wall._f[3])) / nd)
    return math.degrees(math.asin(s))


class PoseGeometry(NamedTuple):
    """Per nozzle pose of many: whether the axis meets the wall, the blasting point there
    (u, v; NaN where it does not) and the blasting angle (deg)."""

    hits: NDArray[np.bool_]
    u: FloatArray
    v: FloatArray
    angle: list[float]


def pose_geometry(
    positions: FloatArray, orientations: FloatArray, wall: WallPlane
) -> PoseGeometry | None:
    """:func:`quat_axis_z`, :func:`blasting_uv` and :func:`blasting_angle_deg` of many poses
    (rows x, y, z and x, y, z, w) at once, bit for bit: the same float operations in the same
    order, elementwise (asin per value, by ``math`` as the one-pose code). None when a pose is
    one the one-pose code refuses (a value not finite, a zero quaternion or axis): the caller
    then takes them one at a time, which says why."""
    pos = np.asarray(positions, dtype=np.float64)
    q = np.asarray(orientations, dtype=np.float64)
    if (
        pos.ndim != 2
        or pos.shape[1:] != (3,)
        or q.shape != (len(pos), 4)
        or not (np.isfinite(pos).all() and np.isfinite(q).all())
    ):
        return None
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    n = np.sqrt(x * x + y * y + z * z + w * w)
    if not (n >= 1e-9).all():
        return None
    x, y, z, w = x / n, y / n, z / n, w / n
    d0 = 2 * (x * z + y * w)
    d1 = 2 * (y * z - x * w)
    d2 = 1 - 2 * (x * x + y * y)
    o, u_ax, v_ax, nrm = wall._f
    dd = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if not (np.isfinite(dd).all() and (dd >= 1e-12).all()):
        return None
    denom = d0 * nrm[0] + d1 * nrm[1] + d2 * nrm[2]
    p0, p1, p2 = pos[:, 0], pos[:, 1], pos[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):  # (where the axis misses the wall)
        t = ((o[0] - p0) * nrm[0] + (o[1] - p1) * nrm[1] + (o[2] - p2) * nrm[2]) / denom
    big = np.where(dd > 1.0, dd, 1.0)  # max(1.0, |d|)
    hits = ~(np.abs(denom) < _PARALLEL * big) & ~(t < 0)
    e0 = p0 + t * d0 - o[0]
    e1 = p1 + t * d1 - o[1]
    e2 = p2 + t * d2 - o[2]
    u = np.where(hits, e0 * u_ax[0] + e1 * u_ax[1] + e2 * u_ax[2], np.nan)
    v = np.where(hits, e0 * v_ax[0] + e1 * v_ax[1] + e2 * v_ax[2], np.nan)
    sin = np.abs(denom) / dd
    sin = np.where(sin < 1.0, sin, 1.0)  # min(1.0, ...)
    angle = [math.degrees(math.asin(a)) for a in sin.tolist()]
    return PoseGeometry(hits, u, v, angle)


class PathVariation:
    """Path variation p (4.31) from successive blasting points, fed one sample at a time.

    The velocity is the change of the blasting point between samples over their time step.
    A point moving slower than ``min_speed`` (m/s) counts as still: p = 0 and the last moving
    velocity is kept, so jitter of a resting point does not read as a change of direction,
    while stopping and setting off in a new direction does.
    """

    def __init__(self, min_speed: float = 0.02) -> None:
        if not min_speed >= 0:
            raise ValueError(f"min_speed must be >= 0, got {min_speed}")
        self.min_speed = min_speed
        self.reset()

    def reset(self) -> None:
        """Forget the previous point and velocity."""
        self._t: float | None = None
        self._point: Sequence[float] | FloatArray | None = None
        self._velocity: Sequence[float] | FloatArray | None = None

    def update(self, t: float, point: ArrayLike | None) -> float:
        """Add the blasting point at time ``t`` (None: no point) and return p in degrees."""
        if point is None:
            self.reset()
            return 0.0
        b = _two_floats(point)
        if b is None:
            return self._update_array(t, np.asarray(point, dtype=float))
        p = 0.0
        last = self._point
        if self._t is not None and last is not None and t > self._t:
            dt = t - self._t
            v = ((b[0] - last[0]) / dt, (b[1] - last[1]) / dt)
            if math.sqrt(v[0] * v[0] + v[1] * v[1]) >= self.min_speed:
                if self._velocity is not None:
                    p = path_variation_deg(v, self._velocity)
                self._velocity = v
        self._t, self._point = t, b
        return p

    def _update_array(self, t: float, b: FloatArray) -> float:
        """`update` of a point that is not two numbers (numpy's rules, as before)."""
        p = 0.0
        if self._t is not None and self._point is not None and t > self._t:
            v = (b - np.asarray(self._point, dtype=float)) / (t - self._t)
            if float(np.linalg.norm(v)) >= self.min_speed:
                if self._velocity is not None:
                    p = path_variation_deg(v, self._velocity)
                self._velocity = v
        self._t, self._point = t, b
        return p


class Nearest:
    """The nearest point of an expected path: distance, section, arc length and the point."""

    __slots__ = ("distance", "point", "s", "section")

    def __init__(self, distance: float, section: int, s: float, point: FloatArray) -> None:
        self.distance = distance
        self.section = section
        self.s = s
        self.point = point

    def __repr__(self) -> str:
        return f"Nearest(distance={self.distance:.4f}, section={self.section}, s={self.s:.3f})"


class ExpectedPath:
    """An expected 2-D path (polyline) whose segments are labelled with sections 1..n."""

    def __init__(self, vertices: ArrayLike, sections: Sequence[int] | None = None) -> None:
        pts = np.asarray(vertices, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
            raise ValueError("an expected path needs at least two finite 2-D vertices")
        n_seg = len(pts) - 1
        secs = list(sections) if sections is not None else [1] * n_seg
        if len(secs) != n_seg:
            raise ValueError(f"{n_seg} segments but {len(secs)} section labels")
        self.vertices = pts
        self.sections = np.asarray(secs, dtype=int)
        self._a = pts[:-1]
        self._d = pts[1:] - pts[:-1]
        self._len2 = np.einsum("ij,ij->i", self._d, self._d)
        if np.any(self._len2 <= 0):
            raise ValueError("an expected path has a zero-length segment")
        seg_len = np.sqrt(self._len2)
        self._s0 = np.concatenate([[0.0], np.cumsum(seg_len)[:-1]])
        #: (a_x, a_y, d_x, d_y, |d|^2) of each segment, as Python floats
        self._segments = [
            (*a, *d, n2)
            for a, d, n2 in zip(
                self._a.tolist(), self._d.tolist(), self._len2.tolist(), strict=True
            )
        ]
        self.length = float(seg_len.sum())

    @classmethod
    def rectangle_loop(
        cls, left: float, bottom: float, width: float, height: float
    ) -> ExpectedPath:
        """A closed rectangular loop starting at the top-left corner, clockwise as seen from
        the robot: sections 1 top, 2 right, 3 bottom, 4 left (thesis ch. 5.3)."""
        x0, x1, y0, y1 = left, left + width, bottom, bottom + height
        return cls([(x0, y1), (x1, y1), (x1, y0), (x0, y0), (x0, y1)], [1, 2, 3, 4])

    def nearest(self, point: ArrayLike) -> Nearest:
        """The nearest point of the path to a 2-D point."""
        px, py = _floats(point, 2, "point")
        best = math.inf
        i = 0
        t_i = 0.0
        proj = (0.0, 0.0)
        # per segment, the terms numpy's einsum, clip and norm take, in their order
        for k, (ax, ay, dx, dy, len2) in enumerate(self._segments):
            t = ((px - ax) * dx + (py - ay) * dy) / len2
            t = t if t > 0.0 else 0.0
            t = t if t < 1.0 else 1.0
            qx, qy = ax + t * dx, ay + t * dy
            ex, ey = qx - px, qy - py
            dist = math.sqrt(ex * ex + ey * ey)
            if k == 0 or dist < best:  # the first of equal distances, as argmin
                best, i, t_i, proj = dist, k, t, (qx, qy)
        s = float(self._s0[i] + t_i * math.sqrt(float(self._len2[i])))
        return Nearest(best, int(self.sections[i]), s, np.array(proj))

    def nearest_many(self, u: FloatArray, v: FloatArray) -> tuple[list[float], list[int]]:
        """:meth:`nearest`'s distance and section of many finite points at once, bit for bit
        (the same operations per segment, elementwise; the first of equal distances)."""
        px = np.asarray(u, dtype=np.float64)
        py = np.asarray(v, dtype=np.float64)
        dists = []
        for ax, ay, dx, dy, len2 in self._segments:
            t = ((px - ax) * dx + (py - ay) * dy) / len2
            t = np.where(t > 0.0, t, 0.0)
            t = np.where(t < 1.0, t, 1.0)
            ex = ax + t * dx - px
            ey = ay + t * dy - py
            dists.append(np.sqrt(ex * ex + ey * ey))
        stacked = np.stack(dists, axis=1)
        k = np.argmin(stacked, axis=1)
        best = stacked[np.arange(len(px)), k]
        return best.tolist(), self.sections[k].tolist()

    def distance(self, point: ArrayLike) -> float:
        """Distance (m) from a 2-D point to the path."""
        return self.nearest(point).distance

    def section(self, point: ArrayLike) -> int:
        """The section (1..n) of the path segment nearest a 2-D point."""
        return self.nearest(point).section

    def at(self, s: float) -> FloatArray:
        """The point at arc length ``s`` (clamped to the path)."""
        s = min(max(s, 0.0), self.length)
        i = int(np.searchsorted(self._s0, s, side="right") - 1)
        seg = math.sqrt(float(self._len2[i]))
        return np.asarray(self._a[i] + (s - self._s0[i]) / seg * self._d[i])

    def section_at(self, s: float) -> int:
        """The section at arc length ``s``."""
        s = min(max(s, 0.0), self.length)
        return int(self.sections[int(np.searchsorted(self._s0, s, side="right") - 1)])
