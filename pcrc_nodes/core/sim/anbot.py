"""ANBOT grit-blasting cell: a UR-10 guided by an operator through its handlebars.

World frame = wall frame ``wall``: origin at the bottom-left corner of the 1.2 m wide x 1.8 m
high wall section (as seen from the robot), x along the wall to the right, y horizontal into
the wall, z up. The wall is the plane y = 0; its 2-D coordinates are (u, v) = (x, z) and its
normal points at the robot (-y). The UR-10 ``base_link`` stands 1.15 m in front of the wall at
(0.8, -1.15, 0.6), turned +90 deg about z. The nozzle tip is ``tool0``; its +z axis is the
nozzle axis.

The operator is modelled, not scripted: a plan of blasting-point waypoints is followed by a
delayed, damped second-order hand with tremor and slow wander; the nozzle's pan, pitch and
stand-off follow from the aim point with operator noise; switches are pressed and released
after reaction delays; the handlebar wrench is the admittance force that produces the motion
plus grip noise. Joint states come from IK seeded along the path.

Scenarios: ``normal`` (nine horizontal passes over the section, the nozzle panned against
the direction of travel so it swings through perpendicular at each turn-around); ``singularity``
(six passes, then the operator stretches the arm far beyond the section's right edge; the
robot's admittance control slows below w = 0.09 and stops at w = 0.04, so w falls to about
0.05); ``exp1`` (the expected loop :data:`EXPECTED_LOOP`, both switches held) and ``exp2``
(the deviating 3.88 m path :func:`exp2_path`) of the role-change experiments (ch. 5.3).

Streams (rates as a UR driver, F/T sensor and Joy would publish them):

- ``joint_states`` 125 Hz: ``position`` (N x 6, rad), ``velocity`` (N x 6, rad/s), joints in
  :data:`pcrc_nodes.core.observe.kinematics.JOINT_NAMES` order;
- ``nozzle_pose`` 50 Hz: ``position`` (N x 3, m) and ``orientation`` (N x 4, quaternion xyzw),
  in the wall frame;
- ``handlebar_wrench`` 100 Hz: ``force`` (N x 3, N) and ``torque`` (N x 3, N m), in the nozzle
  frame (= tool0);
- ``switches`` 20 Hz: ``bm``, ``bb`` (N,), 3-position enabling switches: 0 released,
  1 middle (enable), 2 squeezed (panic).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pcrc_nodes.core.observe.blasting import (
    ExpectedPath,
    PathVariation,
    WallPlane,
    blasting_angle_deg,
    blasting_point,
    matrix_from_quat_xyzw,
)
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, UR10, pose_matrix, quat_xyzw_from_matrix
from pcrc_nodes.core.sim.common import (
    FloatArray,
    Scenario,
    Track,
    ou_noise,
    rate_times,
    second_order_follow,
    smooth_noise,
    tick_times,
)

__all__ = [
    "BASE",
    "EXPECTED_LOOP",
    "SCENARIOS",
    "WALL",
    "WALL_SIZE",
    "anbot_signals",
    "arm",
    "exp2_intent",
    "exp2_path",
    "simulate",
    "wall_track",
]

SCENARIOS = ("normal", "singularity", "exp1", "exp2")

#: The wall plane in the world (= wall) frame.
WALL = WallPlane()
#: Width (x) and height (z) of the wall section, m.
WALL_SIZE = (1.2, 1.8)
CENTRE = np.array([0.6, 0.9])
#: The UR-10 base_link pose in the wall frame.
BASE = pose_matrix(
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [0.8, -1.15, 0.6],
)
#: An elbow-up IK seed aiming at the centre of the section (w about 0.25).
Q_SEED = np.array([-0.218, -1.08, 1.742, -0.661, 1.353, -3.142])
#: The expected (blue) path of the role-change experiments: sections top, right, bottom, left.
EXPECTED_LOOP = ExpectedPath.rectangle_loop(0.2, 0.6, 0.8, 0.6)
#: Length (m) of the deviating path of experiment 2 (thesis ch. 5.3.2).
EXP2_LENGTH = 3.88

_BASE_RATE = 250.0  # operator dynamics, Hz
_JOINT_RATE = 125.0
_POSE_RATE = 50.0
_WRENCH_RATE = 100.0
_SWITCH_RATE = 20.0
_STANDOFF = 0.4  # perpendicular nozzle distance from the wall, m
YAW_GAIN = 0.8  # rad of nozzle yaw per m of aim point from the centre (reach)
PITCH_GAIN = 0.9  # rad of nozzle pitch per m of aim height from the centre
_ADMITTANCE = 35.0  # N s/m: handlebar force per nozzle speed
_ROT_ADMITTANCE = 4.0  # N m s/rad
_SINGULAR_W = 0.03  # w of the pose the operator pushes towards when stretching the arm
_W_SLOW = 0.09  # the robot slows its motion below this manipulability ...
_W_STOP = 0.04  # ... and stops it here


@lru_cache(maxsize=1)
def arm() -> UR10:
    """The UR-10 placed at :data:`BASE` (nozzle tip = tool0)."""
    return UR10(base=BASE)


def _nozzle_rotations(yaw: FloatArray, pitch: FloatArray) -> FloatArray:
    """Nozzle orientations (N x 3 x 3) whose axis points into the wall, turned by ``yaw`` to
    the right and ``pitch`` downwards; their x axes stay horizontal."""
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    z = np.stack([sy * cp, cy * cp, -sp], axis=-1)
    x = np.stack([cy, -sy, np.zeros_like(yaw)], axis=-1)  # z x up, normalised
    y = np.stack(
        [
            z[..., 1] * x[..., 2] - z[..., 2] * x[..., 1],
            z[..., 2] * x[..., 0] - z[..., 0] * x[..., 2],
            z[..., 0] * x[..., 1] - z[..., 1] * x[..., 0],
        ],
        axis=-1,
    )
    return np.stack([x, y, z], axis=-1)


@dataclass(frozen=True, slots=True)
class _Plan:
    """What the operator intends: aim-point waypoints, pan angle, switch events."""

    t: FloatArray  # waypoint times
    points: FloatArray  # waypoint aim points (wall u, v)
    pan_deg: FloatArray  # pan (yaw) angle at each waypoint, deg
    bm: tuple[float, float]  # press, release times of Bm
    bb: tuple[float, float]  # press, release times of Bb
    duration: float


class _Builder:
    """Accumulates waypoints at the operator's (noisy) speeds."""

    def __init__(self, rng: np.random.Generator, start: FloatArray, t0: float = 0.0) -> None:
        self.rng = rng
        self.t = [t0]
        self.p = [np.asarray(start, dtype=float)]
        self.pan = [0.0]

    @property
    def now(self) -> float:
        return self.t[-1]

    def move(self, to: FloatArray, speed: float, pan: float | None = None) -> None:
        """Move to ``to`` at about ``speed`` m/s (the operator's pace varies by ~10 %)."""
        to = np.asarray(to, dtype=float)
        d = float(np.linalg.norm(to - self.p[-1]))
        v = speed * float(self.rng.uniform(0.9, 1.1))
        self.t.append(self.now + max(d / v, 0.05))
        self.p.append(to)
        self.pan.append(self.pan[-1] if pan is None else pan)

    def hold(self, duration: float, pan: float | None = None) -> None:
        self.t.append(self.now + duration)
        self.p.append(self.p[-1])
        self.pan.append(self.pan[-1] if pan is None else pan)

    def plan(self, bm: tuple[float, float], bb: tuple[float, float], tail: float) -> _Plan:
        return _Plan(
            t=np.array(self.t),
            points=np.array(self.p),
            pan_deg=np.array(self.pan),
            bm=bm,
            bb=bb,
            duration=self.now + tail,
        )


def react(rng: np.random.Generator) -> float:
    """An operator's reaction delay (s)."""
    return float(rng.uniform(0.2, 0.45))


def _raster_plan(rng: np.random.Generator, rows: int, *, singular: bool) -> _Plan:
    """Horizontal passes over the section, stepping down between passes, the nozzle panned
    against the direction of travel (it swings through perpendicular at each turn-around)."""
    b = _Builder(rng, CENTRE + np.array([0.0, -0.3]))
    b.hold(1.5)
    bm_on = b.now + react(rng)
    b.hold(bm_on - b.now + 0.3)
    top, step = 1.65, 0.19
    b.move(np.array([0.1, top]), 0.3, pan=-20.0)
    bb_on = b.now + react(rng)
    b.hold(bb_on - b.now + 0.2)
    x_lo, x_hi = 0.1, 1.1
    for r in range(rows):
        z = top - r * step
        right = r % 2 == 0
        b.move(np.array([x_hi if right else x_lo, z]), float(rng.uniform(0.22, 0.28)))
        if r < rows - 1:
            turn = 20.0 if right else -20.0
            b.hold(float(rng.uniform(0.6, 1.0)), pan=0.5 * turn)
            b.move(np.array([b.p[-1][0], z - step]), 0.2, pan=turn)
    if singular:
        # go to the centre, then stretch the arm far beyond the section's right edge
        b.move(CENTRE, 0.25, pan=0.0)
        b.move(_singular_aim(), 0.15)
        b.hold(4.0)
        bb_off = b.now + react(rng)
        b.move(CENTRE, 0.25)
    else:
        bb_off = b.now + react(rng)
        b.hold(bb_off - b.now + 0.3)
        b.move(CENTRE + np.array([0.0, -0.3]), 0.3, pan=0.0)
    bm_off = b.now + react(rng)
    return b.plan((bm_on, bm_off), (bb_on, bb_off), tail=bm_off - b.now + 2.0)


def _loop_plan(rng: np.random.Generator, path: ExpectedPath, speed: float) -> _Plan:
    """Follow ``path`` from its start at about ``speed`` m/s with both switches held."""
    b = _Builder(rng, path.at(0.0) + np.array([0.05, -0.08]))
    b.hold(1.0)
    bm_on = b.now + react(rng)
    b.hold(bm_on - b.now + 0.2)
    b.move(path.at(0.0), 0.1, pan=20.0)
    bb_on = b.now + react(rng)
    b.hold(bb_on - b.now + 0.3)
    for v in path.vertices[1:]:
        b.move(v, speed)
    bb_off = b.now + react(rng)
    b.hold(bb_off - b.now + 0.3)
    bm_off = b.now + react(rng)
    return b.plan((bm_on, bm_off), (bb_on, bb_off), tail=bm_off - b.now + 1.5)


def _offset_path(
    knots: list[tuple[float, float]], zig: tuple[float, float, float, float]
) -> ExpectedPath:
    """The expected loop displaced along its outward normal by a piecewise-linear offset of
    arc length (``knots``) plus a zigzag of amplitude ``zig[1]`` and wavelength ``zig[0]``
    over arc lengths ``zig[2]..zig[3]``."""
    return ExpectedPath(_offset_points(knots, zig)[0])


def _offset_points(
    knots: list[tuple[float, float]], zig: tuple[float, float, float, float]
) -> tuple[FloatArray, FloatArray]:
    """The vertices of :func:`_offset_path` and the arc length of the expected loop each one
    is displaced from."""
    loop = EXPECTED_LOOP
    ks, ko = np.array(knots).T
    wavelength, amp, z0, z1 = zig
    s_all = np.linspace(0.0, loop.length, int(loop.length / 0.005) + 1)
    corners = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(loop.vertices, axis=0), axis=1))]
    )
    o = np.interp(s_all, ks, ko)
    zig_on = (s_all >= z0) & (s_all <= z1)
    o = o + np.where(zig_on, amp * np.sin(2 * math.pi * (s_all - z0) / wavelength), 0.0)
    i = np.minimum(np.searchsorted(corners, s_all, side="right") - 1, len(corners) - 2)
    d = np.diff(loop.vertices, axis=0)
    d = d / np.linalg.norm(d, axis=1)[:, None]
    normal = np.column_stack([-d[:, 1], d[:, 0]])  # left of travel: outward, clockwise loop
    on_loop = loop.vertices[i] + (s_all - corners[i])[:, None] * d[i]
    pts = on_loop + o[:, None] * normal[i]
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
    return np.asarray(pts[keep]), np.asarray(s_all[keep])


#: Outward offsets (arc length s, m; offset, m) of the deviating path of experiment 2. The
#: loop's sections span s = 0-0.8 (top), 0.8-1.4 (right), 1.4-2.2 (bottom), 2.2-2.8 (left).
EXP2_KNOTS: list[tuple[float, float]] = [
    (0.0, 0.0),
    (0.04, 0.0),
    (0.14, 0.15),  # section 1: out of the boundary ...
    (0.52, 0.15),
    (0.62, 0.055),  # ... back to its edge (confidence creeps up, the robot keeps control)
    (0.80, 0.055),
    (0.88, 0.13),  # section 2: out again
    (1.28, 0.13),
    (1.38, 0.0),
    (1.52, 0.0),  # section 3: inside, with two brief excursions
    (1.57, 0.035),
    (1.59, 0.035),
    (1.64, 0.0),
    (1.92, 0.0),
    (1.97, 0.03),
    (1.99, 0.03),
    (2.04, 0.0),
    (2.28, 0.0),
    (2.34, 0.15),  # section 4: out, then back on the path to the end
    (2.50, 0.15),
    (2.56, 0.0),
    (2.80, 0.0),
]
#: Zigzag within the error boundary along the bottom (section 3).
EXP2_ZIG_AMP = 0.025
EXP2_ZIG_SPAN = (1.45, 2.15)


@lru_cache(maxsize=1)
def _exp2_wavelength() -> float:
    """The zigzag wavelength that makes the deviating path :data:`EXP2_LENGTH` long."""
    lo, hi = 0.02, 2.0  # shorter wavelength -> longer path
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        length = _offset_path(EXP2_KNOTS, (mid, EXP2_ZIG_AMP, *EXP2_ZIG_SPAN)).length
        if length > EXP2_LENGTH:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@lru_cache(maxsize=1)
def exp2_path() -> ExpectedPath:
    """The deviating (black) path of experiment 2, its zigzag wavelength solved so that the
    path is :data:`EXP2_LENGTH` long."""
    return _offset_path(EXP2_KNOTS, (_exp2_wavelength(), EXP2_ZIG_AMP, *EXP2_ZIG_SPAN))


@lru_cache(maxsize=1)
def exp2_intent() -> tuple[FloatArray, FloatArray]:
    """The vertices of :func:`exp2_path` (N x 2) and, for each, the arc length of the
    expected loop it is displaced from (N,, increasing): the operator's intent of experiment 2
    indexed by progress along the expected loop (the closed-loop simulator's operator)."""
    return _offset_points(EXP2_KNOTS, (_exp2_wavelength(), EXP2_ZIG_AMP, *EXP2_ZIG_SPAN))


def _aim_poses(
    aim: FloatArray, yaw: FloatArray, pitch: FloatArray, standoff: FloatArray
) -> FloatArray:
    """Nozzle poses (N x 4 x 4) aiming at wall points ``aim`` from ``standoff`` m off the wall."""
    R = _nozzle_rotations(np.asarray(yaw, dtype=float), np.asarray(pitch, dtype=float))
    d = R[..., 2]
    target = WALL.to_world(np.asarray(aim, dtype=float))
    T = np.zeros((*R.shape[:-2], 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = target - (np.asarray(standoff, dtype=float) / d[..., 1])[..., None] * d
    T[..., 3, 3] = 1.0
    return T


def aim_to_pose(aim: FloatArray, yaw: float, pitch: float, standoff: float) -> FloatArray:
    """One nozzle pose (4 x 4) aiming at ``aim``."""
    poses = _aim_poses(
        np.asarray(aim)[None], np.array([yaw]), np.array([pitch]), np.array([standoff])
    )
    return np.asarray(poses[0], dtype=float)


def _reach(aim: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Yaw and pitch (rad) the operator adds to reach an aim point (N x 2) away from the
    centre; beyond the section they stop turning the nozzle and stretch the arm instead."""
    d = np.asarray(aim, dtype=float) - CENTRE
    yaw = YAW_GAIN * np.clip(d[..., 0], -0.5, 0.5)
    pitch = -PITCH_GAIN * np.clip(d[..., 1], -0.85, 0.85)
    return yaw, pitch


def aim_angles(aim: FloatArray, pan: float) -> tuple[float, float]:
    yaw, pitch = _reach(aim)
    return pan + float(yaw), float(pitch)


@lru_cache(maxsize=1)
def _singular_aim() -> FloatArray:
    """An aim point beyond the section's right edge where the stretched arm has w about
    :data:`_SINGULAR_W`: found by stepping out from the centre with IK seeded along the way."""
    robot = arm()
    direction = np.array([1.0, 0.0])
    q = Q_SEED.copy()
    aim = CENTRE.copy()
    for r in np.arange(0.0, 2.5, 0.005):
        cand = CENTRE + r * direction
        yaw, pitch = aim_angles(cand, 0.0)
        res = robot.ik(aim_to_pose(cand, yaw, pitch, _STANDOFF), q)
        if not res.converged:
            break
        q, aim = res.q, cand
        if robot.manipulability(q) < _SINGULAR_W:
            break
    return np.asarray(aim)


def _switch_states(t: FloatArray, on_off: tuple[float, float]) -> FloatArray:
    on, off = on_off
    return np.where((t >= on) & (t < off), 1, 0).astype(float)


def _simulate_plan(name: str, seed: int, plan: _Plan, wander_sd: float) -> Scenario:
    rng = np.random.default_rng([seed, SCENARIOS.index(name)])
    t = rate_times(plan.duration, _BASE_RATE)
    dt = 1.0 / _BASE_RATE

    def ref(tt: float) -> FloatArray:
        return np.array(
            [np.interp(tt, plan.t, plan.points[:, 0]), np.interp(tt, plan.t, plan.points[:, 1])]
        )

    tremor = ou_noise(rng, len(t), dt, 0.35, 0.05, 2)  # hand tremor, m/s^2
    aim, _ = second_order_follow(
        ref, t, plan.points[0], delay=react(rng), wn=4.0, zeta=0.8, disturbance=tremor
    )
    aim = aim + smooth_noise(rng, len(t), dt, wander_sd, 2.0, 2)  # slow wander, corrected
    pan = np.radians(np.interp(t, plan.t, plan.pan_deg))
    pan_noise = np.radians(smooth_noise(rng, len(t), dt, 1.5, 0.4)[:, 0])
    standoff = _STANDOFF + smooth_noise(rng, len(t), dt, 0.015, 1.5)[:, 0]
    # lag of the wrist behind the plan: the pan follows with its own first-order response
    pan_f = np.empty_like(pan)
    acc = pan[0]
    k = dt / 0.4
    for i, p in enumerate(pan):
        acc += k * (p - acc)
        pan_f[i] = acc
    reach_yaw, pitch = _reach(aim)
    yaw = pan_f + pan_noise + reach_yaw

    tj = rate_times(plan.duration, _JOINT_RATE)
    idx = np.searchsorted(t, tj - 1e-9)
    robot = arm()
    q = Q_SEED.copy()
    qs = np.empty((len(tj), 6))
    targets = _aim_poses(aim[idx], yaw[idx], pitch[idx], standoff[idx])
    for j, T in enumerate(targets):
        q_new = robot.ik(T, q).q
        w = robot.manipulability(q_new)
        if w < _W_SLOW:
            # the admittance controller scales motion down near a singularity and stops it
            # at w = _W_STOP: the arm creeps, the operator feels it and gives up
            blend = q + max(0.0, (w - _W_STOP) / (_W_SLOW - _W_STOP)) * (q_new - q)
            if robot.manipulability(blend) >= _W_STOP or robot.manipulability(q) < _W_STOP:
                q = blend
        else:
            q = q_new
        qs[j] = q
    qd = np.asarray(np.gradient(qs, tj, axis=0), dtype=float)

    tp = rate_times(plan.duration, _POSE_RATE)
    qp = np.column_stack([np.interp(tp, tj, qs[:, j]) for j in range(6)])
    poses = np.array([robot.fk(qq) for qq in qp])
    pos = poses[:, :3, 3]
    quat = np.array([quat_xyzw_from_matrix(T[:3, :3]) for T in poses])

    tw = rate_times(plan.duration, _WRENCH_RATE)
    qw = np.column_stack([np.interp(tw, tj, qs[:, j]) for j in range(6)])
    qdw = np.column_stack([np.interp(tw, tj, qd[:, j]) for j in range(6)])
    engaged = _switch_states(tw, plan.bm)
    force = np.empty((len(tw), 3))
    torque = np.empty((len(tw), 3))
    grip = ou_noise(rng, len(tw), 1.0 / _WRENCH_RATE, 3.0, 0.6, 3)
    grip_t = ou_noise(rng, len(tw), 1.0 / _WRENCH_RATE, 0.3, 0.6, 3)
    for i, (qq, qqd) in enumerate(zip(qw, qdw, strict=True)):
        T = robot.fk(qq)
        J = robot.jacobian(qq)  # tool0 frame: linear; angular
        twist = J @ qqd
        hold = 6.0 * np.array([0.0, -0.3, 1.0]) + grip[i]  # grip preload and noise
        force[i] = engaged[i] * (_ADMITTANCE * twist[:3] + hold)
        torque[i] = engaged[i] * (_ROT_ADMITTANCE * twist[3:] + grip_t[i])
        del T

    ts = rate_times(plan.duration, _SWITCH_RATE)
    tracks = {
        "joint_states": Track(tj, {"position": qs, "velocity": qd}),
        "nozzle_pose": Track(tp, {"position": pos, "orientation": quat}),
        "handlebar_wrench": Track(tw, {"force": force, "torque": torque}),
        "switches": Track(
            ts,
            {
                "bm": _switch_states(ts, plan.bm).astype(np.int64),
                "bb": _switch_states(ts, plan.bb).astype(np.int64),
            },
        ),
    }
    meta: dict[str, object] = {
        "joint_names": JOINT_NAMES,
        "frame": "wall",
        "wrench_frame": "nozzle",
        "wall_size": WALL_SIZE,
        "expected_path": EXPECTED_LOOP,
    }
    if name == "exp2":
        meta["followed_path"] = exp2_path()
    return Scenario("anbot", name, seed, float(plan.duration), tracks, meta)


def simulate(name: str = "normal", seed: int = 0) -> Scenario:
    """Simulate ANBOT scenario ``name`` (one of :data:`SCENARIOS`), deterministic in ``seed``."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown ANBOT scenario {name!r}; expected one of {SCENARIOS}")
    rng = np.random.default_rng([seed, 100 + SCENARIOS.index(name)])
    if name == "normal":
        return _simulate_plan(name, seed, _raster_plan(rng, 9, singular=False), 0.004)
    if name == "singularity":
        return _simulate_plan(name, seed, _raster_plan(rng, 6, singular=True), 0.004)
    if name == "exp1":
        return _simulate_plan(name, seed, _loop_plan(rng, EXPECTED_LOOP, 0.045), 0.01)
    return _simulate_plan(name, seed, _loop_plan(rng, exp2_path(), 0.055), 0.004)


def wall_track(scenario: Scenario, times: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Blasting points (N x 2, wall u, v; NaN without one) and blasting angles (deg) from the
    nozzle pose held at ``times``."""
    pose = scenario.tracks["nozzle_pose"]
    idx = pose.held(times)
    pts = np.full((len(times), 2), np.nan)
    ang = np.zeros(len(times))
    for k, i in enumerate(idx):
        R = matrix_from_quat_xyzw(pose.values["orientation"][i])
        p = np.asarray(pose.values["position"][i], dtype=float)
        b = blasting_point(p, R[:, 2], WALL)
        if b is not None:
            pts[k] = b
        ang[k] = blasting_angle_deg(R[:, 2], WALL)
    return pts, ang


def anbot_signals(
    scenario: Scenario, expected: ExpectedPath | None = None
) -> tuple[FloatArray, list[Mapping[str, float]]]:
    """Model signals of C1 and C4 on the 10 Hz tick grid, extracted from the driver streams
    held at each tick as the live extractor nodes do: ``manipulability`` (kinematics of the
    joint state), ``force`` (|F| of the wrench, N), ``blasting_angle`` (deg),
    ``path_variation`` (deg), ``path_error`` (m, to ``expected`` or the scenario's loop),
    ``bm`` and ``bb`` (1 while the switch is in its middle position)."""
    path = expected if expected is not None else EXPECTED_LOOP
    times = tick_times(scenario.duration)
    js = scenario.tracks["joint_states"]
    wr = scenario.tracks["handlebar_wrench"]
    sw = scenario.tracks["switches"]
    pts, ang = wall_track(scenario, times)
    qi, wi, si = js.held(times), wr.held(times), sw.held(times)
    robot = arm()
    pv = PathVariation()
    rows: list[Mapping[str, float]] = []
    for k, t in enumerate(times):
        b = pts[k]
        have = bool(np.all(np.isfinite(b)))
        rows.append(
            {
                "manipulability": robot.manipulability(js.values["position"][qi[k]]),
                "force": float(np.linalg.norm(wr.values["force"][wi[k]])),
                "blasting_angle": float(ang[k]),
                "path_variation": pv.update(float(t), b if have else None),
                "path_error": path.distance(b) if have else 1.0,
                "bm": 1.0 if int(sw.values["bm"][si[k]]) == 1 else 0.0,
                "bb": 1.0 if int(sw.values["bb"][si[k]]) == 1 else 0.0,
            }
        )
    return times, rows
