"""Smart Hoist cell: a patient lifter pushed by a carer from one room to the other.

World frame ``map`` (m): room A is x 0-4, y 0-4 and room B x 4.2-8.2, y 0-4, side by side
behind a solid 0.2 m wall; a 1.6 m corridor runs along both (y 4.2-5.8). Each room opens onto
the corridor through a 1.1 m doorway in its 0.2 m top wall (A at x 2.4-3.5, B at x 5.0-6.1).
The carer's route leaves the bed in room A, goes out through door A, along the corridor and in
through door B to the chair, slowing down for each turn. The hoist is a 0.7 m wide base (legs
0.35 m either side of its centre, footprint radius 0.4 m) that follows the carer's push: a
delayed, damped second-order response to the intended route, with hand noise. Touching a wall
triggers the impact sensor and stops the hoist; the carer pauses, backs off and carries on.

Streams:

- ``odom`` 50 Hz: ``x``, ``y`` (m), ``yaw`` (rad), ``vx``, ``vy`` (m/s, body frame as in
  ``nav_msgs/Odometry``), ``wz`` (rad/s). No acceleration: the driver does not publish one,
  the extractor differentiates the speed.
- ``range_left``, ``range_right`` 20 Hz: ``range`` (m), sideways from each leg to the first
  wall, capped at 3 m;
- ``impact`` 20 Hz: ``impact`` (0/1, the bumper switch);
- ``handle_wrench`` 50 Hz: ``force`` (N x 3, N) and ``torque`` (N x 3, N m) in the body frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from pcrc_nodes.core.sim.common import FloatArray, Scenario, Track, ou_noise, rate_times, tick_times

__all__ = ["DOORS", "ROUTE", "SCENARIOS", "WALLS", "hoist_signals", "simulate"]

SCENARIOS = ("normal", "hurried", "collision")

#: Wall segments ((x0, y0), (x1, y1)): outer walls, the wall between the rooms, the rooms'
#: top walls with their doorways (and the doorways' jambs).
WALLS = np.array(
    [
        [[0.0, 0.0], [8.2, 0.0]],
        [[8.2, 0.0], [8.2, 5.8]],
        [[8.2, 5.8], [0.0, 5.8]],
        [[0.0, 5.8], [0.0, 0.0]],
        [[4.0, 0.0], [4.0, 4.0]],
        [[4.2, 0.0], [4.2, 4.0]],
        [[0.0, 4.0], [2.4, 4.0]],
        [[0.0, 4.2], [2.4, 4.2]],
        [[2.4, 4.0], [2.4, 4.2]],
        [[3.5, 4.0], [5.0, 4.0]],
        [[3.5, 4.2], [5.0, 4.2]],
        [[3.5, 4.0], [3.5, 4.2]],
        [[5.0, 4.0], [5.0, 4.2]],
        [[6.1, 4.0], [8.2, 4.0]],
        [[6.1, 4.2], [8.2, 4.2]],
        [[6.1, 4.0], [6.1, 4.2]],
    ]
)
#: Centres of the two doorways.
DOORS = np.array([[2.95, 4.1], [5.55, 4.1]])
#: The carer's route: bed in room A, out through door A, the corridor, in through door B, chair.
ROUTE = np.array([[1.2, 1.2], [2.95, 2.5], [2.95, 5.0], [5.55, 5.0], [5.55, 2.5], [6.9, 1.3]])

_RATE = 200.0
_LEG = 0.35
_RADIUS = 0.4
_MAX_RANGE = 3.0
_MASS = 4.0  # effective mass felt at the handle, kg
_DRAG = 5.0  # N s/m


def _ray(origin: FloatArray, direction: FloatArray) -> float:
    """Distance along a ray to the first wall (capped at the sensor's range)."""
    best = _MAX_RANGE
    for (ax, ay), (bx, by) in WALLS:
        ex, ey = bx - ax, by - ay
        den = direction[0] * ey - direction[1] * ex
        if abs(den) < 1e-12:
            continue
        wx, wy = ax - origin[0], ay - origin[1]
        t = (wx * ey - wy * ex) / den
        u = (wx * direction[1] - wy * direction[0]) / den
        if t >= 0 and 0 <= u <= 1:
            best = min(best, t)
    return best


def _clearance(p: FloatArray) -> tuple[float, FloatArray]:
    """Distance from the footprint's edge to the nearest wall, and the push-out direction."""
    a, b = WALLS[:, 0], WALLS[:, 1]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    q = a + t[:, None] * d
    dist = np.linalg.norm(p - q, axis=1)
    i = int(np.argmin(dist))
    return float(dist[i]) - _RADIUS, (p - q[i]) / max(float(dist[i]), 1e-9)


def _route_reference(cruise: float, turn: float, ease: float) -> tuple[FloatArray, FloatArray]:
    """Times and points of the route walked at ``cruise`` m/s, slowing to ``turn`` m/s at
    each bend (the carer eases off over the last and first ``ease`` m of a straight)."""
    seg = np.linalg.norm(np.diff(ROUTE, axis=0), axis=1)
    bends = np.cumsum(seg)[:-1]
    s = np.linspace(0.0, float(seg.sum()), int(seg.sum() / 0.01) + 1)
    to_bend = np.min(np.abs(s[:, None] - bends[None, :]), axis=1)
    to_end = np.minimum(s, s[-1] - s)
    v = np.minimum(cruise, turn + (cruise - turn) * np.minimum(to_bend, to_end) / ease)
    v = np.maximum(v, 0.15)
    t = np.concatenate([[0.0], np.cumsum(np.diff(s) / (0.5 * (v[1:] + v[:-1])))])
    pts = np.column_stack(
        [np.interp(s, np.concatenate([[0.0], np.cumsum(seg)]), ROUTE[:, k]) for k in range(2)]
    )
    return t, pts


def simulate(name: str = "normal", seed: int = 0) -> Scenario:
    """Simulate Smart Hoist scenario ``name`` (one of :data:`SCENARIOS`), seeded."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown hoist scenario {name!r}; expected one of {SCENARIOS}")
    rng = np.random.default_rng([seed, 200 + SCENARIOS.index(name)])
    hurried = name == "hurried"
    speed = float(rng.uniform(1.9, 2.2)) if hurried else float(rng.uniform(0.6, 0.75))
    turn, ease = (0.8, 0.5) if hurried else (0.3, 1.2)
    wn, zeta = (3.2, 0.75) if hurried else (2.2, 0.9)
    delay = float(rng.uniform(0.2, 0.4))
    t_ref, pts = _route_reference(speed, turn, ease)
    start = 1.5
    t_ref = t_ref + start
    settle = 4.0 if not hurried else 2.5
    duration = float(t_ref[-1] + settle)
    t = rate_times(duration, _RATE)
    dt = 1.0 / _RATE
    push = ou_noise(rng, len(t), dt, 0.25, 0.5, 2)
    # collision: the carer lines up badly for door B, hits its jamb, pauses and corrects
    offset = np.array([-0.45, 0.0]) if name == "collision" else np.zeros(2)
    x = pts[0].copy()
    v = np.zeros(2)
    clock = 0.0  # the carer's progress along the route (s); frozen while they pause
    pause_until = -1.0
    corrected = False
    contact_until = -1.0
    xs, vs, imp = np.empty((len(t), 2)), np.empty((len(t), 2)), np.zeros(len(t))
    for i, ti in enumerate(t):
        if ti >= pause_until:
            clock += dt
        tr = clock - delay
        ref = np.array([np.interp(tr, t_ref, pts[:, 0]), np.interp(tr, t_ref, pts[:, 1])])
        to_door = float(np.linalg.norm(ref - DOORS[1]))
        if to_door < 1.6 and not corrected:
            ref = ref + offset * min(1.0, 1.6 - to_door)
        acc = wn * wn * (ref - x) - 2.0 * zeta * wn * v + push[i]
        v = v + acc * dt
        x = x + v * dt
        gap, away = _clearance(x)
        if gap < 0.0:
            x = x - gap * away  # the bumper stops it at the wall
            v = np.zeros(2)
            if ti >= contact_until:
                contact_until = ti + 0.3
                pause_until = ti + float(rng.uniform(1.2, 1.8))
                clock -= 1.0  # the carer backs off a little before trying again
                corrected = True
        xs[i], vs[i] = x, v
        imp[i] = 1.0 if ti < contact_until else 0.0

    speed_now = np.linalg.norm(vs, axis=1)
    yaw = np.empty(len(t))
    heading = math.atan2(pts[1, 1] - pts[0, 1], pts[1, 0] - pts[0, 0])
    for i in range(len(t)):
        if speed_now[i] > 0.05:
            target = math.atan2(vs[i, 1], vs[i, 0])
            err = math.atan2(math.sin(target - heading), math.cos(target - heading))
            heading += min(1.0, dt / 0.15) * err
        yaw[i] = heading
    wz = np.asarray(np.gradient(np.unwrap(yaw), t), dtype=float)
    c, s = np.cos(yaw), np.sin(yaw)
    vx_b = c * vs[:, 0] + s * vs[:, 1]
    vy_b = -s * vs[:, 0] + c * vs[:, 1]
    acc_w = np.asarray(np.gradient(vs, t, axis=0), dtype=float)

    to = rate_times(duration, 50.0)
    io = np.searchsorted(t, to - 1e-9)
    enc = ou_noise(rng, len(to), 0.02, 0.005, 0.05, 2)
    odom = {
        "x": xs[io, 0],
        "y": xs[io, 1],
        "yaw": np.arctan2(s[io], c[io]),
        "vx": vx_b[io] + enc[:, 0],
        "vy": vy_b[io] + enc[:, 1],
        "wz": wz[io],
    }
    f_w = _MASS * acc_w + _DRAG * vs
    f_bx = c * f_w[:, 0] + s * f_w[:, 1]
    f_by = -s * f_w[:, 0] + c * f_w[:, 1]
    moving = (speed_now > 0.02) | (np.linalg.norm(f_w, axis=1) > 0.5)
    grip = ou_noise(rng, len(to), 0.02, 0.6, 0.4, 3)
    force = np.column_stack([f_bx[io], f_by[io], np.zeros(len(to))]) + grip * moving[io, None]
    force[:, 2] += 3.0 * moving[io]  # hands resting on the handle
    torque = np.column_stack([np.zeros(len(to)), np.zeros(len(to)), 2.0 * wz[io]])

    tr20 = rate_times(duration, 20.0)
    ir = np.searchsorted(t, tr20 - 1e-9)
    left, right = np.empty(len(tr20)), np.empty(len(tr20))
    for k, i in enumerate(ir):
        n_left = np.array([-s[i], c[i]])
        left[k] = _ray(xs[i] + _LEG * n_left, n_left)
        right[k] = _ray(xs[i] - _LEG * n_left, -n_left)
    noise_r = rng.normal(0.0, 0.005, (len(tr20), 2))
    tracks = {
        "odom": Track(to, odom),
        "range_left": Track(tr20, {"range": np.clip(left + noise_r[:, 0], 0.0, _MAX_RANGE)}),
        "range_right": Track(tr20, {"range": np.clip(right + noise_r[:, 1], 0.0, _MAX_RANGE)}),
        "impact": Track(tr20, {"impact": imp[ir].astype(np.int64)}),
        "handle_wrench": Track(to, {"force": force, "torque": torque}),
    }
    meta: dict[str, object] = {
        "frame": "map",
        "route": ROUTE,
        "walls": WALLS,
        "doors": DOORS,
        "speed": speed,
    }
    return Scenario("hoist", name, seed, duration, tracks, meta)


def hoist_signals(scenario: Scenario) -> tuple[FloatArray, list[Mapping[str, float]]]:
    """C2 model signals on the 10 Hz tick grid, as the live extractor computes them from the
    driver samples held at each tick: ``velocity`` (|v|, m/s), ``acceleration`` (change of
    |v| between successive odometry samples over their time step, m/s^2), ``handle_force``
    (|F|, N), ``distance_left`` and ``distance_right`` (m), ``impact`` (0/1)."""
    times = tick_times(scenario.duration)
    od = scenario.tracks["odom"]
    speed = np.hypot(od.values["vx"], od.values["vy"]).astype(float)
    accel = np.zeros(len(speed))
    accel[1:] = np.diff(speed) / np.diff(od.times)
    io = od.held(times)
    wr = scenario.tracks["handle_wrench"]
    f = np.linalg.norm(wr.values["force"][wr.held(times)], axis=1)
    rl, rr = scenario.tracks["range_left"], scenario.tracks["range_right"]
    im = scenario.tracks["impact"]
    dl = rl.values["range"][rl.held(times)]
    dr = rr.values["range"][rr.held(times)]
    hit = im.values["impact"][im.held(times)]
    rows: list[Mapping[str, float]] = [
        {
            "velocity": float(speed[io[k]]),
            "acceleration": float(accel[io[k]]),
            "handle_force": float(f[k]),
            "distance_left": float(dl[k]),
            "distance_right": float(dr[k]),
            "impact": float(hit[k]),
        }
        for k in range(len(times))
    ]
    return times, rows
