"""The UR driver profile, live: the closed-loop cell (plus the manipulability and force
extractors) started with ``config/drivers/ur_robot_driver.yaml`` against a simulated UR driver
that publishes exactly the driver's names, types and frames (``/joint_states``,
``/tcp_pose_broadcaster/pose`` in 'base', ``/force_torque_sensor_broadcaster/wrench``, wall-clock
stamps, no ``/clock``) and a switch relay on ``switches``: the chain produces authority, the
extractors read the driver's topics through the profile's frames, and the mux output reaches
``/forward_velocity_controller/commands``."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py import drivers
from pcrc_msgs_py.authority import AuthorityConsumer
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_nodes.core.observe.blasting import blasting_point, pose_from_xyz_quat
from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, quat_xyzw_from_matrix
from pcrc_nodes.core.sim.anbot import EXPECTED_LOOP, WALL, arm
from pcrc_nodes.core.sim.closed_loop import ClosedLoopConfig, aim_pose
from pcrc_nodes.launch.cell import NodeSpec, load_cell
from pcrc_nodes.launch.driver import apply_driver, load_driver
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.common import steady_ns
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector

pytestmark = [pytest.mark.dds, pytest.mark.slow]

OPERATOR = [0.01, -0.02, 0.03, 0.0, 0.0, 0.005]  # rad/s: distinct from the planner and a stop
PLANNER = [-0.01, 0.02, -0.03, 0.0, 0.0, -0.005]
EXTRA = [
    NodeSpec(name="manipulability", executable="pcrc-manipulability", case_study=False),
    NodeSpec(name="force", executable="pcrc-force", case_study=False),
]


def test_closed_loop_cell_with_the_ur_profile_against_a_simulated_driver(tmp_path: Path) -> None:
    """Authority HUMAN once the switch relay reports a release then a press; the operator's
    command arrives unchanged on /forward_velocity_controller/commands (before it only stops
    and, under the fail-safe ROBOT, the planner's);
    manipulability, force and path error on pcrc/signals are those of the wall-frame pose."""
    cell, path = load_cell("anbot_closed_loop")
    profile, _ = load_driver("ur_robot_driver")
    cell = apply_driver(cell.model_copy(update={"nodes": [*cell.nodes, *EXTRA]}), profile)
    ns = cell.namespace
    base = pose_from_xyz_quat(profile.nodes["pcrc-blasting"].parameters["base_pose"])  # type: ignore[arg-type]
    robot = arm()
    aim = EXPECTED_LOOP.at(0.4)  # on the expected loop, section 1
    q = robot.ik(
        aim_pose(aim, ClosedLoopConfig()), np.array([-0.218, -1.08, 1.742, -0.661, 1.353, -3.142])
    ).q
    T_wall_nozzle = robot.fk(q)
    T_base_tcp = np.linalg.inv(base) @ T_wall_nozzle
    b = blasting_point(T_wall_nozzle[:3, 3], T_wall_nozzle[:3, 2], WALL)
    assert b is not None
    want_error = EXPECTED_LOOP.distance(b)
    force = np.array([3.0, -4.0, 12.0])  # |F| = 13 N
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            node = col.node
            stream = qos_profile(QosKind.STREAM)
            js = node.create_publisher(JointState, "/joint_states", stream)
            pose = node.create_publisher(PoseStamped, "/tcp_pose_broadcaster/pose", stream)
            wrench = node.create_publisher(
                WrenchStamped, "/force_torque_sensor_broadcaster/wrench", stream
            )
            joy = node.create_publisher(Joy, f"{ns}/switches", stream)
            cmd = {
                name: node.create_publisher(Float64MultiArray, f"{ns}/commands/{name}", stream)
                for name in ("operator", "planner")
            }
            out: list[tuple[int, list[float]]] = []
            signals: dict[str, float] = {}
            auth: list[str] = []
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=500_000_000)
            node.create_subscription(
                Float64MultiArray,
                "/forward_velocity_controller/commands",
                lambda m: out.append((steady_ns(), list(m.data))),
                qos_profile(QosKind.SENSOR),
            )
            node.create_subscription(
                JointState,
                f"{ns}/pcrc/signals",
                lambda m: signals.update(zip(m.name, m.position, strict=True)),
                stream,
            )

            reasons: list[str] = []

            def on_authority(arr: DiagnosticArray) -> None:
                m = consumer.offer(arr, steady_ns())
                if m is not None:
                    auth.append("ROBOT" if m.robot_in_control else "HUMAN")
                    reasons.append(m.reason)

            node.create_subscription(
                DiagnosticArray,
                f"{ns}/pcrc/authority",
                on_authority,
                qos_profile(QosKind.LATCHED),
            )
            pressed = [False]

            def drive() -> None:  # the simulated UR driver at 50 Hz, stamped by its own clock
                now = node.get_clock().now().nanoseconds
                js.publish(drivers.joint_state_msg(now, JOINT_NAMES, q, [0.0] * 6))
                quat = quat_xyzw_from_matrix(T_base_tcp[:3, :3])
                pose.publish(drivers.pose_msg(now, "base", T_base_tcp[:3, 3], quat))
                wrench.publish(drivers.wrench_msg(now, "tool0_controller", force))
                sw = [1, 1] if pressed[0] else [0, 0]
                joy.publish(drivers.joy_msg(now, drivers.switch_buttons(sw)))

            def commands() -> None:  # the lab's two command sources at 125 Hz
                cmd["operator"].publish(Float64MultiArray(data=OPERATOR))
                cmd["planner"].publish(Float64MultiArray(data=PLANNER))

            node.create_timer(0.02, drive)
            node.create_timer(0.008, commands)
            ready = ChainReadiness.for_cell(node, cell)
            sup.start()
            try:
                names = {n.name for n in cell.nodes}

                def up() -> bool:
                    sup.poll()
                    return (
                        ready.ready()
                        and names <= set(node.get_node_names())
                        and node.count_subscribers(f"{ns}/commands/operator") > 0
                        and bool(out)
                        # the gate waits only for the switch: every input is fresh, so the press
                        # below arms it (a press while an input is still starting up would be
                        # disarmed by that input's stale latch, as on a real pendant)
                        and bool(reasons)
                        and reasons[-1] == "enabling switch released"
                    )

                assert col.spin_until(up, 90.0), f"cell not up: {ready.pending()}; logs {tmp_path}"
                # hold the switch released past the arbiter's min_release (0.1 s and two
                # messages), as an operator does: a shorter release does not arm it (the
                # hostile-input rule), and the press below would then be ignored for good
                released_at = steady_ns()
                assert col.spin_until(lambda: steady_ns() - released_at > 300_000_000, 2.0)
                assert reasons[-1] == "enabling switch released", reasons[-3:]
                assert auth and auth[-1] == "ROBOT"  # fail-safe start: the switch not pressed yet
                # under the fail-safe ROBOT: stops, then the planner's command, never the operator's
                assert all(d in (PLANNER, [0.0] * 6) for _, d in out), out[-3:]
                pressed[0] = True  # the relay reports Bm and Bb in the middle position

                def human() -> bool:
                    sup.poll()
                    return bool(auth) and auth[-1] == "HUMAN"

                assert col.spin_until(human, 30.0), f"no HUMAN authority: {reasons[-3:]}"
                t_human = steady_ns()

                def forwarded() -> bool:
                    sup.poll()
                    return any(t > t_human and d == OPERATOR for t, d in out)

                assert col.spin_until(forwarded, 10.0), out[-3:]
                col.spin_until(lambda: False, 0.5)
            finally:
                codes = sup.stop()
    # after the switch to HUMAN and its 0.2 s hold: never the planner
    after = [d for t, d in out if t > t_human + 300_000_000]
    assert after and all(d in (OPERATOR, [0.0] * 6) for d in after)
    assert signals["manipulability"] == pytest.approx(robot.manipulability(q), rel=1e-9)
    assert signals["force"] == pytest.approx(13.0, rel=1e-9)
    assert signals["path_error"] == pytest.approx(want_error, abs=1e-9)
    print(
        f"UR profile: HUMAN and the operator forwarded on /forward_velocity_controller/commands"
        f" ({sum(d == OPERATOR for _, d in out)} operator, {sum(d == PLANNER for _, d in out)}"
        f" planner before the grant, {sum(d == [0.0] * 6 for _, d in out)} stops); path error {signals['path_error']:.2e} m from the base-frame pose (wall"
        f" frame {want_error:.2e}); exit codes {codes}"
    )
