"""The Jexo path-following cell of thesis 3.3, simulated: admittance control, guidance force,
disturbances, path switching, and a human whose grip and push follow the thesis's timings.

The blasting point moves on the wall under M a + B v = F_H + F_R + F_dist. The guidance force
(3.2)-(3.4) is F_Rx = K_N D_x + K_T L_x, F_Ry = K_N D_y + K_T L_y, F_Rz = K_P D_z, with D the
vector to the current path, L the unit vector to the next corner and K_T = 5 N, so |F_R| = 5 N
on the path. Experiment 1: random perpendicular disturbances (unexpected robot behaviour); the
grip tightens reflexively ~130 ms later and the corrective push follows ~200 ms after that.
Experiment 2: the human switches paths; the push comes first and the grip follows ~300 ms later.
F_G is the tared sum of TMMAS frames rendered by the sensor model at 50 Hz.

**These timings and increases are injected, not measured.** The human model is given them
(:data:`PRESETS`, ``"thesis"``: the thesis's ~200 / ~300 ms and Table 3.7's increases), and every
:class:`TrueEvent` records the onsets and increase it was given, so a detector's output can be
scored against them ("injected -> recovered"), never presented as a finding about people.
"""

from __future__ import annotations

import math
from enum import StrEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import RATE_HZ, Grasp, Hand, Sensor

__all__ = [
    "PRESETS",
    "ClosedPath",
    "EventKind",
    "JexoParams",
    "Session",
    "TrueEvent",
    "guidance_force",
    "preset",
    "simulate",
]

F64 = NDArray[np.float64]

#: Exp 1 loop (m, wall frame, y up), followed clockwise; exp 2 adds a second loop below it.
PATH_A = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, -0.3], [0.0, -0.3]])
PATH_B = PATH_A + np.array([0.0, -0.42])


class EventKind(StrEnum):
    """What caused a large grip increase."""

    UNEXPECTED = "unexpected"  # robot misbehaved: grip leads the handlebar force
    HUMAN = "human_initiated"  # the human changed the task: handlebar force leads the grip


class JexoParams(NamedTuple):
    """Admittance and guidance constants, and the human model's timings (s) and sizes."""

    mass: float = 4.0  # kg
    damping: float = 40.0  # N s / m
    k_n: float = 120.0  # N / m, pull back onto the path
    k_t: float = 5.0  # N, along the path: |F_R| = 5 N on it
    k_p: float = 50.0  # N / m, stand-off from the wall
    standoff: float = 0.5  # m
    dt: float = 0.01  # s, control and load-cell rate 100 Hz
    grip_base: float = 0.15  # light grip while following, relative to a comfortable grasp
    reflex_s: tuple[float, float] = (0.13, 0.02)  # disturbance -> grip (mean, sd)
    voluntary_s: tuple[float, float] = (0.35, 0.03)  # disturbance -> corrective push
    follow_s: tuple[float, float] = (0.30, 0.04)  # push -> grip when switching paths
    unexpected_pct: tuple[float, float, float, float] = (737.63, 399.56, 294.10, 1411.31)
    human_pct: tuple[float, float, float, float] = (443.02, 335.77, 126.80, 1119.24)
    disturbance_n: tuple[float, float] = (25.0, 40.0)  # N, uniform range
    disturbance_s: tuple[float, float] = (0.25, 0.5)


#: Named sets of injected human timings and grip increases. ``thesis``: reflex 130 ms after the
#: disturbance and the corrective push 350 ms after it (grip leads F_H by ~220 ms, thesis ~200);
#: the grip follows a path-switching push by 300 ms (thesis ~300); increases drawn from Table 3.7's
#: mean, sd, min and max.
PRESETS: dict[str, JexoParams] = {"thesis": JexoParams()}


def preset(name: str) -> JexoParams:
    """The named injected parameters; ValueError lists the names."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"preset {name!r}: known presets {sorted(PRESETS)}") from None


class TrueEvent(NamedTuple):
    """A ground-truth event: when it started (disturbance or push), its kind, its size, and the
    onsets the simulator injected (NaN when not known)."""

    t: float
    kind: EventKind
    increase_pct: float  # injected peak grip increase over the light base grip, %
    t_grip: float = float("nan")  # injected grip onset (s)
    t_force: float = float("nan")  # injected onset of the human's push on the handlebar (s)

    @property
    def lead_s(self) -> float:
        """The injected lead of the grip over F_H: t_force - t_grip (> 0: grip first)."""
        return self.t_force - self.t_grip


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


def _nearest_on_path(p: F64, path: F64) -> tuple[F64, int]:
    """Nearest point on the closed polyline and the index of the corner after it."""
    a = path
    b = np.roll(path, -1, axis=0)
    ab = b - a
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    q = a + s[:, None] * ab
    k = int(np.argmin(np.einsum("ij,ij->i", q - p, q - p)))
    return q[k], (k + 1) % len(path)


class ClosedPath:
    """A closed polyline as plain floats: :func:`_nearest_on_path` and :func:`guidance_force`
    for one point at a time without building arrays (the assist cell asks them for every F_H
    sample), giving the same values bit for bit (the same operations in the same order; a
    test pins it). Not for use by two threads at once (it reuses one scratch vector)."""

    __slots__ = ("_dot", "_segments", "_v", "corners")

    def __init__(self, path: F64) -> None:
        a = np.asarray(path, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2 or not np.isfinite(a).all():
            raise ValueError(f"a closed path needs 2 or more finite (x, y) corners, got {a!r}")
        ab = np.roll(a, -1, axis=0) - a
        aa = np.einsum("ij,ij->i", ab, ab)
        if not (aa > 0).all():
            raise ValueError(f"closed path {a.tolist()} has a segment of length 0")
        #: the corners as (x, y) floats
        self.corners: tuple[tuple[float, float], ...] = tuple(
            (float(x), float(y)) for x, y in a.tolist()
        )
        # |v| as np.linalg.norm computes it, bit for bit: sqrt(v.dot(v)), the dot BLAS's
        # (OpenBLAS fuses it into one multiply-add on some CPUs, so plain float arithmetic
        # can differ in the last bit); a reused vector saves building one per call
        self._v = np.zeros(2)
        self._dot = self._v.dot
        n = len(a)
        self._segments = tuple(
            (ax, ay, abx, aby, abab, (k + 1) % n)
            for k, ((ax, ay), (abx, aby), abab) in enumerate(
                zip(self.corners, ab.tolist(), aa.tolist(), strict=True)
            )
        )

    def nearest(self, x: float, y: float) -> tuple[float, float, int]:
        """The nearest point on the path to (x, y) and the index of the corner after it (the
        first segment's on a tie, as ``np.argmin``; NaN for a NaN point)."""
        best = -1.0
        bx = by = math.nan
        nxt = 0
        for ax, ay, abx, aby, abab, k1 in self._segments:
            s = ((x - ax) * abx + (y - ay) * aby) / abab
            s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
            qx = ax + s * abx
            qy = ay + s * aby
            d = (qx - x) * (qx - x) + (qy - y) * (qy - y)
            if d != d:  # NaN: np.argmin returns the first one
                return qx, qy, k1
            if best < 0.0 or d < best:
                best, bx, by, nxt = d, qx, qy, k1
        return bx, by, nxt

    def distance(self, x: float, y: float) -> float:
        """|D|, the distance from (x, y) to the path (``norm(guidance_force(...)[1])``)."""
        qx, qy, _ = self.nearest(x, y)
        return self._norm(qx - x, qy - y)

    def distances(self, xs: F64, ys: F64) -> list[float]:
        """:meth:`distance` of many points, bit for bit: the nearest points with numpy
        (elementwise, the same operations in the same order, the first nearest segment on a
        tie, a NaN one first), the norms one by one (BLAS's dot)."""
        x = np.asarray(xs, dtype=np.float64)
        y = np.asarray(ys, dtype=np.float64)
        if not len(x):
            return []
        qxs, qys, ds = [], [], []
        for ax, ay, abx, aby, abab, _ in self._segments:
            s = ((x - ax) * abx + (y - ay) * aby) / abab
            s = np.where(s < 0.0, 0.0, np.where(s > 1.0, 1.0, s))
            qx = ax + s * abx
            qy = ay + s * aby
            qxs.append(qx)
            qys.append(qy)
            ds.append((qx - x) * (qx - x) + (qy - y) * (qy - y))
        k = np.argmin(np.stack(ds, axis=1), axis=1)
        rows = np.arange(len(x))
        dx = (np.stack(qxs, axis=1)[rows, k] - x).tolist()
        dy = (np.stack(qys, axis=1)[rows, k] - y).tolist()
        norm = self._norm
        return [norm(a, b) for a, b in zip(dx, dy, strict=True)]

    def _norm(self, x: float, y: float) -> float:
        v = self._v
        v[0] = x
        v[1] = y
        return math.sqrt(self._dot(v))

    def guidance(
        self, x: float, y: float, params: JexoParams, standoff: float | None = None
    ) -> tuple[float, float, float]:
        """F_R by (3.2)-(3.4) at (x, y), as :func:`guidance_force` gives it."""
        qx, qy, nxt = self.nearest(x, y)
        cx, cy = self.corners[nxt]
        lx, ly = cx - x, cy - y
        n = self._norm(lx, ly)
        if n > 1e-9:
            lx, ly = lx / n, ly / n
        else:
            lx = ly = 0.0
        dz = 0.0 if standoff is None else params.standoff - standoff
        return (
            params.k_n * (qx - x) + params.k_t * lx,
            params.k_n * (qy - y) + params.k_t * ly,
            params.k_p * dz,
        )


def guidance_force(
    p: F64, path: F64, params: JexoParams, standoff: float | None = None
) -> tuple[F64, F64]:
    """F_R (3,) by (3.2)-(3.4) at blasting point ``p`` (2,), and D (2,), the vector to the path."""
    fr, D, _ = _guidance(p, path, params, standoff)
    return fr, D


def _guidance(
    p: F64, path: F64, params: JexoParams, standoff: float | None
) -> tuple[F64, F64, int]:
    q, nxt = _nearest_on_path(p[None, :], path)
    D = q - p
    Lv = path[nxt] - p
    n = float(np.linalg.norm(Lv))
    L = Lv / n if n > 1e-9 else np.zeros(2)
    dz = 0.0 if standoff is None else params.standoff - standoff
    f = params.k_n * D + params.k_t * L
    return np.array([f[0], f[1], params.k_p * dz]), D, nxt


def _pct(rng: np.random.Generator, spec: tuple[float, float, float, float]) -> float:
    mean, sd, lo, hi = spec
    return float(np.clip(rng.normal(mean, sd), lo, hi))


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
    # Exp 1 disturbances: (start, end, N, side, corrective push start).
    dist: list[tuple[float, float, float, float, float]] = []
    switches: list[float] = []
    for ts, k in zip(starts, kinds, strict=True):
        if k is EventKind.UNEXPECTED:
            pct = _pct(rng, params.unexpected_pct)
            dur = float(rng.uniform(*params.disturbance_s))
            mag = float(rng.uniform(*params.disturbance_n))
            side = float(rng.choice([-1.0, 1.0]))
            push = ts + max(0.2, float(rng.normal(*params.voluntary_s)))
            dist.append((ts, ts + dur, mag, side, push))
            tg = ts + max(0.05, float(rng.normal(*params.reflex_s)))
            tf = push
        else:
            pct = _pct(rng, params.human_pct)
            switches.append(ts)
            tg = ts + max(0.15, float(rng.normal(*params.follow_s)))
            tf = ts
        grip_onsets.append((tg, pct))
        events.append(TrueEvent(ts, k, pct, tg, tf))

    # Human's everyday force: cooperation along the path, slow wander, small adjustments.
    wander = np.clip(np.cumsum(rng.normal(0, 0.08, (n, 2)), axis=0), -2.0, 2.0)
    for _ in range(int(duration / 10)):  # small pushes that change nothing (no grip change)
        c, w = float(rng.uniform(0, duration)), float(rng.uniform(0.3, 0.7))
        ang = float(rng.uniform(0, 2 * np.pi))
        bump = float(rng.uniform(3.0, 7.0)) * np.exp(-0.5 * ((t - c) / w) ** 2)
        wander += bump[:, None] * np.array([np.cos(ang), np.sin(ang)])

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
        fr, D, nxt = _guidance(p, path, params, standoff)
        # The human helps along the path; their push turns smoothly (0.4 s), never flips at once.
        seg = path[nxt] - path[nxt - 1]
        tangent = seg / max(float(np.linalg.norm(seg)), 1e-9)
        coop += (3.0 * tangent - coop) * (dt / 0.4)
        fh = coop + wander[i]
        fd = np.zeros(2)
        for d0, d1, mag, side, tp in dist:
            if d0 <= ti < d1:  # exp 1: the robot pushes across the path
                fd = side * mag * np.array([-tangent[1], tangent[0]])
            if tp <= ti < d1 + 1.2:  # the human's corrective push, after the voluntary delay
                ramp = min(1.0, (ti - tp) / 0.15)
                fh = fh + ramp * np.clip(250.0 * D, -30.0, 30.0)
        # Exp 2: the push toward the other path.
        if switch_i < len(switches) and ti >= switches[switch_i] and not switching:
            switching = True
            push_from_s = ti
            push_mag = float(rng.uniform(15.0, 25.0))
        if switching:
            other = paths[1 - cur]
            q_other, _ = _nearest_on_path(p[None, :], other)
            to = q_other - p
            dist_other = float(np.linalg.norm(to))
            ramp = min(1.0, (ti - push_from_s) / 0.25)
            fh = fh + ramp * push_mag * to / max(dist_other, 1e-9)
            if dist_other < float(np.linalg.norm(D)):
                cur = 1 - cur  # the robot accepts the new path
            if dist_other < 0.02 or ti - push_from_s > 3.0:
                switching = False
                switch_i += 1
        total = fh + fr[:2] + fd
        a = (total - params.damping * v) / params.mass
        v = v + a * dt
        p = p + v * dt
        f_h[i, :2] = fh
        f_h[i, 2] = float(rng.normal(0, 0.3))
        f_r[i] = fr
        point[i] = p
        path_idx[i] = cur

    # Grip: light base with small adjustments, plus one tightening per event; TMMAS frames.
    t_grip = np.arange(round(duration * RATE_HZ)) / RATE_HZ
    g = np.full(t_grip.shape, params.grip_base)
    for _ in range(int(duration / 6)):
        c = float(rng.uniform(0, duration))
        g += (
            params.grip_base
            * float(rng.uniform(0.1, 0.5))
            * np.exp(-0.5 * ((t_grip - c) / 0.4) ** 2)
        )
    for onset, pct in grip_onsets:
        x = t_grip - onset
        rise = np.clip(x / 0.12, 0.0, 1.0)
        shape = np.where(
            x < 0.12, rise * rise * (3 - 2 * rise), np.exp(-np.maximum(x - 0.3, 0.0) / 0.6)
        )
        g += params.grip_base * pct / 100.0 * np.where(x < 0, 0.0, shape)
    grasp = Grasp.random(rng, float(rng.uniform(0, 17)))
    frames = sensor.frames(hand, grasp, g, rng)
    f_g = frames.reshape(len(frames), -1).sum(axis=1).astype(float) - float(sensor.bias.sum())
    return Session(t, f_h, f_r, point, path_idx, t_grip, f_g, frames, tuple(events))
