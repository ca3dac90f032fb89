"""Dead-sensor check, tick by tick: constant or frozen frames beyond the budget."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.grip.signal import SensorWatch
from pcrc_nodes.core.grip.source import FrameError, check_frame


def test_constant_frames_dead_after_budget_then_live_again() -> None:
    """All-zero frames are tolerated for the budget, then dead; a live frame revives it."""
    w = SensorWatch(budget_s=0.1)
    rng = np.random.default_rng(0)
    live = lambda: rng.integers(2, 20, 160)  # noqa: E731
    zero = np.zeros(160, dtype=int)
    assert w.update(0.00, live()).alive  # live frame: alive
    assert w.update(0.02, zero).alive  # constant for 0.00 s
    assert w.update(0.08, zero).alive  # 0.06 s < 0.1 s
    s = w.update(0.13, zero)  # 0.11 s >= 0.1 s: dead
    assert not s.alive and s.reason == "constant" and s.for_s == pytest.approx(0.11)
    assert w.update(0.14, live()).alive  # a live frame: alive again at once


def test_frozen_reader_is_dead() -> None:
    """A reader repeating one (non-constant) frame is dead after the budget."""
    w = SensorWatch(budget_s=0.05)
    f = np.arange(160) % 20
    assert w.update(0.00, f).alive  # first frame: nothing to compare
    assert w.update(0.02, f).alive  # repeated, 0 s
    s = w.update(0.08, f)  # repeated for 0.06 s
    assert not s.alive and s.reason == "frozen"


def test_check_frame_rejects_what_a_reader_can_get_wrong() -> None:
    """Shapes, NaN, fractions and out-of-range values are named; good floats become uint8."""
    assert check_frame(np.full(160, 5.0)).dtype == np.uint8
    for bad, reason in [
        (np.zeros((16, 10)), "bad_shape"),
        (np.full((10, 16), np.nan), "non_finite"),
        (np.full((10, 16), 0.4), "not_integer"),
        (np.full((10, 16), 128), "out_of_range"),
        (np.full((10, 16), "a"), "not_numeric"),
    ]:
        with pytest.raises(FrameError) as e:
            check_frame(bad)
        assert e.value.reason == reason


class _NumpyWatch(SensorWatch):
    """The watch's verdicts computed with numpy only (its code before uint8 frames were
    compared as bytes): the reference."""

    def update(self, t: float, frame: np.ndarray) -> object:  # type: ignore[override]
        f = np.asarray(frame).reshape(-1)
        if bool(np.all(f == f[0])):
            reason = "constant"
        elif self._last is not None and np.array_equal(f, self._last):
            reason = "frozen"
        else:
            reason = ""
        self._last = f.copy()
        if not reason:
            self._since, self._reason = None, ""
        else:
            if self._since is None or reason != self._reason:
                self._since = t if self._since is None else self._since
                self._reason = reason
        return (reason, self._since)


def test_uint8_frames_compared_as_bytes_give_the_numpy_verdicts() -> None:
    """Random runs of live, constant, repeated and other-dtype frames: the same verdict and
    dead-since time as comparing with numpy, frame by frame."""
    rng = np.random.default_rng(11)
    base = rng.integers(0, 127, 160).astype(np.uint8)
    frames: list[np.ndarray] = []
    for _ in range(600):
        k = int(rng.integers(0, 6))
        if k == 0:
            frames.append(np.full(160, int(rng.integers(0, 128)), dtype=np.uint8))
        elif k == 1 and frames:
            frames.append(frames[-1].copy())  # frozen
        elif k == 2:
            frames.append(base.astype(np.int64))  # same values, another dtype
        elif k == 3:
            frames.append(base.reshape(10, 16))
        else:
            frames.append(rng.integers(0, 127, 160).astype(np.uint8))
    ours, ref = SensorWatch(0.05), _NumpyWatch(0.05)
    for i, f in enumerate(frames):
        s = ours.update(i * 0.02, f)
        reason, since = ref.update(i * 0.02, f)  # type: ignore[misc]
        assert (s.reason, ours._since) == (reason, since), i
