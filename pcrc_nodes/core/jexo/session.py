"""The exoskeleton cell closed in one process: simulator, grip checks, reaction detector, the
confidence chain (``config/jexo_assist.yaml``: trackers, aggregator, control value), the cell's
rules (A1-A4, :mod:`pcrc_nodes.core.jexo.assist`) and the guide, ticked every control step.
The live graph runs the same pieces as nodes (grip publisher, reaction node, trackers,
aggregator, arbiter, assist node, mux); this runner is for the statistics that do not need DDS
(precision and recall over many events, the sensitivity sweep) and for tests.

Per tick (``dt`` = the simulator's 10 ms control step): on the confidence chain's 0.1 s grid the
model steps on the signals held at the tick (path error, bm and accountable from the assist
pipeline, reflex_rate from the reaction signals) and its authority is the rules' confidence
input; the rules decide from what was reported up to the end of the previous step; the guide
computes F_R if the authority is ROBOT (else the mux's stop: transparent); the simulator steps;
its grip frames go to the grip checks and, tared, with F_H to the detector.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.reaction import DetectorConfig, ReactionDetector, ReactionEvent
from pcrc_nodes.core.grip.signal import GripSignals
from pcrc_nodes.core.jexo.assist import AssistParams, AssistPipeline, AssistRules
from pcrc_nodes.core.jexo.controller import Guide
from pcrc_nodes.core.jexo.events import EventKind, TrueEvent
from pcrc_nodes.core.jexo.guidance import guidance_force
from pcrc_nodes.core.jexo.params import JexoParams
from pcrc_nodes.core.jexo.plant import JexoSim
from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import Pipeline

__all__ = [
    "LIVE_DETECTOR",
    "EventOutcome",
    "FrameFault",
    "SessionLog",
    "Summary",
    "jexo_case",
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
    confidence: list[tuple[float, float, Authority]] = field(default_factory=list)  # (t, C, model)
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
    case: CaseStudy | None = None,
) -> SessionLog:
    """Run one seeded session closed loop; ``gated=False`` lets the guide act throughout (the
    baseline without the cell)."""
    sim = JexoSim(scenario, seed, duration, params)
    baseline = Guide(sim.params, sim.paths)
    det = ReactionDetector(detector)
    pipe = AssistPipeline(assist or AssistParams())
    chain = Pipeline(case or jexo_case())
    t_step = round(chain.case.role_change.t_step / sim.params.dt)
    reflex = GripSignals(window_s=60.0)
    log = SessionLog(sim, rules=pipe.rules)
    fg = 0.0
    dt = sim.params.dt
    signals = {"path_error": 0.0, "bm": 0.0, "accountable": 1.0, "reflex_rate": 0.0}
    heard = pipe.params.event_delay_s  # the rules hear a detection this long after it
    while not sim.done:
        t = sim.i * dt
        pipe.on_pose(float(sim.p[0]), float(sim.p[1]))
        tick = pipe.on_force(t, (0.0, 0.0, 0.0))
        assert tick is not None
        d = tick.decision
        signals.update(
            path_error=tick.path_error, bm=float(tick.bm), accountable=float(tick.accountable)
        )
        if sim.i % t_step == 0:  # the chain ticks on the signals held at t; the rules hear
            signals["reflex_rate"] = reflex.values(t).reflex_rate  # its decision next tick
            r = chain.step(t, {k: signals[k] for k in chain.signals})
            pipe.on_confidence(t, r.authority)
            log.confidence.append((t, r.state.C, r.authority))
        cmd = tick.command if gated else baseline.command(sim.p, sim.standoff, True)
        st = sim.step(cmd)
        for k in sim.grip_due(st.t):
            tk = float(sim.t_grip[k])
            frame = sim.frames[k]
            if fault is not None:
                got = fault(tk, frame)
                if got is None:
                    continue
                frame = got
            pipe.on_frame(tk, frame)
            fg = float(frame.astype(np.int64).sum()) - sim.tare
            if pipe.watch.state.alive:  # the grip publisher flags dead frames sensor_ok = 0
                for e in det.push_grip(tk, fg):
                    log.detections.append((tk + heard, e))
                    pipe.on_reaction(e.kind, tk)
                    reflex.add_event(e)
        for e in det.push_force(st.t, tuple(float(x) for x in st.f_h)):
            log.detections.append((st.t + heard, e))
            pipe.on_reaction(e.kind, st.t)
            reflex.add_event(e)
        log.t.append(st.t)
        log.f_h.append(st.f_h)
        log.f_r.append(st.f_r)
        log.f_g.append(fg)
        log.authority.append(d.authority)
        log.reason.append(d.reason)
        log.opposing.append(st.opposing_n)
        log.point.append(st.point)
        log.guide_path.append(pipe.guide.path)
        log.intended_path.append(st.intended_path)
    return log


def jexo_case() -> CaseStudy:
    """The cell's confidence case study (``config/jexo_assist.yaml``)."""
    from pcrc_nodes.resources import shipped

    return load_case_study(shipped("jexo_assist.yaml"))


class EventOutcome(NamedTuple):
    """One injected event and what the cell did about it."""

    truth: TrueEvent
    detected: EventKind | None  # the matched detection's kind (None: missed or unclassified)
    matched: bool
    reported_s: float | None  # when the detection reached the rules (s)
    handover_s: float | None  # first tick at or after the report with authority HUMAN
    opposing_max_n: float  # the human's largest push against the guidance, event to handover
    pushes_after: int  # ticks with guidance applied after the report, within the hold
    lead_s: float | None = None  # the matched detection's recovered lead t_force - t_grip (s)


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
            out.append(EventOutcome(te, None, False, None, None, float("nan"), 0, None))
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
                e.lead_s,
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
