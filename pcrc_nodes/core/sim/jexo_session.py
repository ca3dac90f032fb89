"""The exoskeleton cell closed in one process: simulator, grip checks, reaction detector, the
cell's rules (A1-A4, :mod:`pcrc_nodes.core.act.jexo_assist`) and the guide, ticked every control
step. The live graph runs the same pieces as nodes; this runner is for the statistics that do
not need DDS (precision and recall over many events, the sensitivity sweep) and for tests.

Per tick (``dt`` = the simulator's 10 ms control step): the rules decide from what was reported
up to the end of the previous step; the guide computes F_R if the authority is ROBOT (else the
mux's stop: transparent); the simulator steps; its grip frames and F_H go to the detector.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.act.jexo_assist import AssistParams, AssistRules, GripHealth
from pcrc_nodes.core.grip.jexo import EventKind, JexoParams, TrueEvent, guidance_force
from pcrc_nodes.core.grip.reaction import DetectorConfig, ReactionDetector, ReactionEvent
from pcrc_nodes.core.grip.signal import SensorWatch
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.sim.jexo import Guide, JexoSim

__all__ = [
    "LIVE_DETECTOR",
    "EventOutcome",
    "FrameFault",
    "SessionLog",
    "Summary",
    "outcomes",
    "path_distance",
    "run_session",
    "summarise",
]

F64 = NDArray[np.float64]

#: The reaction detector as the cell runs it: decided 0.5 s after the grip onset (the offline
#: default waits 1.2 s), with F_H searched +-0.5 s around it.
LIVE_DETECTOR = DetectorConfig(decide_s=0.5, force_search_s=0.5)

#: A grip fault injector: (stamp s, frame) -> the frame to deliver, or None (no frame).
FrameFault = Callable[[float, NDArray[np.uint8]], NDArray[np.uint8] | None]


def path_distance(point: F64, sim: JexoSim) -> float:
    """Distance (m) from ``point`` to the nearest of the session's paths."""
    return min(float(np.linalg.norm(guidance_force(point, p, sim.params)[1])) for p in sim.paths)


@dataclass(slots=True)
class SessionLog:
    """Everything a session did, one row per control step."""

    sim: JexoSim
    t: list[float] = field(default_factory=list)
    f_h: list[F64] = field(default_factory=list)
    f_r: list[F64] = field(default_factory=list)
    f_g: list[float] = field(default_factory=list)  # newest tared grip sum at the step
    authority: list[Authority] = field(default_factory=list)
    reason: list[str] = field(default_factory=list)
    opposing: list[float] = field(default_factory=list)
    detections: list[tuple[float, ReactionEvent]] = field(default_factory=list)  # (reported, e)
    point: list[F64] = field(default_factory=list)  # laser point on the wall (m)
    guide_path: list[int] = field(default_factory=list)  # the path the guide has locked
    intended_path: list[int] = field(default_factory=list)  # the human's (truth)
    rules: AssistRules | None = None

    @property
    def events(self) -> tuple[TrueEvent, ...]:
        """The injected ground truth."""
        return self.sim.events


def run_session(
    scenario: str,
    seed: int,
    duration: float = 60.0,
    params: JexoParams | None = None,
    detector: DetectorConfig = LIVE_DETECTOR,
    assist: AssistParams | None = None,
    gated: bool = True,
    fault: FrameFault | None = None,
) -> SessionLog:
    """Run one seeded session closed loop; ``gated=False`` lets the guide act throughout (the
    baseline without the cell)."""
    sim = JexoSim(scenario, seed, duration, params)
    guide = Guide(sim.params, sim.paths)
    det = ReactionDetector(detector)
    assist = assist or AssistParams()
    health = GripHealth(assist)
    watch = SensorWatch()
    rules = AssistRules(assist)
    log = SessionLog(sim, rules=rules)
    pending: list[ReactionEvent] = []
    fg = 0.0
    dt = sim.params.dt
    while not sim.done:
        t = sim.i * dt
        fault_now = health.fault(t)
        d = rules.tick(t, fault_now, path_distance(sim.p, sim), tuple(e.kind for e in pending))
        for e in pending:
            log.detections.append((t, e))
        pending = []
        active = d.authority is Authority.ROBOT or not gated
        st = sim.step(guide.command(sim.p, sim.standoff, active))
        for k in sim.grip_due(st.t):
            tk = float(sim.t_grip[k])
            frame = sim.frames[k]
            if fault is not None:
                got = fault(tk, frame)
                if got is None:
                    continue
                frame = got
            alive = watch.update(tk, frame).alive
            health.frame(tk, frame, alive)
            fg = float(frame.astype(np.int64).sum()) - sim.tare
            if alive:
                pending += det.push_grip(tk, fg)
        pending += det.push_force(st.t, tuple(float(x) for x in st.f_h))
        log.t.append(st.t)
        log.f_h.append(st.f_h)
        log.f_r.append(st.f_r)
        log.f_g.append(fg)
        log.authority.append(d.authority)
        log.reason.append(d.reason)
        log.opposing.append(st.opposing_n)
        log.point.append(st.point)
        log.guide_path.append(guide.path)
        log.intended_path.append(st.intended_path)
    return log


class EventOutcome(NamedTuple):
    """One injected event and what the cell did about it."""

    truth: TrueEvent
    detected: EventKind | None  # the matched detection's kind (None: missed or unclassified)
    matched: bool
    reported_s: float | None  # when the detection reached the rules (s)
    handover_s: float | None  # first tick at or after the report with authority HUMAN
    opposing_max_n: float  # the human's largest push against the guidance, event to handover
    pushes_after: int  # ticks with guidance applied after the report, within the hold


def outcomes(log: SessionLog, window: tuple[float, float] = (-0.3, 0.8)) -> list[EventOutcome]:
    """Match detections to injected events (nearest unmatched within ``window``)."""
    t = np.asarray(log.t)
    applied = np.array([float(np.linalg.norm(f)) > 0 for f in log.f_r])
    human = np.array([a is Authority.HUMAN for a in log.authority])
    opp = np.asarray(log.opposing)
    used = [False] * len(log.detections)
    hold = log.rules.params.human_hold_s if log.rules is not None else 1.0
    out = []
    for te in log.events:
        best, best_d = -1, np.inf
        for j, (_, e) in enumerate(log.detections):
            dd = e.t - te.t
            if not used[j] and window[0] <= dd <= window[1] and abs(dd) < best_d:
                best, best_d = j, abs(dd)
        if best < 0:
            out.append(EventOutcome(te, None, False, None, None, float("nan"), 0))
            continue
        used[best] = True
        rep, e = log.detections[best]
        # Row i covers the step that starts at t[i] - dt; its authority was decided there.
        i0 = int(np.searchsorted(t, rep + 1e-9, side="left"))
        hand = np.flatnonzero(human[i0:])
        ho = float(t[i0 + hand[0]] - (t[1] - t[0])) if hand.size else None
        seg = (t >= te.t) & (t <= (ho if ho is not None else rep) + 1e-9)
        after = (t > rep + 1e-9) & (t <= rep + hold + 1e-9)
        out.append(
            EventOutcome(
                te,
                e.kind,
                True,
                rep,
                ho,
                float(opp[seg].max()) if seg.any() else 0.0,
                int(np.count_nonzero(applied[after])),
            )
        )
    return out


class Summary(NamedTuple):
    """Precision and recall per kind over many sessions, and the handover figures."""

    kind: EventKind
    n_true: int
    n_detected_as: int  # detections (matched or not) classified as this kind
    correct: int
    precision: float
    recall: float
    handover_p50_s: float  # injected event start -> handover, correct detections
    handover_p99_s: float
    opposing_max_n: float  # largest human push against the guidance before a handover
    pushes_after_max: int  # most guidance ticks after a report, within the hold


def summarise(logs: list[SessionLog]) -> list[Summary]:
    """One summary per kind over ``logs``."""
    rows: list[EventOutcome] = []
    det_kinds: list[EventKind | None] = []
    for lg in logs:
        rows += outcomes(lg)
        det_kinds += [e.kind for _, e in lg.detections]
    out = []
    for k in EventKind:
        mine = [r for r in rows if r.truth.kind is k]
        if not mine:
            continue
        ok = [r for r in mine if r.detected is k]
        n_as = sum(1 for x in det_kinds if x is k)
        lat = [r.handover_s - r.truth.t for r in ok if r.handover_s is not None]
        out.append(
            Summary(
                k,
                len(mine),
                n_as,
                len(ok),
                len(ok) / n_as if n_as else 1.0,
                len(ok) / len(mine),
                float(np.percentile(lat, 50)) if lat else float("nan"),
                float(np.percentile(lat, 99)) if lat else float("nan"),
                max((r.opposing_max_n for r in ok), default=float("nan")),
                max((r.pushes_after for r in ok), default=0),
            )
        )
    return out
