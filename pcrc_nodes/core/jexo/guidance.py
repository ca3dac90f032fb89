"""The Jexo's guidance law (thesis 3.3, SPEC §1.3) and the loops it guides along.

The guidance force (3.2)-(3.4) is F_Rx = K_N D_x + K_T L_x, F_Ry = K_N D_y + K_T L_y,
F_Rz = K_P D_z, with D the vector to the current path, L the unit vector to the next corner and
K_T = 5 N, so |F_R| = 5 N on the path. :func:`guidance_force` computes it with numpy;
:class:`ClosedPath` gives the same values bit for bit in plain floats, one point at a time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.jexo.params import JexoParams
from pcrc_nodes.core.observe.norms import row_norms

__all__ = [
    "PATHS",
    "PATH_A",
    "PATH_B",
    "ClosedPath",
    "guidance_force",
    "guidance_with_corner",
    "nearest_distances",
    "nearest_on_path",
]

F64 = NDArray[np.float64]

#: Exp 1 loop (m, wall frame, y up), followed clockwise; exp 2 adds a second loop below it.
PATH_A = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, -0.3], [0.0, -0.3]])
PATH_B = PATH_A + np.array([0.0, -0.42])
#: The two loops of experiment 2 (experiment 1 uses loop A only).
PATHS: tuple[F64, F64] = (PATH_A, PATH_B)


def nearest_on_path(p: F64, path: F64) -> tuple[F64, int]:
    """Nearest point on the closed polyline and the index of the corner after it."""
    a = path
    b = np.roll(path, -1, axis=0)
    ab = b - a
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    q = a + s[:, None] * ab
    k = int(np.argmin(np.einsum("ij,ij->i", q - p, q - p)))
    return q[k], (k + 1) % len(path)


class ClosedPath:
    """A closed polyline as plain floats: :func:`nearest_on_path` and :func:`guidance_force`
    for one point at a time without building arrays (the assist cell asks them for every F_H
    sample), giving the same values bit for bit (the same operations in the same order; a
    test pins it). Not for use by two threads at once (it reuses one scratch vector)."""

    __slots__ = ("_dot", "_segments", "_v", "corners")

    def __init__(self, path: F64) -> None:
        a = np.asarray(path, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2 or not np.isfinite(a).all():
            raise ValueError(f"a closed path needs 2 or more finite (x, y) corners, got {a!r}")
        ab = np.roll(a, -1, axis=0) - a
        aa = np.einsum("ij,ij->i", ab, ab)
        if not (aa > 0).all():
            raise ValueError(f"closed path {a.tolist()} has a segment of length 0")
        #: the corners as (x, y) floats
        self.corners: tuple[tuple[float, float], ...] = tuple(
            (float(x), float(y)) for x, y in a.tolist()
        )
        # |v| as np.linalg.norm computes it, bit for bit: sqrt(v.dot(v)), the dot BLAS's
        # (OpenBLAS fuses it into one multiply-add on some CPUs, so plain float arithmetic
        # can differ in the last bit); a reused vector saves building one per call
        self._v = np.zeros(2)
        self._dot = self._v.dot
        n = len(a)
        self._segments = tuple(
            (ax, ay, abx, aby, abab, (k + 1) % n)
            for k, ((ax, ay), (abx, aby), abab) in enumerate(
                zip(self.corners, ab.tolist(), aa.tolist(), strict=True)
            )
        )

    def nearest(self, x: float, y: float) -> tuple[float, float, int]:
        """The nearest point on the path to (x, y) and the index of the corner after it (the
        first segment's on a tie, as ``np.argmin``; NaN for a NaN point)."""
        best = -1.0
        bx = by = math.nan
        nxt = 0
        for ax, ay, abx, aby, abab, k1 in self._segments:
            s = ((x - ax) * abx + (y - ay) * aby) / abab
            s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
            qx = ax + s * abx
            qy = ay + s * aby
            d = (qx - x) * (qx - x) + (qy - y) * (qy - y)
            if d != d:  # NaN: np.argmin returns the first one
                return qx, qy, k1
            if best < 0.0 or d < best:
                best, bx, by, nxt = d, qx, qy, k1
        return bx, by, nxt

    def distance(self, x: float, y: float) -> float:
        """|D|, the distance from (x, y) to the path (``norm(guidance_force(...)[1])``)."""
        qx, qy, _ = self.nearest(x, y)
        return self.norm(qx - x, qy - y)

    def distances(self, xs: F64, ys: F64) -> list[float]:
        """:meth:`distance` of many points, bit for bit: the nearest points with numpy
        (elementwise, the same operations in the same order, the first nearest segment on a
        tie, a NaN one first), the norms one by one (BLAS's dot)."""
        dx, dy = self.offsets(xs, ys)
        norm = self.norm
        return [norm(a, b) for a, b in zip(dx.tolist(), dy.tolist(), strict=True)]

    def offsets(self, xs: F64, ys: F64) -> tuple[F64, F64]:
        """D, the vectors from many points (x, y) to their nearest points on the path, as
        :meth:`nearest` gives them (elementwise, the same operations in the same order)."""
        x = np.asarray(xs, dtype=np.float64)
        y = np.asarray(ys, dtype=np.float64)
        if not len(x):
            return np.zeros(0), np.zeros(0)
        qxs, qys, ds = [], [], []
        for ax, ay, abx, aby, abab, _ in self._segments:
            s = ((x - ax) * abx + (y - ay) * aby) / abab
            s = np.where(s < 0.0, 0.0, np.where(s > 1.0, 1.0, s))
            qx = ax + s * abx
            qy = ay + s * aby
            qxs.append(qx)
            qys.append(qy)
            ds.append((qx - x) * (qx - x) + (qy - y) * (qy - y))
        k = np.argmin(np.stack(ds, axis=1), axis=1)
        rows = np.arange(len(x))
        return np.stack(qxs, axis=1)[rows, k] - x, np.stack(qys, axis=1)[rows, k] - y

    def norm(self, x: float, y: float) -> float:
        """|(x, y)| as ``np.linalg.norm`` computes it, bit for bit (BLAS's dot)."""
        v = self._v
        v[0] = x
        v[1] = y
        return math.sqrt(self._dot(v))

    def guidance(
        self, x: float, y: float, params: JexoParams, standoff: float | None = None
    ) -> tuple[float, float, float]:
        """F_R by (3.2)-(3.4) at (x, y), as :func:`guidance_force` gives it."""
        qx, qy, nxt = self.nearest(x, y)
        cx, cy = self.corners[nxt]
        lx, ly = cx - x, cy - y
        n = self.norm(lx, ly)
        if n > 1e-9:
            lx, ly = lx / n, ly / n
        else:
            lx = ly = 0.0
        dz = 0.0 if standoff is None else params.standoff - standoff
        return (
            params.k_n * (qx - x) + params.k_t * lx,
            params.k_n * (qy - y) + params.k_t * ly,
            params.k_p * dz,
        )


def nearest_distances(paths: Sequence[ClosedPath], xs: F64, ys: F64) -> list[float]:
    """``min(path.distance(x, y) for path in paths)`` for many points, bit for bit: each
    path's offsets D as :meth:`ClosedPath.offsets` gives them, their norms by
    :func:`~pcrc_nodes.core.observe.norms.row_norms` (BLAS's dot, as ``distance``), and the least kept as ``min`` keeps it (the first of equal ones; a
    NaN first stays)."""
    if not paths:
        raise ValueError("nearest_distances needs one path or more")
    best: F64 | None = None
    for p in paths:
        d = row_norms(np.stack(p.offsets(xs, ys), axis=1))
        best = d if best is None else np.where(d < best, d, best)
    assert best is not None
    return best.tolist()  # type: ignore[no-any-return]


def guidance_force(
    p: F64, path: F64, params: JexoParams, standoff: float | None = None
) -> tuple[F64, F64]:
    """F_R (3,) by (3.2)-(3.4) at blasting point ``p`` (2,), and D (2,), the vector to the path."""
    fr, D, _ = guidance_with_corner(p, path, params, standoff)
    return fr, D


def guidance_with_corner(
    p: F64, path: F64, params: JexoParams, standoff: float | None
) -> tuple[F64, F64, int]:
    """:func:`guidance_force` and the index of the corner the point heads for (the one after
    the nearest point, as :func:`nearest_on_path` gives it)."""
    q, nxt = nearest_on_path(p[None, :], path)
    D = q - p
    Lv = path[nxt] - p
    n = float(np.linalg.norm(Lv))
    L = Lv / n if n > 1e-9 else np.zeros(2)
    dz = 0.0 if standoff is None else params.standoff - standoff
    f = params.k_n * D + params.k_t * L
    return np.array([f[0], f[1], params.k_p * dz]), D, nxt
