"""Grasp state, and grip-derived task-component signals (an extension beyond the thesis).

The thesis reads the grip (ch. 3) but leaves feeding it into the confidence model to future
work. Two signals do that here, for ``config/anbot_grit_blasting_grip.yaml``:

* ``reflex_rate`` -- reflexive grip reactions (unexpected robot behaviour) per minute over the
  last ``window_s``: an operator who keeps flinching is not at ease with the robot;
* ``grasp_lost`` -- 1 while the movement switch Bm is held but the hand is off the handlebar
  for longer than ``lost_after_s`` (the switch may be jammed or held by the other hand).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.reaction import ReactionEvent
from pcrc_nodes.core.grip.sensor import GRASP_LEVEL
from pcrc_nodes.core.jexo.events import EventKind

__all__ = [
    "GraspDetector",
    "GripSignals",
    "GripValues",
    "SensorLevel",
    "SensorState",
    "SensorWatch",
    "sensor_health",
]


@dataclass(frozen=True, slots=True)
class _GraspConfig:
    on_cells: int = 3  # cells above 25 to call it a grasp ...
    on_sum: float = 250.0  # ... with at least this tared sum
    off_sum: float = 120.0  # released when the tared sum falls below this
    off_frames: int = 5  # ... for this many frames in a row (0.1 s at 50 Hz)


class GraspDetector:
    """Grasp on / off from tared frames, with hysteresis (SPEC 1.1: sum and cells > 25)."""

    def __init__(
        self, on_cells: int = 3, on_sum: float = 250.0, off_sum: float = 120.0, off_frames: int = 5
    ) -> None:
        if not off_sum < on_sum:
            raise ValueError(f"off_sum {off_sum} must be below on_sum {on_sum}")
        self.config = _GraspConfig(on_cells, on_sum, off_sum, off_frames)
        self.grasped = False
        self._low = 0

    def reset(self) -> None:
        """Forget the grasp (e.g. while the sensor is dead)."""
        self.grasped, self._low = False, 0

    def update(self, frame: NDArray[np.integer] | NDArray[np.floating], tare_sum: float) -> bool:
        """Feed one raw frame (10 x 16 or 160); returns whether the bar is grasped."""
        c = self.config
        f = np.asarray(frame)
        total = float(f.sum()) - tare_sum
        if not self.grasped:
            if int((f > GRASP_LEVEL).sum()) >= c.on_cells and total >= c.on_sum:
                self.grasped, self._low = True, 0
        elif total < c.off_sum:
            self._low += 1
            if self._low >= c.off_frames:
                self.grasped = False
        else:
            self._low = 0
        return self.grasped


class SensorState(NamedTuple):
    """The dead-sensor verdict after a frame."""

    alive: bool
    reason: str  # "" while alive; "constant" (every cell equal) or "frozen" (frame repeated)
    for_s: float  # how long the suspicious frames have lasted


class SensorWatch:
    """Dead-sensor check from frame stamps: frames that are constant (every cell equal: unplugged
    reads all zeros, a short all 127) or repeat the previous frame exactly (a stuck reader) for
    longer than ``budget_s`` make the sensor dead until a live frame arrives.

    A wrapped TMMAS always shows wrapping bias and cell noise, so neither happens on a working
    bar. While dead, nothing may be counted as grasped (the caller resets its grasp state).
    """

    def __init__(self, budget_s: float = 0.5) -> None:
        if not budget_s > 0:
            raise ValueError(f"dead-sensor budget must be > 0 s, got {budget_s}")
        self.budget_s = budget_s
        self._since: float | None = None
        self._reason = ""
        self._last: NDArray[np.integer] | None = None
        #: the last frame's bytes, when it was uint8 (np.array_equal of two uint8 frames of
        #: one length is the equality of their bytes)
        self._last_bytes: bytes | None = None
        self.state = SensorState(True, "", 0.0)

    def update(self, t: float, frame: NDArray[np.integer] | NDArray[np.floating]) -> SensorState:
        """Feed one frame stamped ``t`` (s); the verdict after it."""
        f = np.asarray(frame).reshape(-1)
        if f.dtype == np.uint8 and len(f):  # the TMMAS frames: compared as bytes, faster
            b = f.tobytes()
            if b.count(b[:1]) == len(b):
                reason = "constant"
            elif self._last_bytes is not None:
                reason = "frozen" if b == self._last_bytes else ""
            elif self._last is not None and np.array_equal(f, self._last):
                reason = "frozen"
            else:
                reason = ""
            self._last_bytes = b
        else:
            if bool(np.all(f == f[0])):
                reason = "constant"
            elif self._last is not None and np.array_equal(f, self._last):
                reason = "frozen"
            else:
                reason = ""
            self._last_bytes = None
        self._last = f.copy()
        if not reason:
            self._since, self._reason = None, ""
            self.state = SensorState(True, "", 0.0)
            return self.state
        if self._since is None or reason != self._reason:
            self._since = t if self._since is None else self._since
            self._reason = reason
        dur = t - self._since
        self.state = SensorState(dur < self.budget_s, reason, dur)
        return self.state


class SensorLevel(IntEnum):
    """A grip node's /diagnostics severity (the values of DiagnosticStatus OK, WARN, ERROR)."""

    OK = 0
    WARN = 1
    ERROR = 2


def sensor_health(state: SensorState, degraded: bool) -> tuple[SensorLevel, str]:
    """A grip node's severity and ``sensor`` text from the dead-sensor verdict: ERROR while the
    sensor is dead, else WARN while the node runs ``degraded`` (a synthetic source or model,
    no tare), else OK."""
    if not state.alive:
        return SensorLevel.ERROR, f"dead: {state.reason} frames for {state.for_s:.2f} s"
    return (SensorLevel.WARN if degraded else SensorLevel.OK), "ok"


class GripValues(NamedTuple):
    """The grip signals at one instant."""

    reflex_rate: float  # unexpected-behaviour reactions per minute
    grasp_lost: float  # 1.0 or 0.0


class GripSignals:
    """Turns reaction events, grasp state and the Bm switch into the two signals."""

    def __init__(self, window_s: float = 60.0, lost_after_s: float = 0.3) -> None:
        if not window_s > 0 or lost_after_s < 0:
            raise ValueError(
                f"window_s must be > 0 and lost_after_s >= 0, got {window_s}, {lost_after_s}"
            )
        self.window_s = window_s
        self.lost_after_s = lost_after_s
        self._reflexes: deque[float] = deque()
        self._off_since: float | None = None
        self._grasped = False
        self._bm = False

    def add_event(self, event: ReactionEvent) -> None:
        """Count a decided reaction (only unexpected-behaviour ones raise the rate)."""
        if event.kind is EventKind.UNEXPECTED:
            self._reflexes.append(event.t_grip)

    def set_grasp(self, t: float, grasped: bool) -> None:
        """The hand's grasp state at ``t``."""
        if grasped:
            self._off_since = None
        elif self._grasped or self._off_since is None:
            self._off_since = t
        self._grasped = grasped

    def set_switch(self, bm: bool) -> None:
        """The movement switch Bm (held = True)."""
        self._bm = bm

    def values(self, t: float) -> GripValues:
        """The signals at ``t``."""
        while self._reflexes and self._reflexes[0] < t - self.window_s:
            self._reflexes.popleft()
        n = sum(1 for r in self._reflexes if r <= t)
        lost = (
            self._bm
            and not self._grasped
            and self._off_since is not None
            and t - self._off_since >= self.lost_after_s
        )
        return GripValues(n * 60.0 / self.window_s, 1.0 if lost else 0.0)
