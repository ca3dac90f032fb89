"""Closed-loop ANBOT: kinematics of the commands, the integrator, the planner, the operator and
the whole loop in process (the model and an ideal mux, no DDS)."""

from __future__ import annotations

import itertools
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.sim import closed_loop as cl
from pcrc_nodes.core.sim.anbot import EXPECTED_LOOP, arm

CONFIG = Path(__file__).resolve().parents[3] / "config"
CLOSED = CONFIG / "anbot_closed_loop.yaml"
C4 = CONFIG / "anbot_role_change.yaml"
#: section boundaries (arc length, m) of the expected loop: 1 top, 2 right, 3 bottom, 4 left
SECTION_1_END = 0.8


@cache
def loop_run(config: Path) -> list[cl.LoopTick]:
    """The closed loop of experiment 2 under a case study, once per session."""
    return cl.run_in_process(load_case_study(config), "exp2", 0)


def changes(ticks: list[cl.LoopTick]) -> list[cl.LoopTick]:
    """The ticks at which the forwarded source changed."""
    return [b for a, b in itertools.pairwise(ticks) if a.authority != b.authority]


def test_dls_joint_velocities_realise_the_twist() -> None:
    """Integrating the DLS joint velocities for a small step moves the tool by the twist."""
    robot = arm()
    sim = cl.ClosedLoopAnbot("exp2", 0)
    q = sim.q
    twist = np.array([0.05, -0.02, 0.03, 0.1, -0.05, 0.02])
    qd = cl.twist_to_joint_velocities(robot, q, twist, 1e-4)
    h = 1e-4
    T0, T1 = robot.fk(q), robot.fk(q + h * qd)
    got = cl.pose_error(T0, T1) / h
    np.testing.assert_allclose(got, twist, atol=2e-3)


def test_joint_limits_scale_uniformly() -> None:
    """Over the limits the command is scaled down keeping its direction; within them it is
    untouched."""
    lim = np.array([2.16, 2.16, 3.15, 3.2, 3.2, 3.2])
    v = np.array([4.32, 0.0, -1.0, 0.0, 0.0, 0.5])
    out = cl.limit_joint_velocities(v, lim)
    assert out[0] == pytest.approx(2.16)  # the worst joint lands on its limit
    np.testing.assert_allclose(out / np.linalg.norm(out), v / np.linalg.norm(v))
    small = np.array([1.0, -1.0, 1.0, 0.1, 0.0, 0.0])
    assert np.array_equal(cl.limit_joint_velocities(small, lim), small)


def test_robot_moves_only_by_fresh_forwarded_commands() -> None:
    """Tick by tick: no command -> still; a command -> q moves by qdot * dt; the command
    goes stale after command_timeout -> still again; a bad command is refused."""
    sim = cl.ClosedLoopAnbot("exp2", 0)
    h = sim.cfg.step
    q0 = sim.q.copy()
    sim.advance(0.5)  # nothing forwarded yet
    assert np.array_equal(sim.q, q0)  # -> holds still
    assert np.array_equal(sim.applied(), np.zeros(6))
    cmd = np.array([0.1, -0.05, 0.02, 0.0, 0.03, -0.04])
    sim.forwarded(sim.t, cmd)
    sim.advance(sim.t + 10 * h)  # 10 steps of a fresh command
    np.testing.assert_allclose(sim.q, q0 + 10 * h * cmd, atol=1e-12)  # -> moved by it
    q1 = sim.q.copy()
    sim.advance(sim.t + sim.cfg.command_timeout + 0.2)  # no newer command
    moved = np.abs(sim.q - q1).max()
    assert moved <= np.abs(cmd).max() * (sim.cfg.command_timeout + h) + 1e-12  # -> stops
    q2 = sim.q.copy()
    sim.advance(sim.t + 0.5)
    assert np.array_equal(sim.q, q2)  # -> still
    with pytest.raises(ValueError, match="6 finite joint velocities"):
        sim.forwarded(sim.t, [0.0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(ValueError, match="6 finite joint velocities"):
        sim.forwarded(sim.t, [0.0] * 5)
    fast = np.array([10.0, 0, 0, 0, 0, 0])
    sim.forwarded(sim.t, fast)
    assert sim.applied()[0] == pytest.approx(sim.limits[0])  # -> executed at the joint limit


def test_planner_brings_the_nozzle_back_and_along_the_path() -> None:
    """From 0.15 m outside the loop in section 1, the planner alone (forwarded every 8 ms)
    brings the blasting point inside the 0.075 m boundary within 2 s and then moves along
    the loop at about its speed, staying on it."""
    sim = cl.ClosedLoopAnbot("exp2", 0)
    robot = arm()
    start = EXPECTED_LOOP.at(0.3) + np.array([0.0, 0.15])  # above the top edge: outside
    sim.q = robot.ik(cl.aim_pose(start, sim.cfg), sim.q).q
    sim.t_bm_on = 0.0  # Bm held: the planner may move
    sim.advance(0.0)
    sim._observe()
    assert sim.path_error() == pytest.approx(0.15, abs=0.01)
    t, back_at = 0.0, None
    errors, progress = [], []
    while t < 6.0:
        t += 0.008
        sim.advance(t)
        sim.forwarded(t, sim.robot_command())
        errors.append(sim.path_error())
        progress.append(sim.here)
        if back_at is None and sim.path_error() < 0.075:
            back_at = t
    assert back_at is not None and back_at < 2.0
    settled = np.array(errors[int(3.0 / 0.008) :])
    assert settled.max() < 0.01  # on the path
    speed = (progress[-1] - progress[int(3.0 / 0.008)]) / 3.0
    assert speed == pytest.approx(sim.cfg.planner_speed, rel=0.2)  # along it


def test_planner_is_still_without_the_movement_enable() -> None:
    """The planner commands nothing while Bm is released (before the operator presses it)."""
    sim = cl.ClosedLoopAnbot("exp2", 0)
    assert sim.switches() == (0, 0)
    assert np.array_equal(sim.robot_command(), np.zeros(6))


def test_operator_in_control_follows_the_exp2_deviation() -> None:
    """Forwarding only the operator's admittance command, the nozzle leaves the 0.075 m
    boundary in section 1 as in the open-loop exp2 (offset 0.15 m there)."""
    sim = cl.ClosedLoopAnbot("exp2", 0)
    t, worst = 0.0, 0.0
    while sim.here < 0.5:
        t += 0.008
        sim.advance(t)
        sim.forwarded(t, sim.human_command())
        worst = max(worst, sim.path_error())
        assert t < 20.0
    assert 0.12 < worst < 0.18


def test_closed_loop_exp2_in_process() -> None:
    """Under the closed-loop case study (C4 + 2 s dwell) the robot takes control in section 1,
    its planner brings the nozzle back inside 0.075 m, control returns to the human; the
    model's changes are at least the dwell apart, and the robot holds control for less time
    than in the open-loop exp2 (37.9 s, bags/anbot_exp2.expect.yaml)."""
    ticks = loop_run(CLOSED)
    ch = changes(ticks)
    assert ch[0].authority == "HUMAN"  # the gate hands over at the switch press
    first = ch[1]
    assert first.authority == "ROBOT" and first.progress < SECTION_1_END
    back = ch[2]
    assert back.authority == "HUMAN"
    led = [x for x in ticks if first.t <= x.t < back.t]
    assert min(x.path_error for x in led) < 0.075  # brought back inside the boundary
    model = ch[1:-1]  # without the gate's grant at the start and its drop at the end
    gaps = np.diff([x.t for x in model])
    assert gaps.min() >= 2.0 - 1e-9
    robot_time = sum(0.1 for x in ticks if x.authority == "ROBOT" and x.t >= ch[0].t)
    assert robot_time < 37.9
    assert len(model) <= 24  # bounded: the dwell caps it at one change per 2 s


def test_without_dwell_the_closed_loop_chatters() -> None:
    """The same loop under the printed C4 (no dwell) changes source within 0.5 s: why the
    closed-loop cell needs one."""
    ch = changes(loop_run(C4))
    gaps = np.diff([x.t for x in ch[1:-1]])
    assert gaps.min() < 0.5


@pytest.mark.parametrize("point", [(0.2, 1.2), (1.0, 0.6), (0.6, 0.9), (1.5, 2.0), (-0.3, 0.1)])
def test_aim_pose_is_the_open_loop_simulators(point: tuple[float, float]) -> None:
    """The per-step aim pose, written out for speed, is the open-loop simulator's exactly."""
    cfg = cl.ClosedLoopConfig()
    p = np.array(point)
    np.testing.assert_array_equal(cl.aim_pose(p, cfg), cl._aim_pose_reference(p, cfg))
