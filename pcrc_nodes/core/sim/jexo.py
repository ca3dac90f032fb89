"""A live, closed-loop Jexo simulator (thesis 3.3, an extension beyond the thesis's offline use).

Where :mod:`pcrc_nodes.core.grip.jexo` renders a whole session open loop, :class:`JexoSim` is
stepped one control period at a time and is told each step which guidance command reached the
exoskeleton (what pcrc's mux forwarded), so the loop is closed:

* The blasting (laser) point moves on the wall under M a + B v = F_H + F_act, with
  F_act = F_R + F_dist while the exoskeleton is actuated and F_act = 0 when the forwarded
  command is a stop (``None``): a stop is transparent admittance, and it also cuts an injected
  disturbance (the exoskeleton's own misbehaviour is part of its actuation).
* F_R is the command the guidance computes by SPEC §1.3 eqs (3.2)-(3.4) (:func:`guidance_force`,
  |F_R| = K_T = 5 N on the path); :class:`Guide` is that computation on pcrc's side: it locks the
  path nearest the point when it (re)gains authority and keeps it while it guides.
* The human (the operator's handlebar force F_H) cooperates along the path they intend, corrects
  disturbances after the voluntary delay, and starts path changes by pushing toward the other
  loop; while the guidance resists, the push grows by the force the guidance opposes with
  (the human has to overcome it). That added push is the *opposing force* reported per step.
* F_G (the grip) is rendered by the TMMAS sensor model
  (:class:`pcrc_nodes.core.grip.sensor.Sensor`) at 50 Hz: in advance for the human's own
  changes (their follow-up grip does not depend on what pcrc does), and when a disturbance
  starts for its reflex. The exoskeleton can misbehave only while it actuates: a scheduled
  disturbance starts at the first actuated step from its time (or is dropped after
  :data:`DISTURBANCE_WAIT_S`), so :attr:`JexoSim.events` holds the disturbances actually
  injected, filled in as the session runs.

**Every timing and size of the human is injected** (:class:`InjectedParams`, the ``thesis``
preset of :data:`pcrc_nodes.core.grip.jexo.PRESETS`): reflex latency ``reflex_s``
(disturbance -> grip), corrective-push latency ``voluntary_s`` (disturbance -> push), follow
latency ``follow_s`` (push -> grip on a path change), and the grip increases of Table 3.7.
Each :class:`~pcrc_nodes.core.grip.jexo.TrueEvent` records what was injected, so a detector
is scored "injected -> recovered", never presented as a finding about people.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.jexo import (
    PATH_A,
    PATH_B,
    ClosedPath,
    EventKind,
    JexoParams,
    TrueEvent,
    guidance_force,
    preset,
)
from pcrc_nodes.core.grip.sensor import RATE_HZ, Grasp, Hand, Sensor

__all__ = [
    "DISTURBANCE_WAIT_S",
    "JOINT_NAMES",
    "PATHS",
    "SCENARIOS",
    "TARE_FRAMES",
    "Guide",
    "JexoSim",
    "JexoStep",
    "joint_positions",
]

F64 = NDArray[np.float64]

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

#: The two loops of experiment 2 (experiment 1 uses loop A only).
PATHS: tuple[F64, F64] = (PATH_A, PATH_B)

#: The Jexo joints of this simplified pointing model: the laser is carried by the forearm and
#: aims at the wall ``standoff`` away; pan and tilt turn it, the elbow sets the stand-off.
JOINT_NAMES = ("jexo_shoulder_pan", "jexo_shoulder_tilt", "jexo_elbow")
#: Where the shoulder faces on the wall (m): the middle of both loops.
AIM0 = np.array([0.5, -0.36])
UPPER_ARM = 0.30  # m
#: The human's own path keeping (injected): a weak spring toward their path, capped.
_KEEP_N_PER_M = 20.0
_KEEP_MAX_N = 3.0
FOREARM = 0.30  # m


def joint_positions(point: F64, standoff: float) -> F64:
    """Joint angles (rad) of the pointing model aiming the laser at ``point`` (2,)."""
    d = np.asarray(point, dtype=float) - AIM0
    pan = math.atan2(float(d[0]), standoff)
    tilt = math.atan2(float(d[1]), math.hypot(standoff, float(d[0])))
    reach = float(np.clip(standoff, 0.05, UPPER_ARM + FOREARM - 1e-6))
    c = (reach**2 - UPPER_ARM**2 - FOREARM**2) / (2 * UPPER_ARM * FOREARM)
    elbow = math.acos(float(np.clip(c, -1.0, 1.0)))
    return np.array([pan, tilt, elbow])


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


class Guide:
    """pcrc's guidance law (eqs 3.2-3.4) on the path it has locked.

    ``command(point, standoff, active)``: while ``active`` (the cell lets the robot guide) F_R
    toward the locked path; on each inactive -> active edge the path nearest the point is
    locked (guidance resumes on the path the human chose). Inactive: ``None``.
    """

    def __init__(
        self, params: JexoParams, paths: tuple[F64, ...] = PATHS, relock: bool = True
    ) -> None:
        self.params = params
        self.paths = paths
        #: the paths as plain floats (the same values as ``guidance_force``, cheaper per point)
        self.lines = tuple(ClosedPath(p) for p in paths)
        self.path = 0
        #: lock the nearest path on each inactive -> active edge (False: only by :meth:`lock`)
        self.relock = relock
        self._active = False

    def distances(self, point: F64) -> list[float]:
        """|D| from ``point`` to each path."""
        x, y = float(point[0]), float(point[1])
        return [line.distance(x, y) for line in self.lines]

    def nearest(self, point: F64, distances: list[float] | None = None) -> int:
        """Index of the path nearest ``point`` (``distances``: its :meth:`distances`, if
        known)."""
        return int(np.argmin(self.distances(point) if distances is None else distances))

    def lock(self, point: F64, distances: list[float] | None = None) -> None:
        """Lock the path nearest ``point`` (the cell resumes after a yield)."""
        self.path = self.nearest(point, distances)

    def command(self, point: F64, standoff: float, active: bool) -> F64 | None:
        """The F_R command (3,) N, or None when the guidance yields."""
        if not active:
            self._active = False
            return None
        if not self._active and self.relock:
            self.path = self.nearest(point)
        self._active = True
        x, y = float(point[0]), float(point[1])
        return np.array(self.lines[self.path].guidance(x, y, self.params, standoff))


class _Disturbance(NamedTuple):
    start: float  # s: scheduled, then the actual start (the first actuated step from it)
    duration: float  # s
    force: float  # N
    side: float
    push: float  # s after the start, the human's corrective push begins
    reflex: float  # s after the start, the grip reflex begins
    pct: float  # % grip increase (Table 3.7)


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
        # Everyday force of the human: slow wander and small pushes that change nothing.
        wander = np.clip(np.cumsum(rng.normal(0, 0.08, (self.n_steps, 2)), axis=0), -2.0, 2.0)
        t = np.arange(self.n_steps) * p.dt
        for _ in range(int(duration / 10)):
            c, w = float(rng.uniform(0, duration)), float(rng.uniform(0.3, 0.7))
            ang = float(rng.uniform(0, 2 * np.pi))
            bump = float(rng.uniform(3.0, 7.0)) * np.exp(-0.5 * ((t - c) / w) ** 2)
            wander += bump[:, None] * np.array([np.cos(ang), np.sin(ang)])
        self._wander = wander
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
                mean, sd, lo, hi = p.unexpected_pct
                pct = float(np.clip(rng.normal(mean, sd), lo, hi))
                dur = float(rng.uniform(*p.disturbance_s))
                mag = float(rng.uniform(*p.disturbance_n))
                side = float(rng.choice([-1.0, 1.0]))
                push = max(0.2, float(rng.normal(*p.voluntary_s)))
                reflex = max(0.05, float(rng.normal(*p.reflex_s)))
                # Scheduled; it starts at the first actuated step from ``s`` (see step()).
                dist.append(_Disturbance(s, dur, mag, side, push, reflex, pct))
            else:
                mean, sd, lo, hi = p.human_pct
                pct = float(np.clip(rng.normal(mean, sd), lo, hi))
                switches.append(s)
                tg = s + max(0.15, float(rng.normal(*p.follow_s)))
                onsets.append((tg, pct))
                events.append(TrueEvent(s, k, pct, tg, s))
            s += float(rng.uniform(5.0, 9.0))
        return tuple(events), dist, switches, onsets

    def _bump(self, g: F64, onset: float, pct: float) -> None:
        """Add one reaction's grip rise (Table 3.7 increase ``pct``) from ``onset`` to ``g``."""
        x = self.t_grip - onset
        rise = np.clip(x / 0.12, 0.0, 1.0)
        shape = np.where(
            x < 0.12, rise * rise * (3 - 2 * rise), np.exp(-np.maximum(x - 0.3, 0.0) / 0.6)
        )
        g += self.params.grip_base * pct / 100.0 * np.where(x < 0, 0.0, shape)

    def _grip(
        self, rng: np.random.Generator, onsets: list[tuple[float, float]]
    ) -> tuple[F64, NDArray[np.uint8]]:
        p = self.params
        t_grip: F64 = np.arange(round(self.duration * RATE_HZ), dtype=np.float64) / RATE_HZ
        self.t_grip = t_grip
        g = np.full(t_grip.shape, p.grip_base)
        for _ in range(int(self.duration / 6)):
            c = float(rng.uniform(0, self.duration))
            g += (
                p.grip_base
                * float(rng.uniform(0.1, 0.5))
                * np.exp(-0.5 * ((t_grip - c) / 0.4) ** 2)
            )
        for onset, pct in onsets:
            self._bump(g, onset, pct)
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
        self._bump(g, tg, d.pct)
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
        _, D = guidance_force(self.p, path, p)
        # The human helps along their path; the push turns smoothly (0.4 s).
        tangent = self._tangent(path)
        self._coop += (3.0 * tangent - self._coop) * (dt / 0.4)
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
                fd = d.side * d.force * np.array([-tangent[1], tangent[0]])
            push = d.start + d.push
            if push <= ti < end + 1.2:
                ramp = min(1.0, (ti - push) / 0.15)
                fh = fh + ramp * np.clip(250.0 * D, -30.0, 30.0)
        opposing = 0.0
        sw = self._switches
        if self._switch_i < len(sw) and ti >= sw[self._switch_i] and not self._switching:
            self._switching = True
            self._push_from = ti
            self._push_mag = float(self.rng.uniform(15.0, 25.0))
            self._extra = 0.0
            self._target = 1 - self.cur
        if self._switching:
            other = self.paths[self._target]
            _, to = guidance_force(self.p, other, p)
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
        total = fh + fr[:2] + fd
        a = (total - p.damping * self.v) / p.mass
        self.v = self.v + a * dt
        self.p = self.p + self.v * dt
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

    def _tangent(self, path: F64) -> F64:
        # Direction of the segment the point is on; within 3 cm of its end corner (or past
        # it), the next segment's: the human turns the corner.
        a = path
        b = np.roll(path, -1, axis=0)
        ab = b - a
        s = np.clip(np.einsum("ij,ij->i", self.p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        q = a + s[:, None] * ab
        k = int(np.argmin(np.einsum("ij,ij->i", q - self.p, q - self.p)))
        if float(np.linalg.norm(b[k] - q[k])) < 0.03:
            k = (k + 1) % len(path)
        seg = ab[k]
        out: F64 = seg / max(float(np.linalg.norm(seg)), 1e-9)
        return out
