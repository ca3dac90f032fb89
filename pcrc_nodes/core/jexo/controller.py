"""pcrc's side of the Jexo's guidance, :class:`Guide`: the command F_R by eqs (3.2)-(3.4)
(|F_R| = K_T = 5 N on the path) toward the path it has locked. It locks the path nearest the
point when it (re)gains authority and keeps it while it guides; the assist rules
(:mod:`pcrc_nodes.core.jexo.assist`) decide when it may act."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.jexo.guidance import PATHS, ClosedPath
from pcrc_nodes.core.jexo.params import JexoParams

__all__ = ["Guide"]

F64 = NDArray[np.float64]


class Guide:
    """pcrc's guidance law (eqs 3.2-3.4) on the path it has locked.

    ``command(point, standoff, active)``: while ``active`` (the cell lets the robot guide) F_R
    toward the locked path; on each inactive -> active edge the path nearest the point is
    locked (guidance resumes on the path the human chose). Inactive: ``None``.
    """

    def __init__(
        self, params: JexoParams, paths: tuple[F64, ...] = PATHS, relock: bool = True
    ) -> None:
        self.params = params
        self.paths = paths
        #: the paths as plain floats (the same values as ``guidance_force``, cheaper per point)
        self.lines = tuple(ClosedPath(p) for p in paths)
        self.path = 0
        #: lock the nearest path on each inactive -> active edge (False: only by :meth:`lock`)
        self.relock = relock
        self._active = False

    def distances(self, point: F64) -> list[float]:
        """|D| from ``point`` to each path."""
        x, y = float(point[0]), float(point[1])
        return [line.distance(x, y) for line in self.lines]

    def nearest(self, point: F64, distances: list[float] | None = None) -> int:
        """Index of the path nearest ``point`` (``distances``: its :meth:`distances`, if
        known)."""
        return int(np.argmin(self.distances(point) if distances is None else distances))

    def lock(self, point: F64, distances: list[float] | None = None) -> None:
        """Lock the path nearest ``point`` (the cell resumes after a yield)."""
        self.path = self.nearest(point, distances)

    def command(self, point: F64, standoff: float, active: bool) -> F64 | None:
        """The F_R command (3,) N, or None when the guidance yields."""
        if not active:
            self._active = False
            return None
        if not self._active and self.relock:
            self.path = self.nearest(point)
        self._active = True
        x, y = float(point[0]), float(point[1])
        return np.array(self.lines[self.path].guidance(x, y, self.params, standoff))
