"""Frame-source plugins as a lab would write them (``module:Class`` for ``source: plugin``)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "NotASource",
    "ScriptedSource",
    "SessionSource",
    "ShortedSource",
    "scripted_frames",
    "session_script",
]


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


def session_script(
    subjects: int = 2, frames: int = 8
) -> list[tuple[NDArray[np.uint8], int, int, int]]:
    """A lab protocol: each subject grasps every mark once; (frames, mark, grasp, subject)."""
    from pcrc_nodes.core.grip.dataset import make_study

    study = make_study(subjects, seed=3, frames=frames, regrasps=1, lr_grasps=1)
    out = []
    for s in range(1, subjects + 1):
        lf = study.lf[s]
        for g in np.unique(lf.grasp):
            rows = lf.grasp == g
            out.append((lf.X[rows].reshape(-1, 10, 16), int(lf.y[rows][0]), int(g), s))
    return out


class SessionSource:
    """Plays ``session_script`` once ``start_file`` exists, with unloaded frames between grasps
    and around the session; writes ``done_file`` when the last grasp and its tail are out."""

    def __init__(self, start_file: str, done_file: str, subjects: int = 2, frames: int = 8) -> None:
        from pathlib import Path

        from pcrc_nodes.core.grip.sensor import Sensor

        self.start, self.done = Path(start_file), Path(done_file)
        self.sensor = Sensor(3)
        self.rng = np.random.default_rng(5)
        self.queue: list[NDArray[np.uint8]] = []
        for f, *_ in session_script(subjects, frames):
            self.queue += list(self.sensor.unloaded(8, self.rng)) + list(f)
        self.queue += list(self.sensor.unloaded(20, self.rng))
        self.playing = False

    def next_frame(self) -> NDArray[np.uint8]:
        """Unloaded until started, then the session, then unloaded again."""
        if not self.playing and self.start.exists():
            self.playing = True
            self.queue = list(self.sensor.unloaded(20, self.rng)) + self.queue
        if self.playing and self.queue:
            f = self.queue.pop(0)
            if not self.queue:
                self.done.write_text("done")
            return f
        return self.sensor.unloaded(1, self.rng)[0]
