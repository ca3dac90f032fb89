"""The shared-control study: which way of sharing control hands over better, on the closed-loop
UR-10 (:mod:`pcrc_nodes.core.sim.closed_loop`) with a *simulated* operator.

Every session runs the ROS-free cores the nodes run, in one process, on one fake clock (the
sessions' time, so a run is deterministic): the confidence pipeline of the case study, the
arbiter (:class:`~pcrc_nodes.core.chain.arbiter.ArbiterCore` with its safety gate and the
enabling switch Bm), the robot share beside it
(:class:`~pcrc_nodes.core.chain.share.ShareArbiter`), and the mux
(:class:`~pcrc_nodes.core.act.mux.CommandMux` for switch and scale,
:class:`~pcrc_nodes.core.act.blend.BlendMux` for blend) at the UR controller's 125 Hz, its
output the only thing that moves the robot. Messages travel without latency or loss (the
verdicts are the consumers' "ok" ones); DDS, signing and timing are the live tests' business.

Modes (:data:`MODES`): ``switch`` (the thesis: dwell 0), ``switch_dwell`` (the shipped
closed-loop cell: 2 s dwell), ``blend`` (the robot share alpha, rate-limited) and ``scale``
(the dwell cell with the human's commands and the admittance slowed by g(Cbar)).

Per session (the blasting phase, Bb held): path error RMS and max; the time back on the path
after each drift (error above the 0.05 m boundary until below 0.02 m); peak joint acceleration
and jerk (finite differences of the applied joint velocities at 125 Hz) within 0.5 s of each
authority change; the number of authority changes; and "fighting": the operator's force
against the nozzle's motion (the component of the handlebar force opposite to the tip's
velocity, while it moves), its mean and the time it exceeds 5 N.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pcrc_nodes.core.act.blend import BlendMux, OutputKind, scale_to
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.chain.arbiter import ArbiterCore, Decision
from pcrc_nodes.core.chain.share import ShareArbiter
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.control import Authority, ControlValue
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.model.share import ShareParams
from pcrc_nodes.core.safety.gate import AuthorityGate
from pcrc_nodes.core.sim.closed_loop import ClosedLoopAnbot

__all__ = [
    "METRICS",
    "MODES",
    "ModeSpec",
    "SessionResult",
    "StudyTrace",
    "run_session",
    "run_study",
    "summarise",
]

_NS = 1_000_000_000
_PERIOD_NS = 8_000_000  # the UR controller's 125 Hz: commands and the mux's output
_DRIFT, _BACK = 0.05, 0.02  # m: the C4 error boundary, and "back on the path"
_WINDOW = 0.5  # s either side of a handover
_MOVING = 0.005  # m/s: the tip moves
_FIGHT_N = 5.0  # N: fighting


@dataclass(frozen=True, slots=True)
class ModeSpec:
    """One way of sharing control: the mux mode and the case-study changes it runs with."""

    name: str
    mux: str  # switch | blend | scale
    min_dwell: float
    share: ShareParams = field(default_factory=ShareParams)
    v_max: float = math.inf  # scale: |u| of the human's joint velocities <= v_max g (rad/s)
    description: str = ""


#: the study's modes, with the parameters they ran with
MODES: tuple[ModeSpec, ...] = (
    ModeSpec("switch", "switch", 0.0, description="the thesis's switch (dwell 0)"),
    ModeSpec("switch_dwell", "switch", 2.0, description="switch with a 2 s dwell (shipped cell)"),
    ModeSpec(
        "blend",
        "blend",
        0.0,
        ShareParams(band=100.0, max_rate=1.0),
        description="alpha = clip(-Omega / 100, 0, 1), at most 1/s",
    ),
    ModeSpec(
        "scale",
        "scale",
        2.0,
        ShareParams(c_low=0.5, c_high=0.95, g_min=0.25),
        v_max=0.3,
        description="switch with dwell, human slowed by g(Cbar) (0.25 at Cbar 0.5, 1 at 0.95)",
    ),
)

#: the reported metrics: key -> (label, unit)
METRICS: dict[str, tuple[str, str]] = {
    "path_rms": ("path error RMS", "m"),
    "path_max": ("path error max", "m"),
    "back_mean": ("time back on path after a drift, mean", "s"),
    "back_max": ("time back on path after a drift, max", "s"),
    "drifts": ("drifts (error > 0.05 m)", ""),
    "acc_peak": ("peak joint acceleration within 0.5 s of a handover", "rad/s^2"),
    "jerk_peak": ("peak joint jerk within 0.5 s of a handover", "rad/s^3"),
    "changes": ("authority changes", ""),
    "fight_mean": ("operator force against the motion, mean", "N"),
    "fight_time": ("time fighting (> 5 N against the motion)", "s"),
    "duration": ("blasting time", "s"),
}


@dataclass(frozen=True, slots=True)
class StudyTrace:
    """One session's 10 Hz trace (for the figures)."""

    t: tuple[float, ...]
    alpha: tuple[float, ...]
    authority: tuple[float, ...]  # 1 ROBOT, 0 HUMAN
    path_error: tuple[float, ...]
    scale: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class SessionResult:
    """One session's metrics (keys of :data:`METRICS`) and trace."""

    mode: str
    seed: int
    metrics: Mapping[str, float]
    trace: StudyTrace


def _mode_case(case: CaseStudy, mode: ModeSpec) -> CaseStudy:
    rc = case.role_change.model_copy(update={"min_dwell": mode.min_dwell})
    return case.model_copy(update={"role_change": rc})


class _Cell:
    """Arbiter, share and mux of one session on the session's clock (ns)."""

    SOURCES = (MuxSource("operator", Authority.HUMAN), MuxSource("planner", Authority.ROBOT))

    def __init__(self, case: CaseStudy, mode: ModeSpec) -> None:
        rc = case.role_change
        gate = AuthorityGate({"confidence": _NS // 2, "switch": _NS // 4}, require_switch=True)
        self.core = ArbiterCore(
            ControlValue(rc.params()), gate, round(rc.t_step * _NS), panic_button=-1
        )
        self.share = ShareArbiter(self.core, mode.share)
        timing = MuxTiming(
            command_timeout_ns=100_000_000,
            authority_timeout_ns=500_000_000,
            switch_hold_ns=200_000_000,
            output_period_ns=_PERIOD_NS,
        )
        self.mode = mode
        self.judge = _SessionJudge(timing.authority_timeout_ns)
        self.switch = CommandMux(self.SOURCES, timing, self.judge) if mode.mux != "blend" else None
        self.blend = BlendMux(self.SOURCES, timing) if mode.mux == "blend" else None
        self.authority = Authority.ROBOT
        self.alpha = 1.0
        self.scale = 1.0
        self.changes: list[float] = []
        self.stop_now = False

    def decided(self, d: Decision | None, now: int) -> None:
        if d is None:
            return
        v = self.share.value(d, now)
        if d.changed:
            self.changes.append(now / _NS)
        self.authority, self.alpha, self.scale = d.authority, v.alpha, v.scale
        if self.switch is not None:
            self.judge.heard(d.authority, now)
            self.switch.refresh(now)
            self.stop_now |= self.switch.take_stop()
        else:
            assert self.blend is not None
            self.stop_now |= self.blend.share(self.alpha, now)


class _SessionJudge:
    """The mux's verdict in the in-process session: the arbiter's newest decision, which a
    genuine in-process stream never contradicts, until ``timeout_ns`` passes without one."""

    def __init__(self, timeout_ns: int) -> None:
        self.timeout_ns = timeout_ns
        self.authority: Authority | None = None
        self.at_ns = 0

    def heard(self, authority: Authority, now_ns: int) -> None:
        self.authority, self.at_ns = authority, now_ns

    def state(self, now_ns: int) -> str:
        if self.authority is None:
            return "none"
        return "timeout" if now_ns - self.at_ns > self.timeout_ns else self.authority.value


def run_session(
    case: CaseStudy, mode: ModeSpec, seed: int, *, intent: str = "exp2"
) -> SessionResult:
    """One seeded session of ``intent`` under ``mode``; its metrics and trace."""
    case = _mode_case(case, mode)
    sim = ClosedLoopAnbot(intent, seed)
    pipe = Pipeline(case)
    cell = _Cell(case, mode)
    core = cell.core
    step_ns = round(case.role_change.t_step * _NS)
    h = sim.cfg.step
    zero = np.zeros(6)
    cell.decided(core.start(0), 0)
    n, k = 0, 0
    qd_prev = np.zeros(6)
    acc_prev = np.zeros(6)
    acc: list[float] = []
    jerk: list[float] = []
    err: list[float] = []
    fight: list[float] = []
    times: list[float] = []
    tr: dict[str, list[float]] = {x: [] for x in ("t", "alpha", "authority", "err", "scale")}
    tip_prev = sim.pose[:3, 3].copy()
    bb_on = sim.t_bb_on
    limit = max(sim.duration, 1.0)
    while not sim.finished and sim.t < limit:
        n += 1
        now = n * _PERIOD_NS
        t = now / _NS
        sim.advance(t)
        bm, bb = sim.switches()
        if now >= k * step_ns:  # a 10 Hz tick: switch message, confidence, decision
            cell.decided(core.switches((bm,), now), now)
            r = pipe.step(k * step_ns / _NS, {"path_error": sim.path_error(), "bm": bm, "bb": bb})
            core.confidence(k * step_ns, r.state.C, now)
            cell.decided(core.tick(now), now)
            tr["t"].append(t)
            tr["alpha"].append(cell.alpha)
            tr["authority"].append(1.0 if cell.authority is Authority.ROBOT else 0.0)
            tr["err"].append(sim.path_error())
            tr["scale"].append(cell.scale)
            k += 1
        cell.decided(core.watchdog(now), now)
        if mode.mux == "scale":
            sim.damping_gain = 1.0 / cell.scale
        out = _mux_step(cell, sim, now)
        if cell.stop_now:
            cell.stop_now = False
            out = zero if out is None else out
        if out is not None:
            sim.forwarded(t, out)
        # metrics on the applied motion (blasting phase)
        qd = sim.qdot
        a = (qd - qd_prev) / h
        j = (a - acc_prev) / h
        qd_prev, acc_prev = qd.copy(), a
        tip = sim.pose[:3, 3].copy()
        v = (tip - tip_prev) / h
        tip_prev = tip
        if t >= bb_on and (sim.t_bb_off is None or t < sim.t_bb_off):
            times.append(t)
            err.append(sim.path_error())
            acc.append(float(np.max(np.abs(a))))
            jerk.append(float(np.max(np.abs(j))))
            speed = float(np.linalg.norm(v))
            fight.append(max(0.0, -float(sim.force @ v) / speed) if speed > _MOVING else 0.0)
    metrics = _metrics(times, err, acc, jerk, fight, cell.changes, h)
    trace = StudyTrace(
        tuple(tr["t"]), tuple(tr["alpha"]), tuple(tr["authority"]), tuple(tr["err"]),
        tuple(tr["scale"]),
    )  # fmt: skip
    return SessionResult(mode.name, seed, metrics, trace)


def _mux_step(cell: _Cell, sim: ClosedLoopAnbot, now: int) -> np.ndarray | None:
    """Both sources' commands into the mux, then its output tick: the command to forward now
    (None: nothing new)."""
    if cell.blend is not None:
        a = cell.alpha
        bl = cell.blend
        out = None
        if a < 1.0:  # only a weighted source's command is computed
            got = bl.command(0, tuple(sim.human_command()), a, now)
            out = got if got.kind is OutputKind.BLEND else out
        if a > 0.0:
            got = bl.command(1, tuple(sim.robot_command()), a, now)
            out = got if got.kind is OutputKind.BLEND else out
        cell.stop_now |= bl.take_stop()
        if bl.tick(a, now).kind is OutputKind.STOP:
            return np.zeros(6)
        return None if out is None else np.asarray(out.values)
    mux = cell.switch
    assert mux is not None
    forwarded: np.ndarray | None = None
    role = mux.valid_authority(now)
    # only the authorised role's command can be forwarded: the other is not computed
    for i, src in enumerate(cell.SOURCES):
        if src.role is not role:
            continue
        cmd = sim.human_command() if src.role is Authority.HUMAN else sim.robot_command()
        if mux.command(i, now) is Verdict.FORWARDED:
            if cell.mode.mux == "scale":
                lim = cell.mode.v_max * (cell.scale if src.role is Authority.HUMAN else 1.0)
                cmd = np.array(scale_to(cmd.tolist(), lim), dtype=float)
            forwarded = cmd
        if mux.take_stop():
            cell.stop_now = True
    if mux.tick(now):
        return np.zeros(6)
    return forwarded


def _metrics(
    times: Sequence[float],
    err: Sequence[float],
    acc: Sequence[float],
    jerk: Sequence[float],
    fight: Sequence[float],
    changes: Sequence[float],
    h: float,
) -> dict[str, float]:
    e = np.asarray(err)
    backs: list[float] = []
    start: float | None = None
    for t, x in zip(times, err, strict=True):
        if start is None and x > _DRIFT:
            start = t
        elif start is not None and x < _BACK:
            backs.append(t - start)
            start = None
    if start is not None and times:
        backs.append(times[-1] - start)  # never back: counted to the end
    tt = np.asarray(times)
    near = np.zeros(len(times), dtype=bool)
    for c in changes:
        near |= np.abs(tt - c) <= _WINDOW
    f = np.asarray(fight)
    in_blast = [c for c in changes if times and times[0] <= c <= times[-1]]
    return {
        "path_rms": float(np.sqrt(np.mean(e**2))) if len(e) else math.nan,
        "path_max": float(np.max(e)) if len(e) else math.nan,
        "back_mean": float(np.mean(backs)) if backs else 0.0,
        "back_max": float(np.max(backs)) if backs else 0.0,
        "drifts": float(len(backs)),
        "acc_peak": float(np.max(np.asarray(acc)[near])) if near.any() else 0.0,
        "jerk_peak": float(np.max(np.asarray(jerk)[near])) if near.any() else 0.0,
        "changes": float(len(in_blast)),
        "fight_mean": float(np.mean(f)) if len(f) else 0.0,
        "fight_time": float(np.sum(f > _FIGHT_N) * h),
        "duration": float(len(times) * h),
    }


def run_study(
    case: CaseStudy,
    seeds: Sequence[int],
    modes: Sequence[ModeSpec] = MODES,
    progress: Callable[[str, int], None] | None = None,
) -> list[SessionResult]:
    """Every mode over every seed (deterministic: the same seeds give the same numbers)."""
    out = []
    for mode in modes:
        for seed in seeds:
            if progress is not None:
                progress(mode.name, seed)
            out.append(run_session(case, mode, seed))
    return out


def summarise(results: Sequence[SessionResult]) -> dict[str, dict[str, tuple[float, float]]]:
    """mode -> metric -> (mean, sd) over the mode's sessions."""
    by: dict[str, list[SessionResult]] = {}
    for r in results:
        by.setdefault(r.mode, []).append(r)
    out: dict[str, dict[str, tuple[float, float]]] = {}
    for mode, rs in by.items():
        out[mode] = {}
        for key in METRICS:
            vals = np.asarray([r.metrics[key] for r in rs])
            out[mode][key] = (float(np.mean(vals)), float(np.std(vals)))
    return out
