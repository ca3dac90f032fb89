"""The Jexo's plant (thesis 3.3): the laser point on the wall under admittance control, the
simulated human who moves it, and the grip they render, run open loop or closed loop.

The blasting (laser) point moves on the wall under M a + B v = F_H + F_R + F_dist. F_H is the
human's force on the handlebar (load cell, 100 Hz); F_R the guidance force
(:mod:`pcrc_nodes.core.jexo.guidance`); F_dist an injected disturbance. F_G (the grip) is the
tared sum of TMMAS frames rendered by the sensor model
(:class:`pcrc_nodes.core.grip.sensor.Sensor`) at 50 Hz. Two drivers:

* :func:`simulate` renders a whole session open loop (the thesis's offline use), with the
  guidance always acting on the path the human is on. Experiment 1: random perpendicular
  disturbances (unexpected robot behaviour); the grip tightens reflexively ~130 ms later and the
  corrective push follows ~200 ms after that. Experiment 2: the human switches paths; the push
  comes first and the grip follows ~300 ms later.
* :class:`JexoSim` is stepped one control period at a time and is told each step which
  guidance command reached the exoskeleton (what pcrc's mux forwarded), so the loop is closed
  (an extension beyond the thesis). F_act = F_R + F_dist while the exoskeleton is actuated and
  F_act = 0 when the forwarded command is a stop (``None``): a stop is transparent admittance,
  and it also cuts an injected disturbance (the exoskeleton's own misbehaviour is part of its
  actuation). The human cooperates along the path they intend, corrects disturbances after the
  voluntary delay, and starts path changes by pushing toward the other loop; while the guidance
  (:class:`pcrc_nodes.core.jexo.controller.Guide`) resists, the push grows by the force the
  guidance opposes with (the human has to overcome it). That added push is the *opposing force*
  reported per step. The grip is rendered in advance for the human's own changes (their
  follow-up grip does not depend on what pcrc does), and when a disturbance starts for its
  reflex. The exoskeleton can misbehave only while it actuates: a scheduled disturbance starts
  at the first actuated step from its time (or is dropped after :data:`DISTURBANCE_WAIT_S`), so
  :attr:`JexoSim.events` holds the disturbances actually injected, filled in as the session
  runs.

Both drivers are built from one copy of the plant and of the human's common parts: the
admittance step, the everyday force, cooperation along the path, the disturbance and the
corrective push, the grip envelope and its rises, and the draws of each event's size and
latencies. What stays apart is what the two humans do differently (how they turn corners, keep
to the path and change paths, and the closed loop's push against the guidance) and the order
in which each driver draws from its generator, which every output depends on.

**Every timing and size of the human is injected, not measured** (:class:`JexoParams`, the
``thesis`` preset of :data:`pcrc_nodes.core.jexo.params.PRESETS`: the thesis's ~200 / ~300 ms
and Table 3.7's increases): reflex latency ``reflex_s`` (disturbance -> grip), corrective-push
latency ``voluntary_s`` (disturbance -> push), follow latency ``follow_s`` (push -> grip on a
path change). Each :class:`~pcrc_nodes.core.jexo.events.TrueEvent` records what was injected,
so a detector is scored "injected -> recovered", never presented as a finding about people.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import RATE_HZ, Grasp, Hand, Sensor
from pcrc_nodes.core.jexo.events import EventKind, TrueEvent
from pcrc_nodes.core.jexo.guidance import (
    PATH_A,
    PATH_B,
    PATHS,
    guidance_with_corner,
    nearest_on_path,
)
from pcrc_nodes.core.jexo.params import JexoParams, preset
from pcrc_nodes.core.jexo.pointing import joint_positions

__all__ = [
    "DISTURBANCE_WAIT_S",
    "SCENARIOS",
    "TARE_FRAMES",
    "JexoSim",
    "JexoStep",
    "Session",
    "simulate",
]

F64 = NDArray[np.float64]

# -- the plant and the human, as both drivers use them ----------------------------------------
# Each helper is the one copy of what both simulators did in the same operations in the same
# order, and draws from the generator in the same order, so the sessions are bit for bit those
# of the two simulators before they shared them. The drivers keep what differs between them:
# their event schedules (drawn in different orders from different streams), how the human turns
# corners, keeps to the path and changes paths, and the tare.

#: The human's own path keeping in the closed loop (injected): a weak spring toward their
#: path, capped.
_KEEP_N_PER_M = 20.0
_KEEP_MAX_N = 3.0


class _Disturbance(NamedTuple):
    """An injected disturbance (experiment 1) and the human's reaction to it."""

    start: float  # s: scheduled (closed loop: then the actual start, the first actuated step)
    duration: float  # s
    force: float  # N
    side: float  # +1 / -1: which way across the path
    push: float  # s after the start, the human's corrective push begins
    reflex: float  # s after the start, the grip reflex begins
    pct: float  # % grip increase (Table 3.7)


def _draw_increase(rng: np.random.Generator, spec: tuple[float, float, float, float]) -> float:
    """A grip increase (%) from Table 3.7's mean and sd, clipped to its min and max."""
    mean, sd, lo, hi = spec
    return float(np.clip(rng.normal(mean, sd), lo, hi))


def _draw_disturbance(rng: np.random.Generator, p: JexoParams, start: float) -> _Disturbance:
    """A disturbance scheduled at ``start``: its grip increase, duration, force, side, and the
    injected latencies of the corrective push and of the grip reflex."""
    pct = _draw_increase(rng, p.unexpected_pct)
    duration = float(rng.uniform(*p.disturbance_s))
    force = float(rng.uniform(*p.disturbance_n))
    side = float(rng.choice([-1.0, 1.0]))
    push = max(0.2, float(rng.normal(*p.voluntary_s)))
    reflex = max(0.05, float(rng.normal(*p.reflex_s)))
    return _Disturbance(start, duration, force, side, push, reflex, pct)


def _draw_path_change(rng: np.random.Generator, p: JexoParams) -> tuple[float, float]:
    """A human-started path change: its grip increase and the injected follow latency (s)."""
    pct = _draw_increase(rng, p.human_pct)
    return pct, max(0.15, float(rng.normal(*p.follow_s)))


def _everyday_force(rng: np.random.Generator, n: int, dt: float, duration: float) -> F64:
    """The human's everyday force (n, 2) N on the ``dt`` grid: a slow wander, and small pushes
    that change nothing (no grip change), one per 10 s."""
    wander = np.clip(np.cumsum(rng.normal(0, 0.08, (n, 2)), axis=0), -2.0, 2.0)
    t = np.arange(n, dtype=np.float64) * dt
    for _ in range(int(duration / 10)):
        c, w = float(rng.uniform(0, duration)), float(rng.uniform(0.3, 0.7))
        ang = float(rng.uniform(0, 2 * np.pi))
        bump = float(rng.uniform(3.0, 7.0)) * np.exp(-0.5 * ((t - c) / w) ** 2)
        wander += bump[:, None] * np.array([np.cos(ang), np.sin(ang)])
    out: F64 = wander
    return out


def _grip_times(duration: float) -> F64:
    """The stamps (s) of the grip frames, 50 Hz from 0."""
    t: F64 = np.arange(round(duration * RATE_HZ), dtype=np.float64) / RATE_HZ
    return t


def _grip_envelope(rng: np.random.Generator, t_grip: F64, duration: float, base: float) -> F64:
    """The light grip while following (``base``, relative to a comfortable grasp) with small
    adjustments, one per 6 s."""
    g = np.full(t_grip.shape, base)
    for _ in range(int(duration / 6)):
        c = float(rng.uniform(0, duration))
        g += base * float(rng.uniform(0.1, 0.5)) * np.exp(-0.5 * ((t_grip - c) / 0.4) ** 2)
    return g


def _add_grip_rise(g: F64, t_grip: F64, onset: float, pct: float, base: float) -> None:
    """Add one reaction's grip rise (Table 3.7 increase ``pct`` over ``base``) from ``onset``
    to ``g``."""
    x = t_grip - onset
    rise = np.clip(x / 0.12, 0.0, 1.0)
    shape = np.where(
        x < 0.12, rise * rise * (3 - 2 * rise), np.exp(-np.maximum(x - 0.3, 0.0) / 0.6)
    )
    g += base * pct / 100.0 * np.where(x < 0, 0.0, shape)


def _segment_direction(path: F64, end: int) -> F64:
    """The unit vector of the path's segment that ends at corner ``end``."""
    seg = path[end] - path[end - 1]
    out: F64 = seg / max(float(np.linalg.norm(seg)), 1e-9)
    return out


def _to_path(point: F64, path: F64) -> F64:
    """D, the vector from ``point`` (2,) to the nearest point of ``path``."""
    q, _ = nearest_on_path(point[None, :], path)
    D: F64 = q - point
    return D


def _cooperate(coop: F64, tangent: F64, dt: float) -> None:
    """The human helps along the path: their push (``coop``, in place) turns toward 3 N along
    ``tangent`` smoothly (0.4 s), never flips at once."""
    coop += (3.0 * tangent - coop) * (dt / 0.4)


def _disturbance_force(d: _Disturbance, tangent: F64) -> F64:
    """The robot's push across the path (experiment 1)."""
    f: F64 = d.side * d.force * np.array([-tangent[1], tangent[0]])
    return f


def _corrective_push(D: F64, t: float, t_push: float) -> F64:
    """The human's corrective push back onto the path, ramped in over 0.15 s from ``t_push``."""
    ramp = min(1.0, (t - t_push) / 0.15)
    f: F64 = ramp * np.clip(250.0 * D, -30.0, 30.0)
    return f


def _admit(point: F64, v: F64, force: F64, p: JexoParams) -> tuple[F64, F64]:
    """One control step of the admittance M a + B v = F: the point and velocity after it."""
    a = (force - p.damping * v) / p.mass
    v = v + a * p.dt
    return point + v * p.dt, v


# -- open loop: a whole session at once -------------------------------------------------------


class Session(NamedTuple):
    """One simulated session: load-cell stream (100 Hz), grip stream (50 Hz), truth."""

    t: F64  # (n,) s
    f_h: F64  # (n, 3) N, human force on the handlebar (load cell)
    f_r: F64  # (n, 3) N, guidance force
    point: F64  # (n, 2) m, blasting point on the wall
    path: NDArray[np.int64]  # (n,) current path 0 (A) or 1 (B)
    t_grip: F64  # (m,) s
    f_g: F64  # (m,) tared TMMAS sum
    frames: NDArray[np.uint8]  # (m, 10, 16)
    events: tuple[TrueEvent, ...]


def simulate(
    seed: int,
    duration: float = 60.0,
    kind: str = "mixed",
    params: JexoParams | None = None,
    sensor: Sensor | None = None,
    hand: Hand | None = None,
) -> Session:
    """A seeded session; ``kind`` is "unexpected" (exp 1), "switching" (exp 2) or "mixed"."""
    if kind not in ("unexpected", "switching", "mixed"):
        raise ValueError(f"kind={kind!r}: expected 'unexpected', 'switching' or 'mixed'")
    params = params or JexoParams()
    rng = np.random.default_rng([seed, 0x7E0])
    sensor = sensor or Sensor(seed)
    hand = hand or Hand.random(rng)
    paths = (PATH_A, PATH_B) if kind != "unexpected" else (PATH_A,)
    dt = params.dt
    n = round(duration / dt)
    t: F64 = np.arange(n, dtype=np.float64) * dt

    # Event schedule: one every 5-9 s after a 3 s start.
    starts: list[float] = []
    s = 3.0 + float(rng.uniform(0, 2))
    while s < duration - 3.0:
        starts.append(s)
        s += float(rng.uniform(5.0, 9.0))
    kinds = []
    for _ in starts:
        if kind == "unexpected":
            kinds.append(EventKind.UNEXPECTED)
        elif kind == "switching":
            kinds.append(EventKind.HUMAN)
        else:
            kinds.append(EventKind.UNEXPECTED if rng.random() < 0.5 else EventKind.HUMAN)

    events: list[TrueEvent] = []
    grip_onsets: list[tuple[float, float]] = []  # (onset, peak increase pct)
    dist: list[_Disturbance] = []  # exp 1
    switches: list[float] = []  # exp 2
    for ts, k in zip(starts, kinds, strict=True):
        if k is EventKind.UNEXPECTED:
            d = _draw_disturbance(rng, params, ts)
            dist.append(d)
            pct, tg, tf = d.pct, ts + d.reflex, ts + d.push
        else:
            pct, follow = _draw_path_change(rng, params)
            switches.append(ts)
            tg, tf = ts + follow, ts
        grip_onsets.append((tg, pct))
        events.append(TrueEvent(ts, k, pct, tg, tf))

    wander = _everyday_force(rng, n, dt, duration)
    p = np.array([0.05, 0.0])
    v = np.zeros(2)
    cur = 0
    f_h = np.zeros((n, 3))
    f_r = np.zeros((n, 3))
    point = np.zeros((n, 2))
    path_idx = np.zeros(n, dtype=np.int64)
    coop = np.zeros(2)
    switch_i = 0
    switching = False
    push_mag = 0.0
    push_from_s = 0.0
    for i in range(n):
        ti = t[i]
        path = paths[cur]
        standoff = params.standoff + float(rng.normal(0, 0.002))
        fr, D, nxt = guidance_with_corner(p, path, params, standoff)
        # The human pushes along the segment the guidance heads along (to its next corner).
        tangent = _segment_direction(path, nxt)
        _cooperate(coop, tangent, dt)
        fh = coop + wander[i]
        fd = np.zeros(2)
        for d in dist:
            if d.start <= ti < d.start + d.duration:  # exp 1: the robot pushes across the path
                fd = _disturbance_force(d, tangent)
            push = d.start + d.push  # the corrective push, after the voluntary delay
            if push <= ti < d.start + d.duration + 1.2:
                fh = fh + _corrective_push(D, ti, push)
        # Exp 2: the push toward the other path.
        if switch_i < len(switches) and ti >= switches[switch_i] and not switching:
            switching = True
            push_from_s = ti
            push_mag = float(rng.uniform(15.0, 25.0))
        if switching:
            to = _to_path(p, paths[1 - cur])
            dist_other = float(np.linalg.norm(to))
            ramp = min(1.0, (ti - push_from_s) / 0.25)
            fh = fh + ramp * push_mag * to / max(dist_other, 1e-9)
            if dist_other < float(np.linalg.norm(D)):
                cur = 1 - cur  # the robot accepts the new path
            if dist_other < 0.02 or ti - push_from_s > 3.0:
                switching = False
                switch_i += 1
        p, v = _admit(p, v, fh + fr[:2] + fd, params)
        f_h[i, :2] = fh
        f_h[i, 2] = float(rng.normal(0, 0.3))
        f_r[i] = fr
        point[i] = p
        path_idx[i] = cur

    # Grip: light base with small adjustments, plus one tightening per event; TMMAS frames.
    t_grip = _grip_times(duration)
    g = _grip_envelope(rng, t_grip, duration, params.grip_base)
    for onset, pct in grip_onsets:
        _add_grip_rise(g, t_grip, onset, pct, params.grip_base)
    grasp = Grasp.random(rng, float(rng.uniform(0, 17)))
    frames = sensor.frames(hand, grasp, g, rng)
    f_g = frames.reshape(len(frames), -1).sum(axis=1).astype(float) - float(sensor.bias.sum())
    return Session(t, f_h, f_r, point, path_idx, t_grip, f_g, frames, tuple(events))


# -- closed loop: stepped with the command that reached the exoskeleton -----------------------

#: Scenario name -> event kinds it draws (empty: guided path following with no events).
SCENARIOS: dict[str, tuple[EventKind, ...]] = {
    "guided": (),
    "disturbance": (EventKind.UNEXPECTED,),  # thesis experiment 1
    "path_change": (EventKind.HUMAN,),  # thesis experiment 2 (the human starts the change)
    "mixed": (EventKind.UNEXPECTED, EventKind.HUMAN),
}

#: A scheduled disturbance that finds the exoskeleton transparent this long (s) is dropped.
DISTURBANCE_WAIT_S = 4.0

#: Unloaded frames averaged for the tare (1 s at 50 Hz).
TARE_FRAMES = 50


class JexoStep(NamedTuple):
    """What the exoskeleton's driver reports after one control step."""

    t: float  # s, end of the step
    f_h: F64  # (3,) N, handlebar load cell (the human)
    f_r: F64  # (3,) N, guidance force actually applied (0 when transparent)
    f_dist: F64  # (2,) N, injected disturbance actually applied (0 when transparent)
    point: F64  # (2,) m, laser point on the wall
    velocity: F64  # (2,) m/s
    standoff: float  # m
    joints: F64  # (3,) rad, JOINT_NAMES
    joint_velocity: F64  # (3,) rad/s
    intended_path: int  # the path the human means to follow (truth)
    opposing_n: float  # N, the push the human adds to overcome the guidance (truth)
    actuated: bool  # a guidance command was applied this step


class JexoSim:
    """One seeded closed-loop session; call :meth:`step` once per ``params.dt``."""

    def __init__(
        self,
        scenario: str,
        seed: int,
        duration: float = 60.0,
        params: JexoParams | None = None,
        sensor: Sensor | None = None,
    ) -> None:
        if scenario not in SCENARIOS:
            raise ValueError(f"scenario {scenario!r}: expected one of {sorted(SCENARIOS)}")
        if not duration > 6.0:
            raise ValueError(f"duration = {duration} s, expected > 6 s")
        self.scenario = scenario
        self.seed = seed
        self.duration = float(duration)
        self.params = p = params or preset("thesis")
        self.rng = rng = np.random.default_rng([seed, 0x7E1])
        self.sensor = sensor or Sensor(seed)
        self.paths: tuple[F64, ...] = PATHS if scenario in ("path_change", "mixed") else PATHS[:1]
        self.events, self._dist, self._switches, onsets = self._schedule(rng)
        #: scheduled disturbances not yet started / whether each one started
        self._dist_started = [False] * len(self._dist)
        self.n_steps = round(duration / p.dt)
        self._wander = _everyday_force(rng, self.n_steps, p.dt, self.duration)
        self.t_grip, self.frames = self._grip(rng, onsets)
        #: The tare a grip publisher takes on the bare bar before the session: the mean sum
        #: of ``TARE_FRAMES`` unloaded frames (bias plus noise).
        bare = self.sensor.unloaded(TARE_FRAMES, np.random.default_rng([seed, 0x7A7]))
        self.tare = float(bare.reshape(TARE_FRAMES, -1).sum(axis=1).mean())
        # State.
        self.i = 0
        self.p = np.array([0.05, 0.0])
        self.v = np.zeros(2)
        self.q = joint_positions(self.p, p.standoff)
        self.cur = 0
        self._coop = np.zeros(2)
        self._switch_i = 0
        self._switching = False
        self._push_from = 0.0
        self._push_mag = 0.0
        self._target = 0
        self._extra = 0.0  # the human's added push against the guidance (first-order)
        self.standoff = p.standoff

    # -- schedule and grip ---------------------------------------------------------------------
    def _schedule(
        self, rng: np.random.Generator
    ) -> tuple[tuple[TrueEvent, ...], list[_Disturbance], list[float], list[tuple[float, float]]]:
        p = self.params
        kinds_allowed = SCENARIOS[self.scenario]
        events: list[TrueEvent] = []
        dist: list[_Disturbance] = []
        switches: list[float] = []
        onsets: list[tuple[float, float]] = []
        if not kinds_allowed:
            return (), dist, switches, onsets
        s = 3.0 + float(rng.uniform(0, 2))
        while s < self.duration - 4.0:
            k = (
                kinds_allowed[0]
                if len(kinds_allowed) == 1
                else kinds_allowed[int(rng.random() < 0.5)]
            )
            if k is EventKind.UNEXPECTED:
                # Scheduled; it starts at the first actuated step from ``s`` (see step()).
                dist.append(_draw_disturbance(rng, p, s))
            else:
                pct, follow = _draw_path_change(rng, p)
                switches.append(s)
                tg = s + follow
                onsets.append((tg, pct))
                events.append(TrueEvent(s, k, pct, tg, s))
            s += float(rng.uniform(5.0, 9.0))
        return tuple(events), dist, switches, onsets

    def _grip(
        self, rng: np.random.Generator, onsets: list[tuple[float, float]]
    ) -> tuple[F64, NDArray[np.uint8]]:
        base = self.params.grip_base
        t_grip = _grip_times(self.duration)
        g = _grip_envelope(rng, t_grip, self.duration, base)
        for onset, pct in onsets:
            _add_grip_rise(g, t_grip, onset, pct, base)
        self._hand = Hand.random(rng)
        self._grasp = Grasp.random(rng, float(rng.uniform(0, 17)))
        self._g = g
        return t_grip, self.sensor.frames(self._hand, self._grasp, g, rng)

    def _start_disturbance(self, k: int, ti: float) -> None:
        """Disturbance ``k`` starts now (``ti``): fix its times, render its grip reflex into
        the frames still to come (a seeded re-render of the following 3 s), record the truth."""
        d = self._dist[k]
        tg = ti + d.reflex
        self._dist[k] = d._replace(start=ti)
        g = self._g
        _add_grip_rise(g, self.t_grip, tg, d.pct, self.params.grip_base)
        k0 = int(np.searchsorted(self.t_grip, ti, side="left"))
        k1 = min(len(g), k0 + round(3.0 * RATE_HZ))
        rng = np.random.default_rng([self.seed, 0xD15, k])
        self.frames[k0:k1] = self.sensor.frames(self._hand, self._grasp, g[k0:k1], rng)
        ev = TrueEvent(ti, EventKind.UNEXPECTED, d.pct, tg, ti + d.push)
        self.events = tuple(sorted((*self.events, ev), key=lambda e: e.t))

    def grip_due(self, t: float) -> range:
        """Indices of the grip frames stamped in (t - dt, t] (the driver's 50 Hz stream)."""
        dt = self.params.dt
        lo = int(np.searchsorted(self.t_grip, t - dt + 1e-9, side="left"))
        hi = int(np.searchsorted(self.t_grip, t + 1e-9, side="right"))
        return range(lo, hi)

    def f_g(self, k: int) -> float:
        """The tared TMMAS sum of grip frame ``k``."""
        return float(self.frames[k].astype(np.int64).sum()) - self.tare

    @property
    def done(self) -> bool:
        """True once the session's duration is simulated."""
        return self.i >= self.n_steps

    # -- one control step ----------------------------------------------------------------------
    def step(self, command: F64 | None) -> JexoStep:
        """Advance one ``dt`` with the forwarded guidance ``command`` (3,) N, or ``None`` (a
        stop: transparent, no guidance and no disturbance)."""
        if self.done:
            raise ValueError(f"session over after {self.n_steps} steps")
        p = self.params
        dt = p.dt
        ti = self.i * dt
        actuated = command is not None
        fr = np.zeros(3) if command is None else np.asarray(command, dtype=float).reshape(3)
        if not np.all(np.isfinite(fr)):
            raise ValueError(f"guidance command {fr} is not finite")
        path = self.paths[self.cur]
        near, nxt = nearest_on_path(self.p[None, :], path)
        D = near - self.p
        # The human helps along their path, turning at its corners (:meth:`_tangent`).
        tangent = self._tangent(path, near, nxt)
        _cooperate(self._coop, tangent, dt)
        # ... and keeps to it themselves, gently (what they do when the guidance yields).
        keep = np.clip(_KEEP_N_PER_M * D, -_KEEP_MAX_N, _KEEP_MAX_N)
        fh = self._coop + keep + self._wander[self.i]
        fd = np.zeros(2)
        for k, d in enumerate(self._dist):
            if not self._dist_started[k]:
                # The exoskeleton can misbehave only while it actuates: a scheduled disturbance
                # starts at the first actuated step from its time, or is dropped after
                # DISTURBANCE_WAIT_S (never injected, never in the truth).
                if actuated and d.start <= ti < d.start + DISTURBANCE_WAIT_S:
                    self._dist_started[k] = True
                    self._start_disturbance(k, ti)
                    d = self._dist[k]
                else:
                    continue
            end = d.start + d.duration
            if d.start <= ti < end and actuated:
                fd = _disturbance_force(d, tangent)
            push = d.start + d.push
            if push <= ti < end + 1.2:
                fh = fh + _corrective_push(D, ti, push)
        opposing = 0.0
        sw = self._switches
        if self._switch_i < len(sw) and ti >= sw[self._switch_i] and not self._switching:
            self._switching = True
            self._push_from = ti
            self._push_mag = float(self.rng.uniform(15.0, 25.0))
            self._extra = 0.0
            self._target = 1 - self.cur
        if self._switching:
            to = _to_path(self.p, self.paths[self._target])
            dist_other = float(np.linalg.norm(to))
            u = to / max(dist_other, 1e-9)
            against = max(0.0, -float(fr[:2] @ u))  # the guidance resisting the change
            self._extra += (against - self._extra) * (dt / 0.2)
            opposing = self._extra
            ramp = min(1.0, (ti - self._push_from) / 0.25)
            fh = fh + (ramp * self._push_mag + self._extra) * u
            if dist_other < float(np.linalg.norm(D)):
                self.cur = self._target  # the human now follows the other loop
            if dist_other < 0.02 or ti - self._push_from > 4.0:
                self._switching = False
                self._switch_i += 1
        self.p, self.v = _admit(self.p, self.v, fh + fr[:2] + fd, p)
        self.standoff = p.standoff + float(self.rng.normal(0, 0.002))
        q = joint_positions(self.p, self.standoff)
        qd = (q - self.q) / dt
        self.q = q
        self.i += 1
        return JexoStep(
            t=self.i * dt,
            f_h=np.array([fh[0], fh[1], float(self.rng.normal(0, 0.3))]),
            f_r=fr,
            f_dist=fd,
            point=self.p.copy(),
            velocity=self.v.copy(),
            standoff=self.standoff,
            joints=q,
            joint_velocity=qd,
            intended_path=self.cur,
            opposing_n=opposing,
            actuated=actuated,
        )

    @staticmethod
    def _tangent(path: F64, near: F64, nxt: int) -> F64:
        """The direction the human pushes along: the segment the point is on (``near`` its
        nearest point, ``nxt`` the corner after it); within 3 cm of its end corner (or past
        it), the next segment's: the human turns the corner."""
        if float(np.linalg.norm(path[nxt] - near)) < 0.03:
            nxt = (nxt + 1) % len(path)
        return _segment_direction(path, nxt)
