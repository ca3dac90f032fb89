"""Where grip frames come from: the sensor model, a recorded array file, or your hardware.

A source is anything with ``next_frame() -> (10, 16) uint8``, called at the publisher's rate
(50 Hz). Hardware hook: write a class with that method that reads one frame from your
acquisition device (e.g. the Snowboard over serial) and pass it to
``GripPublisher(..., source=YourSource())``; the node does the rest (stamping, tare, sum).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import COLS, RATE_HZ, ROWS, Grasp, Hand, Sensor, force_profile
from pcrc_nodes.errors import InputError

__all__ = ["ArraySource", "FrameSource", "ModelSource"]


class FrameSource(Protocol):
    """One raw 10 x 16 frame per call."""

    def next_frame(self) -> NDArray[np.uint8]: ...


class ModelSource:
    """The sensor model: a seeded operator who grasps, holds and releases, again and again.

    Each cycle: ``rest_s`` unloaded, then a grasp at a random orientation (onset, overshoot,
    relaxation) held for ``hold_s``, then the release.
    """

    def __init__(
        self, seed: int = 0, hold_s: tuple[float, float] = (3.0, 6.0), rest_s: float = 1.0
    ) -> None:
        self.sensor = Sensor(seed)
        self.rng = np.random.default_rng([seed, 0x6A1])
        self.hand = Hand.random(self.rng)
        self.hold_s = hold_s
        self.rest_s = rest_s
        self._buf: NDArray[np.uint8] = np.zeros((0, ROWS, COLS), dtype=np.uint8)
        self._i = 0
        self.orientation = 0.0  # the current grasp's orientation (position units), for tests

    def _cycle(self) -> None:
        hold = float(self.rng.uniform(*self.hold_s))
        n = round((self.rest_s + hold + 0.5) * RATE_HZ)
        t = np.arange(n) / RATE_HZ
        self.orientation = float(self.rng.uniform(0, 17))
        grasp = Grasp.random(self.rng, self.orientation)
        force = grasp.force * force_profile(t, onset=self.rest_s, release=self.rest_s + hold)
        self._buf = self.sensor.frames(self.hand, grasp, force, self.rng)
        self._i = 0

    def next_frame(self) -> NDArray[np.uint8]:
        """The next frame of the scripted session."""
        if self._i >= len(self._buf):
            self._cycle()
        f: NDArray[np.uint8] = self._buf[self._i]
        self._i += 1
        return f


class ArraySource:
    """Frames from an .npz (array ``frames`` (n, 10, 16) or ``X`` (n, 160)), optionally looped."""

    def __init__(self, path: str | Path, loop: bool = True) -> None:
        p = Path(path)
        try:
            with np.load(p) as f:
                key = "frames" if "frames" in f else "X"
                a = np.asarray(f[key])
        except (OSError, ValueError, KeyError) as e:
            raise InputError(f"{p}: cannot read frames ({e})") from None
        a = a.reshape(len(a), ROWS, COLS) if a.ndim == 2 and a.shape[1] == ROWS * COLS else a
        if a.ndim != 3 or a.shape[1:] != (ROWS, COLS) or len(a) == 0:
            raise InputError(f"{p}: frames must be (n, 10, 16) or (n, 160), got {a.shape}")
        if a.min() < 0 or a.max() > 127:
            raise InputError(f"{p}: cell values must lie in 0..127")
        self.frames = a.astype(np.uint8)
        self.loop = loop
        self._i = 0

    def next_frame(self) -> NDArray[np.uint8]:
        """The next recorded frame (the last one again once a non-looping file is done)."""
        if self._i >= len(self.frames):
            self._i = 0 if self.loop else len(self.frames) - 1
        f: NDArray[np.uint8] = self.frames[self._i]
        self._i += 1
        return f
