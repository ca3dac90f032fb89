"""Closed-loop ANBOT: the simulated UR-10 moves only by the joint velocities the command mux
forwards, so a role change acts on the robot.

Each control period (125 Hz) the simulator offers two candidate commands, both joint
velocities of the six UR-10 joints (``std_msgs/Float64MultiArray``, what the UR driver's
``forward_velocity_controller/commands`` takes):

- the **operator's** (role HUMAN): the admittance command ``v = F / damping`` of the wrench the
  operator model applies to the handlebar (linear 35 N s/m, rotational 4 N m s/rad, as in the
  open-loop simulator), turned into joint velocities by damped least squares;
- the **planner's** (role ROBOT): a path follower that steers the nozzle towards a point a
  lookahead ahead of its nearest point on the expected (blue) loop, aiming the nozzle the way
  the operator would, so it brings the blasting point back onto the path and along it. It
  moves only while the movement-enable switch Bm is held (the operator is at the handlebars).

:meth:`ClosedLoopAnbot.advance` integrates only the command the mux last forwarded, scaled
down to the URDF's joint velocity limits; with none forwarded within ``command_timeout`` the
robot holds still. The operator keeps the intent of experiment 2 (the deviating path of
:func:`pcrc_nodes.core.sim.anbot.exp2_intent`) whoever leads: it pushes the handlebar towards
its intended aim point with a hand stiffness, paces its progress along the loop itself, but
never runs more than ``lead`` ahead of where the nozzle actually is. While the robot leads the
operator's push shows in the handlebar wrench, not in the motion.

Time is in seconds from the start of the run, taken from the caller (the ROS clock in the
node), never read here.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.observe.blasting import ExpectedPath, blasting_point
from pcrc_nodes.core.observe.kinematics import UR10
from pcrc_nodes.core.sim.anbot import (
    CENTRE,
    EXPECTED_LOOP,
    PITCH_GAIN,
    Q_SEED,
    WALL,
    YAW_GAIN,
    aim_angles,
    aim_to_pose,
    arm,
    exp2_intent,
    react,
)
from pcrc_nodes.core.sim.common import FloatArray

__all__ = [
    "INTENTS",
    "ClosedLoopAnbot",
    "ClosedLoopConfig",
    "LoopTick",
    "Planner",
    "dwell_study",
    "limit_joint_velocities",
    "pose_error",
    "run_in_process",
    "twist_to_joint_velocities",
]

#: Operator intents the closed-loop simulator knows: ``exp2`` (the deviating path) and
#: ``exp1`` (the expected loop itself).
INTENTS = ("exp1", "exp2")


@dataclass(frozen=True, slots=True)
class ClosedLoopConfig:
    """Parameters of the closed-loop cell (SI units)."""

    step: float = 0.008  # integration step, s (125 Hz, the UR controller's cycle); streams
    # published between steps carry the state of the last one, as a driver's would
    command_timeout: float = 0.1  # s: an older forwarded command is not applied
    admittance: float = 35.0  # N s/m
    rot_admittance: float = 4.0  # N m s/rad
    hand_stiffness: float = 120.0  # N/m: the operator's push per m of aim-point error
    hand_rot_stiffness: float = 12.0  # N m/rad
    tremor_sd: float = 0.6  # N, handlebar force noise (OU, 0.5 s)
    operator_speed: float = 0.055  # m/s along its intended path (open-loop exp2's pace)
    lead: float = 0.06  # m: the operator never runs further ahead of the nozzle on the loop
    planner_speed: float = 0.06  # m/s along the expected loop
    planner_gain: float = 2.5  # 1/s: pose-error convergence of the planner
    planner_max_speed: float = 0.2  # m/s of the nozzle tip
    planner_max_rate: float = 0.6  # rad/s of the nozzle
    dls_damping: float = 0.02  # damped least squares lambda
    pan_deg: float = 20.0  # the operator's nozzle pan along the loop (as in the open loop)
    standoff: float = 0.4  # m


def pose_error(current: ArrayLike, target: ArrayLike) -> FloatArray:
    """Twist (linear; angular, world axes, at the current tool origin) that moves ``current``
    to ``target`` in one unit of time (both 4 x 4 world poses)."""
    Tc, Tt = np.asarray(current, dtype=float), np.asarray(target, dtype=float)
    lin = Tt[:3, 3] - Tc[:3, 3]
    rot = np.asarray(pin.log3(Tt[:3, :3] @ Tc[:3, :3].T), dtype=float)
    return np.concatenate([lin, rot])


def twist_to_joint_velocities(
    robot: UR10, q: ArrayLike, twist: ArrayLike, damping: float
) -> FloatArray:
    """Damped-least-squares joint velocities for a tool twist (linear; angular) in world axes
    at the tool origin: ``J^T (J J^T + lambda^2 I)^-1 twist``."""
    qa = np.asarray(q, dtype=float)
    R = robot.fk(qa)[:3, :3]
    J = robot.jacobian(qa)
    J[:3] = R @ J[:3]
    J[3:] = R @ J[3:]
    tw = np.asarray(twist, dtype=float)
    return np.asarray(J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(6), tw), dtype=float)


def limit_joint_velocities(qdot: ArrayLike, limits: ArrayLike) -> FloatArray:
    """Scale ``qdot`` down uniformly (keeping its direction) so no joint exceeds its limit."""
    v = np.asarray(qdot, dtype=float)
    lim = np.asarray(limits, dtype=float)
    worst = float(np.max(np.abs(v) / lim))
    return v / worst if worst > 1.0 else v


def aim_pose(point: FloatArray, cfg: ClosedLoopConfig) -> FloatArray:
    """The nozzle pose aiming at wall ``point`` as the operator aims (the open-loop
    simulator's :func:`aim_to_pose`, written out for one pose: it runs every step)."""
    u, v = float(point[0]), float(point[1])
    yaw = math.radians(cfg.pan_deg) + YAW_GAIN * min(max(u - CENTRE[0], -0.5), 0.5)
    pitch = -PITCH_GAIN * min(max(v - CENTRE[1], -0.85), 0.85)
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    z = (sy * cp, cy * cp, -sp)
    x = (cy, -sy, 0.0)
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
    target = WALL.to_world(np.array([u, v]))
    k = cfg.standoff / z[1]
    return np.array(
        [
            [x[0], y[0], z[0], target[0] - k * z[0]],
            [x[1], y[1], z[1], target[1] - k * z[1]],
            [x[2], y[2], z[2], target[2] - k * z[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _aim_pose_reference(point: FloatArray, cfg: ClosedLoopConfig) -> FloatArray:
    """:func:`aim_pose` through the open-loop simulator's own functions (for the tests)."""
    yaw, pitch = aim_angles(point, math.radians(cfg.pan_deg))
    return aim_to_pose(point, yaw, pitch, cfg.standoff)


@dataclass(frozen=True, slots=True)
class Planner:
    """The robot's path follower: a pose target a lookahead ahead of the blasting point's
    nearest point on ``path``; the twist is the pose error times the gain, capped."""

    path: ExpectedPath
    cfg: ClosedLoopConfig = field(default_factory=ClosedLoopConfig)

    def target(self, here: float) -> FloatArray:
        """The wall point the planner steers to from progress ``here`` (arc length of the
        blasting point's nearest path point): a lookahead further on, the path end once there."""
        return self.path.at(here + self.cfg.planner_speed / self.cfg.planner_gain)

    def twist(self, pose: FloatArray, here: float) -> FloatArray:
        """Tool twist (world axes) from ``pose`` towards the target pose."""
        cfg = self.cfg
        tw = cfg.planner_gain * pose_error(pose, aim_pose(self.target(here), cfg))
        lin, rot = float(np.linalg.norm(tw[:3])), float(np.linalg.norm(tw[3:]))
        if lin > cfg.planner_max_speed:
            tw[:3] *= cfg.planner_max_speed / lin
        if rot > cfg.planner_max_rate:
            tw[3:] *= cfg.planner_max_rate / rot
        return tw


class ClosedLoopAnbot:
    """The closed-loop ANBOT cell, stepped by the caller: feed the forwarded commands with
    :meth:`forwarded`, advance time with :meth:`advance`, read the streams' current values."""

    def __init__(
        self, intent: str = "exp2", seed: int = 0, cfg: ClosedLoopConfig | None = None
    ) -> None:
        if intent not in INTENTS:
            raise ValueError(f"unknown closed-loop intent {intent!r}; expected one of {INTENTS}")
        self.cfg = cfg = cfg or ClosedLoopConfig()
        self.intent = intent
        self.robot = arm()
        self.limits = np.asarray(self.robot.model.velocityLimit, dtype=float)
        self.path = EXPECTED_LOOP
        self.planner = Planner(self.path, cfg)
        if intent == "exp2":
            self._ipts, self._is = exp2_intent()
        else:
            n = int(self.path.length / 0.005) + 1
            self._is = np.linspace(0.0, self.path.length, n)
            self._ipts = np.array([self.path.at(s) for s in self._is])
        rng = np.random.default_rng([seed, 200 + INTENTS.index(intent)])
        self._rng = rng
        # the operator's timeline (s): hold, press Bm, approach the path start, press Bb
        self.start_point = self.path.at(0.0) + np.array([0.05, -0.08])
        self.t_bm_on = 1.0 + react(rng)
        approach = float(np.linalg.norm(self.path.at(0.0) - self.start_point)) / 0.1
        self.t_reach = self.t_bm_on + 0.2 + approach
        self.t_bb_on = self.t_reach + react(rng) + 0.3
        self._react_off = (react(rng), react(rng))
        path_len = float(np.sum(np.linalg.norm(np.diff(self._ipts, axis=0), axis=1)))
        #: the longest the run can take (s): the operator's whole intended path at its pace,
        #: with a margin for being held back by the nozzle, then releasing both switches
        self.duration = self.t_bb_on + 1.3 * path_len / cfg.operator_speed + 5.0
        self.t_bb_off: float | None = None
        self.t_bm_off: float | None = None
        self.t_end: float | None = None  # when the operator is done (both switches released)
        # state
        self.t = 0.0
        self.s = 0.0  # operator's progress along the loop (arc length, m)
        res = self.robot.ik(aim_pose(self.start_point, cfg), Q_SEED)
        self.q = res.q
        self.qdot = np.zeros(6)
        self._cmd: FloatArray | None = None
        self._cmd_t = -math.inf
        self._tremor = rng.normal(0.0, cfg.tremor_sd, 6)
        self.force = np.zeros(3)  # operator wrench, world axes
        self.torque = np.zeros(3)
        self._closed = bool(np.allclose(self.path.vertices[0], self.path.vertices[-1]))
        #: the admittance damping's factor (``damping_gain`` on pcrc/shared_control, 1 / g): 1 is today's damping;
        #: more makes the handlebar stiffer, so the operator feels the robot's doubt
        self.damping_gain = 1.0
        #: progress of the nozzle: arc length of the blasting point's nearest loop point,
        #: continued across the loop's closing corner
        self.here = 0.0
        self._observe()
        self._update_operator(0.0)

    # -- inputs -------------------------------------------------------------------------

    def forwarded(self, t: float, qdot: ArrayLike) -> None:
        """The mux forwarded joint velocities ``qdot`` (rad/s), received at time ``t``."""
        v = np.asarray(qdot, dtype=float)
        if v.shape != (6,) or not np.all(np.isfinite(v)):
            raise ValueError(f"a UR-10 command needs 6 finite joint velocities, got {v.tolist()}")
        self._cmd, self._cmd_t = v, t

    # -- outputs ------------------------------------------------------------------------

    @property
    def pose(self) -> FloatArray:
        """Nozzle pose (4 x 4) in the wall frame."""
        return self._pose

    @property
    def blasting(self) -> FloatArray | None:
        """The blasting point (wall u, v), None without one."""
        return self._blasting

    def path_error(self) -> float:
        """Distance (m) of the blasting point from the expected loop (1.0 without a point)."""
        return self.path.distance(self._blasting) if self._blasting is not None else 1.0

    def switches(self) -> tuple[int, int]:
        """Positions of Bm and Bb (0 released, 1 middle) now."""
        t = self.t
        bm = self.t_bm_on <= t and (self.t_bm_off is None or t < self.t_bm_off)
        bb = self.t_bb_on <= t and (self.t_bb_off is None or t < self.t_bb_off)
        return int(bm), int(bb)

    def handlebar_wrench(self) -> tuple[FloatArray, FloatArray]:
        """The operator's force (N) and torque (N m) on the handlebar, nozzle-frame axes."""
        R = self._pose[:3, :3]
        return R.T @ self.force, R.T @ self.torque

    def human_command(self) -> FloatArray:
        """The admittance command: joint velocities for ``v = F / (damping * damping_gain)``."""
        cfg = self.cfg
        k = self.damping_gain
        twist = np.concatenate(
            [self.force / (cfg.admittance * k), self.torque / (cfg.rot_admittance * k)]
        )
        qd = twist_to_joint_velocities(self.robot, self.q, twist, cfg.dls_damping)
        return limit_joint_velocities(qd, self.limits)

    def robot_command(self) -> FloatArray:
        """The planner's command (zero while Bm is not held)."""
        if not self.switches()[0]:
            return np.zeros(6)
        tw = self.planner.twist(self._pose, self.here)
        qd = twist_to_joint_velocities(self.robot, self.q, tw, self.cfg.dls_damping)
        return limit_joint_velocities(qd, self.limits)

    @property
    def finished(self) -> bool:
        """True once the operator has released both switches after the path."""
        return self.t_end is not None and self.t >= self.t_end

    # -- dynamics -----------------------------------------------------------------------

    def applied(self) -> FloatArray:
        """The joint velocities the robot executes now: the last forwarded command if it is
        fresh, within the joint limits; zero otherwise."""
        if self._cmd is None or self.t - self._cmd_t > self.cfg.command_timeout:
            return np.zeros(6)
        return limit_joint_velocities(self._cmd, self.limits)

    def advance(self, t: float) -> None:
        """Integrate up to time ``t`` in steps of ``cfg.step``."""
        h = self.cfg.step
        while self.t + h <= t + 1e-9:
            self.qdot = self.applied()
            self.q = np.clip(self.q + h * self.qdot, self.robot.lower, self.robot.upper)
            self.t = round((self.t + h) / h) * h
            self._observe()
            self._update_operator(h)

    def _observe(self) -> None:
        pose = self._pose = self.robot.fk(self.q)
        b = self._blasting = blasting_point(pose[:3, 3], pose[:3, 2], WALL)
        if b is None:
            return
        s = self.path.nearest(b).s
        if self._closed:  # across the closing corner: the branch nearest the last progress
            L = self.path.length
            s = min((s - L, s, s + L), key=lambda x: abs(x - self.here))
        self.here = min(max(s, 0.0), self.path.length)

    def _intent_point(self, s: float) -> FloatArray:
        return np.array(
            [np.interp(s, self._is, self._ipts[:, 0]), np.interp(s, self._is, self._ipts[:, 1])]
        )

    def _update_operator(self, h: float) -> None:
        cfg, t = self.cfg, self.t
        blasting = t >= self.t_bb_on
        if blasting and self.t_bb_off is None:
            # pace along the intended path, never more than `lead` ahead of the nozzle
            here = self.here
            ds = 0.004
            a, b = self._intent_point(self.s), self._intent_point(self.s + ds)
            stretch = max(float(np.linalg.norm(b - a)) / ds, 0.2)
            ahead = min(self.s + h * cfg.operator_speed / stretch, here + cfg.lead)
            self.s = min(max(self.s, ahead), self.path.length)
            if self.s >= self.path.length - 1e-6 or (
                self.path.length - here < 0.01 and self.s >= self.path.length - cfg.lead
            ):
                self.t_bb_off = t + self._react_off[0]
                self.t_bm_off = self.t_bb_off + 0.3 + self._react_off[1]
                self.t_end = self.t_bm_off + 1.5
        if t < self.t_bm_on or (self.t_bm_off is not None and t >= self.t_bm_off):
            aim = None  # hands resting: no push
        elif t < self.t_reach:
            f = (t - self.t_bm_on - 0.2) / max(self.t_reach - self.t_bm_on - 0.2, 1e-9)
            f = min(max(f, 0.0), 1.0)
            aim = (1 - f) * self.start_point + f * self.path.at(0.0)
        else:
            aim = self._intent_point(self.s)
        # tremor: OU noise on the wrench (correlation 0.5 s)
        keep = math.exp(-h / 0.5) if h > 0 else 1.0
        self._tremor = keep * self._tremor + cfg.tremor_sd * math.sqrt(1 - keep * keep) * (
            self._rng.normal(0.0, 1.0, 6)
        )
        if aim is None:
            self.force = np.zeros(3)
            self.torque = np.zeros(3)
            return
        err = pose_error(self._pose, aim_pose(aim, cfg))
        self.force = cfg.hand_stiffness * err[:3] + self._tremor[:3]
        self.torque = cfg.hand_rot_stiffness * err[3:] + 0.1 * self._tremor[3:]


@dataclass(frozen=True, slots=True)
class LoopTick:
    """One 10 Hz tick of :func:`run_in_process`."""

    t: float
    authority: str  # HUMAN | ROBOT: whose command was forwarded until the next tick
    path_error: float
    progress: float  # nozzle's arc length along the expected loop, m
    C: float
    Omega: float


def run_in_process(
    case: CaseStudy,
    intent: str = "exp2",
    seed: int = 0,
    *,
    command_period: float = 0.008,
    cfg: ClosedLoopConfig | None = None,
) -> list[LoopTick]:
    """The closed loop without DDS: the model (``case``, its dwell included) decides each
    10 Hz tick from the path error and the switches, and an ideal mux forwards the chosen
    candidate every ``command_period`` (ROBOT until Bm is first pressed and after it is
    released, as the arbiter's safety gate does; no latency, no switch hold)."""
    sim = ClosedLoopAnbot(intent, seed, cfg)
    pipe = Pipeline(case)
    t_step = case.role_change.t_step
    ticks: list[LoopTick] = []
    authority, armed, k, n = "ROBOT", False, 0, 0
    while not sim.finished and sim.t < sim.duration:
        n += 1
        t = n * command_period
        sim.advance(t)
        if t >= k * t_step - 1e-9:
            bm, bb = sim.switches()
            r = pipe.step(k * t_step, {"path_error": sim.path_error(), "bm": bm, "bb": bb})
            armed = armed or bool(bm)
            authority = str(r.authority) if armed and bm else "ROBOT"
            ticks.append(
                LoopTick(
                    k * t_step, authority, sim.path_error(), sim.here, r.state.C, r.state.Omega
                )
            )
            k += 1
        sim.forwarded(t, sim.human_command() if authority == "HUMAN" else sim.robot_command())
    return ticks


def dwell_study(case: CaseStudy, dwells: Sequence[float], seed: int = 0) -> list[str]:
    """One line per minimum dwell: the in-process closed loop of exp2 under ``case`` with that
    dwell (model changes, smallest gap, robot time, worst path error once the human was
    granted control). ``python -m pcrc_nodes.core.sim.closed_loop`` prints it."""
    out = []
    for d in dwells:
        rc = case.role_change.model_copy(update={"min_dwell": d})
        ticks = run_in_process(case.model_copy(update={"role_change": rc}), "exp2", seed)
        ch = [b for a, b in itertools.pairwise(ticks) if a.authority != b.authority]
        model = ch[1:-1]  # without the grant at the switch press and the drop at its release
        gaps = [b.t - a.t for a, b in itertools.pairwise(model)]
        span = ch[-1].t - ch[0].t
        robot = sum(1 for x in ticks if x.authority == "ROBOT" and ch[0].t <= x.t < ch[-1].t)
        robot_s = robot * case.role_change.t_step
        worst = max(x.path_error for x in ticks if x.t >= ch[0].t)
        out.append(
            f"dwell {d:g} s: {len(model)} model role changes, smallest gap"
            f" {min(gaps, default=float('nan')):.1f} s, robot in control {robot_s:.1f} s of"
            f" {span:.1f} s ({robot_s / span:.0%}), worst path error {worst:.3f} m"
        )
    return out


if __name__ == "__main__":
    import sys

    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.resources import shipped

    cfg = sys.argv[1] if len(sys.argv) > 1 else str(shipped("anbot_closed_loop.yaml"))
    for line in dwell_study(load_case_study(cfg), (0.0, 1.0, 2.0, 4.0)):
        print(line)
