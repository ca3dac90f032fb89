"""The exoskeleton cell's rules (an extension beyond the thesis): who guides the Jexo.

ROS-free and ticked by the caller with model time (s). Authority ROBOT = the exoskeleton
guides (F_R active); HUMAN = the guidance yields (transparent admittance: the mux's stop).

* **A1 (guide)** Start in SAFE; from SAFE or a yield the cell returns to ROBOT only when the
  grip input is healthy, the laser point has stayed within ``resume_band_m`` of a path for
  ``resume_settle_s``, and (after a yield) the yield's minimum time has passed.
* **A2 (human-started change)** A detected human-started event hands control to the human at
  the tick it is reported (HUMAN); the deviation is not penalised. Guidance resumes by A1, and
  the guide then locks the path nearest the point: the path the human chose.
* **A3 (unexpected event)** A detected unexpected event (grip leads F_H) hands control to the
  human at the tick it is reported; the exoskeleton's actuation, and with it the disturbance, is
  cut by the mux's stop. HUMAN holds for at least ``unexpected_hold_s``.
* **A4 (bad grip input)** A dead sensor (constant or frozen frames beyond the grip publisher's
  budget), a saturated one (at least ``saturated_cells`` cells at full scale for
  ``saturated_s``), or frames stopping (none for ``stale_s``) puts the cell in SAFE: HUMAN,
  i.e. no guidance force. Events reported while the grip input is bad, or within
  ``recover_s`` of it turning healthy, are discarded and counted, never acted on; SAFE ends
  only by A1 after ``recover_s`` of healthy input. Bad grip input therefore never hands
  control to the robot, and never produces a handover *event*: SAFE is one fixed state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.jexo import EventKind
from pcrc_nodes.core.grip.sensor import P_MAX
from pcrc_nodes.core.model.control import Authority

__all__ = [
    "SAFE_AUTHORITY",
    "AssistCounts",
    "AssistParams",
    "AssistPipeline",
    "AssistRules",
    "AssistState",
    "AssistTick",
    "Decision",
    "GripFault",
    "GripHealth",
]

#: Model-time slack (s) of the duration comparisons, so 0.1 s tick grids compare exactly.
_EPS = 1e-9

#: A4: what the cell falls back to. HUMAN here means "no guidance force" (the mux's stop).
SAFE_AUTHORITY = Authority.HUMAN


class GripFault(StrEnum):
    """Why the grip input is not usable (A4)."""

    OK = "ok"
    DEAD = "dead"  # constant or frozen frames beyond the budget (all zeros: unplugged)
    SATURATED = "saturated"
    STALE = "stale"  # no frame for ``stale_s``
    NONE_YET = "none_yet"  # no frame at all yet


class AssistState(StrEnum):
    """The cell's mode."""

    SAFE = "safe"  # A4 or start-up: HUMAN, waiting for A1
    GUIDING = "guiding"  # ROBOT
    YIELD_HUMAN = "yield_human"  # A2: HUMAN after a human-started change
    YIELD_UNEXPECTED = "yield_unexpected"  # A3: HUMAN after an unexpected event


@dataclass(frozen=True, slots=True)
class AssistParams:
    """The cell's parameters (``config/cells/jexo_assist.yaml``)."""

    stale_s: float = 0.1  # A4: no grip frame this long (5 frames at 50 Hz)
    saturated_cells: int = 40  # A4: a frame with this many cells at full scale is saturated
    saturated_s: float = 0.2  # A4: ... lasting this long
    recover_s: float = 2.0  # A4: healthy grip input this long before events count again
    resume_band_m: float = 0.05  # A1: the point within this of a path ...
    resume_settle_s: float = 0.5  # A1: ... for this long
    human_hold_s: float = 1.0  # A2: HUMAN at least this long
    unexpected_hold_s: float = 2.0  # A3: HUMAN at least this long

    def __post_init__(self) -> None:
        for name in (
            "stale_s",
            "saturated_s",
            "recover_s",
            "resume_band_m",
            "resume_settle_s",
            "human_hold_s",
            "unexpected_hold_s",
        ):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}, expected a finite value > 0")
        if not 0 < self.saturated_cells <= 160:
            raise ValueError(f"saturated_cells = {self.saturated_cells}, expected 1..160")


class GripHealth:
    """A4's frame checks: saturation and staleness (the dead check is the grip publisher's
    ``SensorWatch``, passed in as ``alive``)."""

    def __init__(self, params: AssistParams) -> None:
        self.params = params
        self._last_rx: float | None = None
        self._sat_since: float | None = None
        self._alive = True

    def frame(self, t: float, frame: NDArray[np.integer], alive: bool = True) -> None:
        """A frame stamped ``t`` arrived; ``alive`` is the dead-sensor verdict on it."""
        self._last_rx = t
        self._alive = alive
        n_sat = int(np.count_nonzero(np.asarray(frame).reshape(-1) >= P_MAX))
        if n_sat >= self.params.saturated_cells:
            self._sat_since = t if self._sat_since is None else self._sat_since
        else:
            self._sat_since = None

    def fault(self, t: float) -> GripFault:
        """The grip input's verdict at ``t``."""
        if self._last_rx is None:
            return GripFault.NONE_YET
        if t - self._last_rx >= self.params.stale_s - _EPS:
            return GripFault.STALE
        if not self._alive:
            return GripFault.DEAD
        if self._sat_since is not None and t - self._sat_since >= self.params.saturated_s - _EPS:
            return GripFault.SATURATED
        return GripFault.OK


class Decision(NamedTuple):
    """One tick's outcome."""

    authority: Authority
    state: AssistState
    reason: str
    changed: bool  # the authority differs from the previous tick's


@dataclass(slots=True)
class AssistCounts:
    """Counters for ``/diagnostics``."""

    handovers_human: int = 0
    handovers_unexpected: int = 0
    resumes: int = 0
    faults: int = 0
    discarded_events: dict[str, int] = field(default_factory=dict)


class AssistRules:
    """A1-A4 as a tick-driven state machine."""

    def __init__(self, params: AssistParams = AssistParams()) -> None:
        self.params = params
        self.state = AssistState.SAFE
        self._since = -np.inf  # when the current state began
        self._healthy_since: float | None = None
        self._near_since: float | None = None
        self._authority = SAFE_AUTHORITY
        self.counts = AssistCounts()

    def tick(
        self,
        t: float,
        fault: GripFault,
        path_distance_m: float,
        events: tuple[EventKind | None, ...] = (),
    ) -> Decision:
        """Decide at ``t``: the grip verdict, the point's distance to the nearest path, and
        the kinds of the reaction events reported since the last tick (None: unclassified)."""
        p = self.params
        reason = ""
        # A4: bad grip input -> SAFE; events now are discarded.
        if fault is not GripFault.OK:
            self._healthy_since = None
            self._discard(events, fault.value)
            if self.state is not AssistState.SAFE:
                self.counts.faults += 1
                self._enter(AssistState.SAFE, t)
            return self._out(t, f"A4: grip input {fault.value}")
        if self._healthy_since is None:
            self._healthy_since = t
        recovering = t - self._healthy_since < p.recover_s - _EPS
        if recovering:
            self._discard(events, "recovering")
            events = ()
        # The point's settling on a path (A1).
        if np.isfinite(path_distance_m) and path_distance_m <= p.resume_band_m:
            self._near_since = t if self._near_since is None else self._near_since
        else:
            self._near_since = None
        kinds = [k for k in events if k is not None]
        if EventKind.UNEXPECTED in kinds:  # A3 wins over A2 (it also cuts the disturbance)
            if self.state is not AssistState.YIELD_UNEXPECTED:
                self.counts.handovers_unexpected += 1
            self._enter(AssistState.YIELD_UNEXPECTED, t)
            return self._out(t, "A3: unexpected event")
        if EventKind.HUMAN in kinds:
            if self.state is AssistState.GUIDING:
                self.counts.handovers_human += 1
                self._enter(AssistState.YIELD_HUMAN, t)
                return self._out(t, "A2: human-started change")
            if self.state is AssistState.YIELD_HUMAN:
                self._since = t  # a further change: the hold restarts
        if self.state is not AssistState.GUIDING:
            hold = {
                AssistState.SAFE: 0.0,
                AssistState.YIELD_HUMAN: p.human_hold_s,
                AssistState.YIELD_UNEXPECTED: p.unexpected_hold_s,
            }[self.state]
            settled = (
                self._near_since is not None and t - self._near_since >= p.resume_settle_s - _EPS
            )
            if recovering:
                reason = "A4: recovering"
            elif t - self._since < hold - _EPS:
                reason = f"{self.state.value}: hold"
            elif not settled:
                reason = f"{self.state.value}: point not settled on a path"
            else:
                self.counts.resumes += 1
                self._enter(AssistState.GUIDING, t)
                return self._out(t, "A1: resume guiding")
            return self._out(t, reason)
        return self._out(t, "A1: guiding")

    def _discard(self, events: tuple[EventKind | None, ...], why: str) -> None:
        if events:
            d = self.counts.discarded_events
            d[why] = d.get(why, 0) + len(events)

    def _enter(self, state: AssistState, t: float) -> None:
        self.state = state
        self._since = t

    def _out(self, t: float, reason: str) -> Decision:
        a = Authority.ROBOT if self.state is AssistState.GUIDING else Authority.HUMAN
        changed = a is not self._authority
        self._authority = a
        return Decision(a, self.state, reason, changed)


class AssistTick(NamedTuple):
    """What the cell does at one F_H sample: the decision and the guidance command (None:
    the guidance yields), and the reaction events decided with that sample."""

    decision: Decision
    command: NDArray[np.float64] | None
    events: tuple[Any, ...]


class AssistPipeline:
    """The assist node's work per message, ROS-free (the node and bag replays share it):
    grip frames through the dead-sensor watch, A4's checks and the reaction detector; one
    rules tick and one guide command per F_H sample. Detections decided with a sample are
    acted on at the next tick (as they reach the rules one sample later in the live cell)."""

    def __init__(
        self,
        params: AssistParams = AssistParams(),
        dead_budget_s: float = 0.5,
        detector: Any = None,
    ) -> None:
        from pcrc_nodes.core.grip.jexo import JexoParams
        from pcrc_nodes.core.grip.reaction import ReactionDetector
        from pcrc_nodes.core.grip.signal import SensorWatch
        from pcrc_nodes.core.sim.jexo import PATHS, Guide
        from pcrc_nodes.core.sim.jexo_session import LIVE_DETECTOR

        self.jexo = JexoParams()
        self.paths = PATHS
        self.rules = AssistRules(params)
        self.grip = GripHealth(params)
        self.watch = SensorWatch(dead_budget_s)
        self.detector = ReactionDetector(detector or LIVE_DETECTOR)
        self.guide = Guide(self.jexo, PATHS)
        self.tare: float | None = None
        self.point: NDArray[np.float64] | None = None
        self._pending: list[Any] = []

    def on_tare(self, tare_sum: float) -> None:
        """A tare (the bare bar's sum) arrived."""
        self.tare = float(tare_sum)

    def on_pose(self, x: float, y: float) -> None:
        """The laser point arrived."""
        self.point = np.array([x, y], dtype=float)

    def on_frame(self, t: float, frame: NDArray[np.integer]) -> list[Any]:
        """A grip frame stamped ``t``; returns the reaction events it decided."""
        alive = self.watch.update(t, frame).alive
        self.grip.frame(t, frame, alive)
        if not alive or self.tare is None:
            return []
        fg = float(np.asarray(frame).astype(np.int64).sum()) - self.tare
        out = self.detector.push_grip(t, fg)
        self._pending += out
        return out

    def on_force(self, t: float, f: tuple[float, float, float]) -> AssistTick | None:
        """An F_H sample stamped ``t`` (the tick); None before the first laser pose."""
        if self.point is None:
            return None
        from pcrc_nodes.core.grip.jexo import guidance_force

        dist = min(
            float(np.linalg.norm(guidance_force(self.point, p, self.jexo)[1])) for p in self.paths
        )
        kinds = tuple(e.kind for e in self._pending)
        self._pending = []
        fault = self.grip.fault(t) if self.tare is not None else GripFault.NONE_YET
        d = self.rules.tick(t, fault, dist, kinds)
        cmd = self.guide.command(self.point, self.jexo.standoff, d.authority is Authority.ROBOT)
        new = self.detector.push_force(t, f)
        self._pending += new
        return AssistTick(d, cmd, tuple(new))
