"""The robot's confidence in its human co-worker (thesis 4.4, 4.5).

C = prod phi_c                                            (critical only)
C = Cmin + (1 - Cmin) sum gamma_k phi_k                   (non-critical only)
C = (Cmin + (1 - Cmin) sum gamma_k phi_k) prod phi_c      (both)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from operator import mul as _mul

__all__ = ["ConfidenceModel"]

_WEIGHT_TOL = 1e-6


class ConfidenceModel:
    """Combines per-component levels into one confidence C in [0, 1]."""

    def __init__(
        self,
        critical: Sequence[str],
        weights: Mapping[str, float],
        c_min: float = 0.0,
    ) -> None:
        self.critical = tuple(critical)
        self.weights = dict(weights)
        self.c_min = float(c_min)
        self._keys = tuple(self.weights)
        self._gains = tuple(self.weights.values())
        if not self.critical and not self.weights:
            raise ValueError("confidence needs at least one component")
        if overlap := set(self.critical) & set(self.weights):
            raise ValueError(f"components {sorted(overlap)} are both critical and weighted")
        if not 0.0 <= self.c_min <= 1.0 or not math.isfinite(self.c_min):
            raise ValueError(f"c_min = {self.c_min} is outside [0, 1]")
        for name, g in self.weights.items():
            if not (g >= 0.0 and math.isfinite(g)):
                raise ValueError(f"weight of {name!r} is {g}, expected a finite value >= 0")
        if self.weights:
            total = math.fsum(self.weights.values())
            if abs(total - 1.0) > _WEIGHT_TOL:
                raise ValueError(f"non-critical weights sum to {total:g}, expected 1")
        if not self.critical and self.c_min == 1.0:
            raise ValueError("c_min = 1 with no critical component: confidence could never change")

    @property
    def components(self) -> tuple[str, ...]:
        """Every component the model reads, critical first."""
        return self.critical + tuple(self.weights)

    def __call__(self, phi: Mapping[str, float]) -> float:
        """Confidence (4.5) from the current levels; KeyError names a missing component."""
        crit = math.prod(map(phi.__getitem__, self.critical))
        if not self.weights:
            return crit
        # g * phi[k] in the weights' order, as a generator over them gives it
        weighted = math.fsum(map(_mul, self._gains, map(phi.__getitem__, self._keys)))
        return (self.c_min + (1.0 - self.c_min) * weighted) * crit
