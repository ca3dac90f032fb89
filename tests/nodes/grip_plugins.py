"""Frame-source plugins as a lab would write them (``module:Class`` for ``source: plugin``)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["NotASource", "ScriptedSource", "ShortedSource", "scripted_frames"]


def scripted_frames(seed: int, n: int = 40) -> NDArray[np.uint8]:
    """The frames ScriptedSource cycles through: a wrapped bar's bias with noise (2..20)."""
    return np.random.default_rng(seed).integers(2, 21, (n, 10, 16)).astype(np.uint8)


class ScriptedSource:
    """A 'hardware reader' replaying seeded frames; every ``bad_every``-th read is NaN-laden."""

    def __init__(self, seed: int = 0, bad_every: int = 0) -> None:
        self.frames = scripted_frames(seed)
        self.bad_every = bad_every
        self.calls = 0

    def next_frame(self) -> NDArray[np.float64]:
        """One frame as floats (as a driver might return them)."""
        self.calls += 1
        f = self.frames[self.calls % len(self.frames)].astype(np.float64)
        if self.bad_every and self.calls % self.bad_every == 0:
            f[0, 0] = np.nan
        return f


class ShortedSource:
    """A shorted sensor: every cell saturated at 127 (would look like a hard grasp)."""

    def next_frame(self) -> NDArray[np.uint8]:
        """One saturated frame."""
        return np.full((10, 16), 127, dtype=np.uint8)


class NotASource:
    """A class without ``next_frame``: refused at start."""
