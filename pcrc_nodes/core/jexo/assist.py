"""The exoskeleton cell's rules (an extension beyond the thesis): who guides the Jexo.

ROS-free and ticked by the caller with model time (s). Authority ROBOT = the exoskeleton
guides (F_R active); HUMAN = the guidance yields (transparent admittance: the mux's stop).
The confidence chain's decision (the arbiter's authority: C4's path accuracy plus the grip
component, ``config/jexo_assist.yaml``) is an *input*; the event rules override it.

* **A1 (confidence decides)** Start in SAFE. Outside the holds below, with healthy grip input
  and a fresh decision of the confidence model (the arbiter's authority by its model, not by its
  safety gate, at most ``arbiter_timeout_s`` old), the cell follows it: ROBOT -> GUIDING,
  HUMAN -> HUMAN_LEADS. Without one it is SAFE. Leaving SAFE or a yield needs the laser point
  within ``resume_band_m`` of a path for ``resume_settle_s``; the guide then locks the path
  nearest the point (after a human-started change: the path the human chose).
* **A2 (human-started change)** A detected human-started event hands control to the human at
  the tick it is reported (HUMAN), whatever the confidence says, and holds it at least
  ``human_hold_s``; the deviation is not penalised (``accountable`` is 0 in the hold, so the
  path-accuracy tracker neither gains nor loses).
* **A3 (unexpected event)** A detected unexpected event (grip leads F_H) hands control to the
  human at the tick it is reported; the exoskeleton's actuation, and with it the disturbance, is
  cut by the mux's stop. HUMAN holds for at least ``unexpected_hold_s``. A3 wins over A2.
* **A4 (bad grip input)** A dead sensor (constant or frozen frames beyond the grip publisher's
  budget), a saturated one (at least ``saturated_cells`` cells at full scale for
  ``saturated_s``), or frames stopping (none for ``stale_s``) puts the cell in SAFE: HUMAN,
  i.e. no guidance force. Events reported while the grip input is bad, or within
  ``recover_s`` of it turning healthy, are discarded and counted, never acted on; SAFE ends
  only by A1 after ``recover_s`` of healthy input. Bad grip input therefore never hands
  control to the robot, and never produces a handover *event*: SAFE is one fixed state.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import P_MAX
from pcrc_nodes.core.grip.signal import SensorWatch
from pcrc_nodes.core.jexo.controller import Guide
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.guidance import PATHS
from pcrc_nodes.core.jexo.params import JexoParams
from pcrc_nodes.core.model.control import Authority

__all__ = [
    "EPS_S",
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
    "confidence_decision",
]

#: Model-time slack (s) of the duration comparisons, so 0.1 s tick grids compare exactly.
EPS_S = 1e-9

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

    SAFE = "safe"  # A4, start-up or no confidence decision: HUMAN, waiting for A1
    GUIDING = "guiding"  # ROBOT: the confidence model gives the exoskeleton control
    HUMAN_LEADS = "human_leads"  # HUMAN: the confidence model gives the human control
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
    arbiter_timeout_s: float = 0.5  # A1: the confidence decision at most this old
    event_delay_s: float = 0.05  # an event decided at t_d is heard from t_d + this
    confidence_delay_s: float = 0.2  # a confidence decision stamped t_c from t_c + this

    def __post_init__(self) -> None:
        for name in (
            "stale_s",
            "saturated_s",
            "recover_s",
            "resume_band_m",
            "resume_settle_s",
            "human_hold_s",
            "unexpected_hold_s",
            "arbiter_timeout_s",
        ):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}, expected a finite value > 0")
        for name in ("event_delay_s", "confidence_delay_s"):
            v = getattr(self, name)
            if not (np.isfinite(v) and 0 <= v <= 1.0):
                raise ValueError(f"{name} = {v}, expected a finite value in 0..1 s")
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
        if t - self._last_rx >= self.params.stale_s - EPS_S:
            return GripFault.STALE
        if not self._alive:
            return GripFault.DEAD
        if self._sat_since is not None and t - self._sat_since >= self.params.saturated_s - EPS_S:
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
        self._hold_until = -np.inf  # no resume before this (A2/A3 holds)
        self._healthy_since: float | None = None
        self._near_since: float | None = None
        self._authority = SAFE_AUTHORITY
        self.counts = AssistCounts()

    @property
    def accountable(self) -> bool:
        """False in an A2/A3 hold: the deviation then is not the human's to answer for."""
        return self.state not in (AssistState.YIELD_HUMAN, AssistState.YIELD_UNEXPECTED)

    def tick(
        self,
        t: float,
        fault: GripFault,
        path_distance_m: float,
        events: tuple[EventKind | None, ...] = (),
        confidence: Authority | None = None,
    ) -> Decision:
        """Decide at ``t``: the grip verdict, the point's distance to the nearest path, the
        kinds of the reaction events reported since the last tick (None: unclassified) and
        the confidence model's fresh decision (None: none)."""
        p = self.params
        # A4: bad grip input -> SAFE; events now are discarded.
        if fault is not _OK:
            self._healthy_since = None
            self._discard(events, fault.value)
            if self.state is not _SAFE:
                self.counts.faults += 1
                self._enter(_SAFE, t)
            return self._out(_FAULT_REASON[fault])
        if self._healthy_since is None:
            self._healthy_since = t
        recovering = t - self._healthy_since < p.recover_s - EPS_S
        if recovering:
            self._discard(events, "recovering")
            events = ()
        # The point's settling on a path (A1).
        if math.isfinite(path_distance_m) and path_distance_m <= p.resume_band_m:
            self._near_since = t if self._near_since is None else self._near_since
        else:
            self._near_since = None
        kinds = [k for k in events if k is not None] if events else ()
        if _UNEXPECTED in kinds:  # A3 wins over A2 (it also cuts the disturbance)
            if self.state is not _YIELD_UNEXPECTED:
                self.counts.handovers_unexpected += 1
            self._enter(_YIELD_UNEXPECTED, t)
            self._hold(t + p.unexpected_hold_s)
            if _HUMAN_STARTED in kinds:
                self._hold(t + p.human_hold_s)
            return self._out("A3: unexpected event")
        if _HUMAN_STARTED in kinds:
            # Whatever the state, no guidance for human_hold_s from the report.
            self._hold(t + p.human_hold_s)
            if self.state in _FOLLOWING:
                self.counts.handovers_human += 1
                self._enter(_YIELD_HUMAN, t)
                return self._out("A2: human-started change")
        if self.state in _FOLLOWING:
            if confidence is None:
                self._enter(_SAFE, t)
                return self._out("A1: no confidence decision")
            self._follow(t, confidence)
            return self._out(_GIVES[confidence])
        settled = self._near_since is not None and t - self._near_since >= p.resume_settle_s - EPS_S
        if recovering:
            reason = "A4: recovering"
        elif t < self._hold_until - EPS_S:
            reason = _HOLD[self.state]
        elif not settled:
            reason = _NOT_SETTLED[self.state]
        elif confidence is None:
            reason = _NO_DECISION[self.state]
        else:
            self.counts.resumes += 1
            self._follow(t, confidence)
            return self._out(_RESUME_GIVES[confidence])
        return self._out(reason)

    def _follow(self, t: float, confidence: Authority) -> None:
        want = _GUIDING if confidence is _ROBOT else _HUMAN_LEADS
        if want is not self.state:
            self._enter(want, t)

    def _hold(self, until: float) -> None:
        self._hold_until = max(self._hold_until, until)

    def _discard(self, events: tuple[EventKind | None, ...], why: str) -> None:
        if events:
            d = self.counts.discarded_events
            d[why] = d.get(why, 0) + len(events)

    def _enter(self, state: AssistState, t: float) -> None:
        self.state = state
        self._since = t

    def _out(self, reason: str) -> Decision:
        state = self.state
        a = _ROBOT if state is _GUIDING else _HUMAN
        changed = a is not self._authority
        self._authority = a
        return Decision(a, state, reason, changed)


# The members and reasons one tick uses, looked up once (a tick runs per F_H sample).
_OK, _SAFE, _GUIDING = GripFault.OK, AssistState.SAFE, AssistState.GUIDING
_HUMAN_LEADS, _YIELD_HUMAN = AssistState.HUMAN_LEADS, AssistState.YIELD_HUMAN
_YIELD_UNEXPECTED = AssistState.YIELD_UNEXPECTED
_FOLLOWING = (_GUIDING, _HUMAN_LEADS)
_UNEXPECTED, _HUMAN_STARTED = EventKind.UNEXPECTED, EventKind.HUMAN
_ROBOT, _HUMAN = Authority.ROBOT, Authority.HUMAN
_FAULT_REASON = {f: f"A4: grip input {f.value}" for f in GripFault}
_GIVES = {a: f"A1: confidence gives {a.value}" for a in Authority}
_RESUME_GIVES = {a: f"A1: resume, confidence gives {a.value}" for a in Authority}
_HOLD = {s: f"{s.value}: hold" for s in AssistState}
_NOT_SETTLED = {s: f"{s.value}: point not settled on a path" for s in AssistState}
_NO_DECISION = {s: f"{s.value}: no confidence decision" for s in AssistState}


class AssistTick(NamedTuple):
    """What the cell does at one F_H sample: the decision, the guidance command (None: the
    guidance yields) and the path-accuracy signals for the confidence chain."""

    decision: Decision
    command: NDArray[np.float64] | None
    path_error: float  # m, laser point to the path the guide has locked (C4's ``a``)
    bm: bool  # the grip input is healthy (A4 OK): the operator's hand is readable
    accountable: bool  # not in an A2/A3 hold (the deviation counts)


def confidence_decision(authority: str, reason: str) -> Authority | None:
    """The arbiter's authority as a confidence decision: only a decision of its model (reason
    ``model: ...``); one forced by its safety gate (stale input, latch) is none."""
    if not reason.startswith("model:"):
        return None
    try:
        return Authority(authority)
    except ValueError:
        return None


class AssistPipeline:
    """The assist node's work per message, ROS-free (the node, bag replays and the in-process
    session share it): grip frames through the dead-sensor watch and A4's checks; reaction
    events (the reaction node's) and the confidence decision (the arbiter's) kept until the
    next tick; one rules tick and one guide command per F_H sample."""

    def __init__(self, params: AssistParams = AssistParams(), dead_budget_s: float = 0.5) -> None:
        self.params = params
        self.jexo = JexoParams()
        self.paths = PATHS
        self.rules = AssistRules(params)
        self.grip = GripHealth(params)
        self.watch = SensorWatch(dead_budget_s)
        # The expected path changes only when the cell resumes (A1), never on a confidence edge.
        self.guide = Guide(self.jexo, PATHS, relock=False)
        self.point: NDArray[np.float64] | None = None
        self._dists: list[float] | None = None  # |D| of ``point`` to each path, if given
        self._pending: list[tuple[float, EventKind | None]] = []  # (heard from, kind)
        self._decisions: list[tuple[float, Authority | None]] = []  # received, not yet heard
        self._confidence: tuple[float, Authority | None] | None = None

    def on_pose(self, x: float, y: float, distances: Sequence[float] | None = None) -> None:
        """The laser point arrived; ``distances``: its |D| to each path, if the caller has
        them (a replay computes them for all its points at once, ``ClosedPath.distances``;
        else each tick computes them, ``Guide.distances``: the same values)."""
        self.point = np.array([x, y], dtype=float)
        self._dists = None if distances is None else list(distances)

    def on_frame(self, t: float, frame: NDArray[np.integer]) -> None:
        """A grip frame (the grip publisher's) stamped ``t``."""
        alive = self.watch.update(t, frame).alive
        self.grip.frame(t, frame, alive)

    def on_reaction(self, kind: EventKind | None, decided_t: float = 0.0) -> None:
        """A reaction event decided at model time ``decided_t`` was reported; the rules hear it
        at the first tick from ``decided_t + event_delay_s`` (at once if that has passed)."""
        self._pending.append((decided_t + self.params.event_delay_s, kind))

    def on_confidence(self, t: float, decision: Authority | None) -> None:
        """The confidence chain's decision stamped ``t`` (None: not a model decision); the
        rules hear it from ``t + confidence_delay_s``."""
        self._decisions.append((t, decision))

    def confidence(self, t: float) -> Authority | None:
        """The fresh confidence decision heard at ``t``, or None."""
        due = t + EPS_S - self.params.confidence_delay_s
        while self._decisions and self._decisions[0][0] <= due:
            self._confidence = self._decisions.pop(0)
        c = self._confidence
        if c is None or c[1] is None or t - c[0] > self.params.arbiter_timeout_s + EPS_S:
            return None
        return c[1]

    def on_force(
        self, t: float, f: tuple[float, float, float], confidence_clean: bool = True
    ) -> AssistTick | None:
        """An F_H sample stamped ``t`` (the tick); None before the first laser pose.
        ``confidence_clean``: the authority consumer's verdict on the confidence stream is
        clean now (False: none, timed out, or a conflict, a second publisher under the
        arbiter's name): then this tick has no confidence decision (A1: SAFE)."""
        del f  # the tick's clock; F_H itself is the reaction node's input
        if self.point is None:
            return None
        # |D| to each path, once per tick: the nearest (A1's band, the lock) and the locked one
        dists = self.guide.distances(self.point) if self._dists is None else self._dists
        if self._pending:
            kinds = tuple(k for due, k in self._pending if due <= t + EPS_S)
            self._pending = [(due, k) for due, k in self._pending if due > t + EPS_S]
        else:
            kinds = ()
        fault = self.grip.fault(t)
        confidence = self.confidence(t) if confidence_clean else None
        d = self.rules.tick(t, fault, min(dists), kinds, confidence)
        if d.reason.startswith("A1: resume"):
            self.guide.lock(self.point, dists)
        cmd = self.guide.command(self.point, self.jexo.standoff, d.authority is Authority.ROBOT)
        err = dists[self.guide.path]
        return AssistTick(d, cmd, err, fault is GripFault.OK, self.rules.accountable)
