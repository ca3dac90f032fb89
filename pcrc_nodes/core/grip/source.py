"""Where grip frames come from: the sensor model, a recorded array file, or your hardware.

A source is anything with ``next_frame() -> (10, 16)`` raw values 0..127, called at the
publisher's rate (50 Hz). Hardware hook: write a class with that method that reads one frame
from your acquisition device (e.g. the Snowboard over serial), importable as ``module:Class``,
and start the grip publisher with ``-p source:=plugin -p plugin:=module:Class`` (constructor
keyword arguments as a JSON object in ``plugin_args``); the node does the rest (stamping, tare,
sum, dead-sensor check). Every frame a source returns is checked by :func:`check_frame`.
"""

from __future__ import annotations

import importlib
import json
import zipfile
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.data import validate_frames
from pcrc_nodes.core.grip.errors import DataError, PluginError
from pcrc_nodes.core.grip.npz import read_members
from pcrc_nodes.core.grip.sensor import (
    COLS,
    P_MAX,
    RATE_HZ,
    ROWS,
    Grasp,
    Hand,
    Sensor,
    force_profile,
)

__all__ = ["ArraySource", "FrameError", "FrameSource", "ModelSource", "check_frame", "load_plugin"]


class FrameSource(Protocol):
    """One raw 10 x 16 frame per call."""

    def next_frame(self) -> NDArray[np.uint8]: ...


class FrameError(ValueError):
    """A frame from a source is unusable; ``reason`` is the counter key on /diagnostics."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


def check_frame(frame: object) -> NDArray[np.uint8]:
    """A source's frame as (10, 16) uint8, or FrameError (shape, NaN, fractions, range)."""
    try:
        a = np.asarray(frame)
    except Exception as e:  # an arbitrary object from a plugin
        raise FrameError("not_an_array", f"{type(frame).__name__}: {e}") from None
    if a.size == ROWS * COLS and a.ndim in (1, 2) and a.shape in ((ROWS * COLS,), (ROWS, COLS)):
        a = a.reshape(ROWS, COLS)
    else:
        raise FrameError("bad_shape", f"{a.shape}, expected ({ROWS}, {COLS})")
    if a.dtype.kind not in "biuf":
        raise FrameError("not_numeric", f"dtype {a.dtype}")
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)):
            raise FrameError("non_finite", f"{int(np.count_nonzero(~np.isfinite(a)))} cells")
        if not np.all(a == np.rint(a)):
            raise FrameError("not_integer", "raw TMMAS values are integers 0..127")
    lo, hi = a.min(), a.max()
    if lo < 0 or hi > P_MAX:
        raise FrameError("out_of_range", f"cell values {lo}..{hi}, expected 0..{P_MAX}")
    return a.astype(np.uint8)


def load_plugin(spec: str, args: str = "") -> FrameSource:
    """Instantiate a hardware source from ``module:Class`` and a JSON object of keyword args."""
    module, sep, name = spec.partition(":")
    if not sep or not module or not name:
        raise PluginError(f"plugin = {spec!r}: expected 'module:Class', e.g. 'my_lab.tmmas:Reader'")
    try:
        kwargs: Any = json.loads(args) if args.strip() else {}
    except json.JSONDecodeError as e:
        raise PluginError(f"plugin_args = {args!r}: not JSON ({e})") from None
    if not isinstance(kwargs, dict):
        raise PluginError(f"plugin_args = {args!r}: expected a JSON object of keyword arguments")
    try:
        mod = importlib.import_module(module)
    except ImportError as e:
        raise PluginError(f"plugin = {spec!r}: cannot import {module!r} ({e})") from None
    cls = getattr(mod, name, None)
    if cls is None or not callable(cls):
        raise PluginError(f"plugin = {spec!r}: {module!r} has no class {name!r}")
    try:
        source = cls(**kwargs)
    except Exception as e:  # the lab's constructor: report whatever it raised
        raise PluginError(f"plugin = {spec!r}: {name}(**{kwargs}) failed: {e}") from None
    if not callable(getattr(source, "next_frame", None)):
        raise PluginError(f"plugin = {spec!r}: {name} has no next_frame() method (FrameSource)")
    return source  # type: ignore[no-any-return]  # the lab's object, checked for next_frame()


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
    """Frames from an .npz (array ``frames`` (n, 10, 16) or ``X`` (n, 160)), optionally looped.

    The values must be finite integers 0..127 (see :func:`validate_frames`); ``scale``
    converts another unit explicitly."""

    def __init__(self, path: str | Path, loop: bool = True, scale: float | None = None) -> None:
        p = Path(path)
        try:
            f = read_members(p, ("frames", "X"), optional=("frames", "X"))
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:  # NpzError too
            raise DataError(f"{p}: cannot read frames ({e})") from None
        if not f:
            raise DataError(f"{p}: cannot read frames (no array 'frames' or 'X')")
        a = f["frames"] if "frames" in f else f["X"]
        self.frames = validate_frames(a, str(p), scale).reshape(-1, ROWS, COLS)
        self.loop = loop
        self._i = 0

    def next_frame(self) -> NDArray[np.uint8]:
        """The next recorded frame (the last one again once a non-looping file is done)."""
        if self._i >= len(self.frames):
            self._i = 0 if self.loop else len(self.frames) - 1
        f: NDArray[np.uint8] = self.frames[self._i]
        self._i += 1
        return f
