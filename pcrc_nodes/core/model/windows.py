"""Windowed observation features over a time horizon (thesis 4.14, 4.21, 4.27, 4.31, 4.34).

Windows hold the observations sampled at the tracker's ticks in the last ``horizon`` seconds,
the current one included. Features that the thesis defines *per update step* (mean change,
mean absolute change) are expressed per t_ref, so that a window sampled at 10 Hz gives exactly
the printed formula and other rates give the same physical quantity.
"""

from __future__ import annotations

import math
from collections import deque
from enum import StrEnum
from itertools import islice

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Feature", "Window", "path_variation_deg"]

#: Stamps closer than this (s) to the window's edge count as outside it.
_EDGE = 1e-6
_subtract, _absolute, _sum = np.subtract, np.absolute, np.add.reduce


class Feature(StrEnum):
    """The windowed features an observation can be turned into."""

    MEAN_CHANGE = "mean_change"  # (4.14): 1/n sum_{j=2..n} (w_j - w_{j-1})
    DEVIATION = "deviation"  # (4.21, 4.34): |F_n - mean(F_1..F_{n-1})|
    MEAN_ABS_CHANGE = "mean_abs_change"  # (4.27): 1/(n-1) sum |theta_j - theta_{j-1}|


class Window:
    """The observations of the last ``horizon`` seconds, the newest included."""

    def __init__(self, horizon: float, t_ref: float = 0.1) -> None:
        if not horizon > 0 or not t_ref > 0:
            raise ValueError(f"window horizon and t_ref must be > 0, got {horizon}, {t_ref}")
        self.horizon = horizon
        self.t_ref = t_ref
        self._t: deque[float] = deque()
        self._v: deque[float] = deque()

    def __len__(self) -> int:
        return len(self._v)

    def push(self, t: float, value: float) -> None:
        """Add the observation at time ``t`` (s) and drop those older than the horizon."""
        if self._t and t <= self._t[-1]:
            raise ValueError(f"window stamps must increase: {t} after {self._t[-1]}")
        self._t.append(t)
        self._v.append(value)
        edge = t - self.horizon + _EDGE
        while self._t and self._t[0] < edge:
            self._t.popleft()
            self._v.popleft()

    def _per_step(self) -> float:
        """Factor turning a per-sample change into a per-t_ref change (1 at the nominal rate)."""
        n = len(self._t)
        if n < 2:
            return 1.0
        mean_dt = (self._t[-1] - self._t[0]) / (n - 1)
        return self.t_ref / mean_dt

    def feature(self, kind: Feature) -> float:
        """The value of ``kind`` over the current window (0 while it is undefined)."""
        n = len(self._v)
        if n < 2:
            return 0.0
        if kind is _MEAN_CHANGE:
            return (self._v[-1] - self._v[0]) / n * self._per_step()
        if kind is _DEVIATION:  # (fsum of the older ones without copying them twice)
            return abs(self._v[-1] - math.fsum(islice(self._v, n - 1)) / (n - 1))
        if kind is _MEAN_ABS_CHANGE:
            # float(np.abs(np.diff(v)).mean()) by the ufuncs those call, without their Python
            # wrappers (9.6 -> 3.7 us on a 2 s window): the same pairwise sum, divided by n - 1
            v = np.fromiter(self._v, dtype=float, count=n)
            d = _subtract(v[1:], v[:-1])
            _absolute(d, out=d)
            return float(_sum(d)) / (n - 1) * self._per_step()
        raise ValueError(f"unknown feature {kind!r}")


_MEAN_CHANGE, _DEVIATION = Feature.MEAN_CHANGE, Feature.DEVIATION
_MEAN_ABS_CHANGE = Feature.MEAN_ABS_CHANGE


def path_variation_deg(v_now: ArrayLike, v_prev: ArrayLike) -> float:
    """Path variation p (4.31): angle in degrees between successive velocity vectors.

    ``acos(|v_t . v_{t-1}| / (|v_t| |v_{t-1}|))``; 0 when either vector is (near) zero,
    since a still blasting point has no direction to vary. Two 2-tuples of floats (the
    blasting point's velocities) are taken in plain floats, with numpy's sums for them.
    """
    if (
        isinstance(v_now, tuple)
        and isinstance(v_prev, tuple)
        and type(v_now) is type(v_prev) is tuple
        and len(v_now) == len(v_prev) == 2
    ):
        (ax, ay), (bx, by) = v_now, v_prev
        na = math.sqrt(ax * ax + ay * ay)
        nb = math.sqrt(bx * bx + by * by)
        if na < 1e-12 or nb < 1e-12:
            return 0.0
        cos = min(1.0, abs(ax * bx + ay * by) / (na * nb))
        return math.degrees(math.acos(cos))
    a = np.asarray(v_now, dtype=float)
    b = np.asarray(v_prev, dtype=float)
    na = float(np.linalg.norm(a))
    nb = float(np.linalg.norm(b))
    if na < 1e-12 or nb < 1e-12:
        return 0.0
    cos = min(1.0, abs(float(np.dot(a, b))) / (na * nb))
    return math.degrees(math.acos(cos))
