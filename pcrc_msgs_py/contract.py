"""The topic table: every topic pcrc reads or writes, with type, QoS, rate, units and roles.

Topic names are relative (no leading slash) so a cell's namespace (``--ros-args -r __ns:=/cell1``)
moves the whole graph; ``/diagnostics`` and ``/clock`` stay global as in every ROS 2 system.
The manual's topic reference (docs/reference/topics.md) is generated from this module
(``python -m pcrc_nodes.tools.docgen``; ``python -m pcrc_msgs_py.contract`` prints the table).
"""

from __future__ import annotations

from collections.abc import Callable
from enum import StrEnum
from typing import Any, NamedTuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState, Joy, Range
from std_msgs.msg import Bool, Float64MultiArray

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.cdr.joint_state import decode_joint_state_cdr, decode_named_values_cdr
from pcrc_msgs_py.grip import frame_from_image
from pcrc_msgs_py.share import share_from_diagnostic_array
from pcrc_msgs_py.values import (
    decode_joint_state,
    decode_joy,
    decode_named_values,
    odometry_velocity,
    pose_from_msg,
    range_value,
    wrench_force,
)

__all__ = [
    "MATCHED_KEY",
    "TOPICS",
    "Decoder",
    "QosKind",
    "RawDecoder",
    "Topic",
    "markdown_table",
    "qos_profile",
    "topic",
]

#: Diagnostics key prefix for a publisher's matched subscriptions (``matched:<resolved topic>``):
#: each node reports them on ``/diagnostics``, and the launcher's readiness reads them.
MATCHED_KEY = "matched:"
#: A contract decoder: message -> (stamp ns, domain value); raises MessageError with a reason.
Decoder = Callable[[Any], tuple[int, Any]]
#: A raw decoder: serialized CDR bytes -> the same (stamp ns, domain value) as the topic's
#: decoder gives for the deserialized message, or a MessageError (malformed bytes included).
RawDecoder = Callable[[bytes], tuple[int, Any]]


class QosKind(StrEnum):
    """The QoS classes pcrc uses."""

    #: reliable, keep last 1000: driver inputs and pcrc's own streams (deep enough that a
    #: briefly starved reader loses nothing, even in a replay at many times real time)
    STREAM = "reliable, keep-last 1000"
    #: reliable + transient-local, keep last 1: late joiners learn the current state at once
    LATCHED = "reliable, transient-local, keep-last 1"
    #: best effort, keep last 5: high-rate sensor frames where the newest matters
    SENSOR = "best-effort, keep-last 5"


def qos_profile(kind: QosKind) -> QoSProfile:
    """The rclpy QoS profile of a QoS class."""
    if kind is QosKind.LATCHED:
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
    if kind is QosKind.SENSOR:
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT
        )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE
    )


class Topic(NamedTuple):
    """One row of the contract, bound to its message class and decoder."""

    name: str
    type: str
    qos: QosKind
    rate: str
    units: str
    producer: str
    consumers: str
    meaning: str
    #: the rclpy message class of ``type``
    msg_type: Any = None
    #: message -> (stamp ns, domain value), or None for unstamped topics
    decode: Decoder | None = None
    #: one stamp-ordered stream per topic (False: several publishers share the topic, each
    #: stamp-ordered per name, e.g. the trackers on ``pcrc/performance``)
    ordered: bool = True
    #: ``decode`` straight from the serialized bytes (a raw subscription), or None
    raw_decode: RawDecoder | None = None


def _authority(msg: DiagnosticArray) -> tuple[int, Any]:
    a = from_diagnostic_array(msg)
    return a.stamp_ns, a


def _share(msg: DiagnosticArray) -> tuple[int, Any]:
    m = share_from_diagnostic_array(msg)
    return m.stamp_ns, m


TOPICS: dict[str, Topic] = {
    t.name: t
    for t in (
        # ---- inputs, as real drivers publish them ----
        Topic(
            "joint_states",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "125 Hz (UR-10), 100 Hz (Jexo)",
            "rad, rad/s",
            "UR driver / sim / Jexo sim",
            "manipulability_extractor, pcrc view",
            "robot joint positions: the UR-10's (names shoulder_pan_joint ... wrist_3_joint, any"
            " order), or in the Jexo cell the exoskeleton's (jexo_shoulder_pan, jexo_shoulder_tilt,"
            " jexo_elbow: config/urdf/jexo.urdf)",
            msg_type=JointState,
            decode=decode_joint_state,
            raw_decode=decode_joint_state_cdr,
        ),
        Topic(
            "handlebar/wrench",
            "geometry_msgs/msg/WrenchStamped",
            QosKind.STREAM,
            "100 Hz",
            "N, N m",
            "load cell / sim",
            "force_extractor",
            "operator force on the handlebar; |force| is the force observation",
            msg_type=WrenchStamped,
            decode=wrench_force,
        ),
        Topic(
            "nozzle/pose",
            "geometry_msgs/msg/PoseStamped",
            QosKind.STREAM,
            "50 Hz",
            "m, quaternion",
            "robot driver / sim",
            "blasting_extractor",
            "nozzle pose in the wall frame; the nozzle axis is the pose's +z",
            msg_type=PoseStamped,
            decode=pose_from_msg,
        ),
        Topic(
            "switches",
            "sensor_msgs/msg/Joy",
            QosKind.STREAM,
            "20 Hz",
            "buttons 0/1, axes",
            "enabling-switch I/O / sim",
            "switch_extractor",
            "3-position enabling switches Bm, Bb (mapping in the switch node's parameters)",
            msg_type=Joy,
            decode=decode_joy,
        ),
        Topic(
            "hoist/odom",
            "nav_msgs/msg/Odometry",
            QosKind.STREAM,
            "50 Hz",
            "m, m/s",
            "hoist base / sim",
            "hoist_extractor",
            "hoist odometry: speed and acceleration",
            msg_type=Odometry,
            decode=odometry_velocity,
        ),
        Topic(
            "hoist/range_left",
            "sensor_msgs/msg/Range",
            QosKind.STREAM,
            "20 Hz",
            "m",
            "leg range sensor / sim",
            "hoist_extractor",
            "left leg to nearest wall",
            msg_type=Range,
            decode=range_value,
        ),
        Topic(
            "hoist/range_right",
            "sensor_msgs/msg/Range",
            QosKind.STREAM,
            "20 Hz",
            "m",
            "leg range sensor / sim",
            "hoist_extractor",
            "right leg to nearest wall",
            msg_type=Range,
            decode=range_value,
        ),
        Topic(
            "hoist/impact",
            "sensor_msgs/msg/Joy",
            QosKind.STREAM,
            "20 Hz",
            "buttons[0] 0/1",
            "bumper I/O / sim",
            "hoist_extractor",
            "impact sensor (digital input 0)",
            msg_type=Joy,
            decode=decode_joy,
        ),
        Topic(
            "hoist/handle_wrench",
            "geometry_msgs/msg/WrenchStamped",
            QosKind.STREAM,
            "50 Hz",
            "N",
            "handlebar load cell / sim",
            "hoist_extractor",
            "operator force on the hoist handlebar",
            msg_type=WrenchStamped,
            decode=wrench_force,
        ),
        # ---- pcrc's own streams ----
        Topic(
            "pcrc/signals",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "input rate",
            "per signal (see config)",
            "extractors, teleop sim",
            "performance_tracker",
            "model signals: name[i] = signal name, position[i] = value, stamp = source stamp",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
            ordered=False,
        ),
        Topic(
            "pcrc/performance",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "10 Hz",
            "phi in [0, 1]",
            "performance_tracker (one per component)",
            "confidence_aggregator",
            "name[0] = component, position[0] = phi, velocity[0] = flow this tick,"
            " effort[0] = 1 if any term enabled",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
            ordered=False,
        ),
        Topic(
            "pcrc/confidence",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "10 Hz",
            "C in [0, 1]",
            "confidence_aggregator",
            "role_change_arbiter",
            "name = ['C', 'phi.<component>'...], position = values",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "pcrc/control_value",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "10 Hz",
            "Omega and terms",
            "role_change_arbiter",
            "reports, echo",
            "name = C, C_bar, C_dot_bar, C_ddot_bar, omega1, omega2, omega3, Omega",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "pcrc/authority",
            "diagnostic_msgs/msg/DiagnosticArray",
            QosKind.LATCHED,
            "10 Hz + on change",
            "HUMAN / ROBOT",
            "role_change_arbiter",
            "robot driver, command mux",
            "status[0]: message = HUMAN|ROBOT, hardware_id = source node,"
            " values seq, Omega, reason",
            msg_type=DiagnosticArray,
            decode=_authority,
        ),
        Topic(
            "pcrc/robot_in_control",
            "std_msgs/msg/Bool",
            QosKind.LATCHED,
            "10 Hz + on change",
            "bool",
            "role_change_arbiter",
            "twist_mux-style lock",
            "true while the robot holds control (a mux lock input)",
            msg_type=Bool,
        ),
        Topic(
            "pcrc/robot_share",
            "diagnostic_msgs/msg/DiagnosticArray",
            QosKind.LATCHED,
            "with each pcrc/authority message",
            "alpha [0, 1], g (0, 1]",
            "role_change_arbiter",
            "command mux (blend, scale)",
            "status[0]: message = alpha, hardware_id = source node, values seq (the authority's),"
            " alpha, scale (g), authority, epoch, sig (signed like pcrc/authority)",
            msg_type=DiagnosticArray,
            decode=_share,
        ),
        Topic(
            "pcrc/shared_control",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "with each pcrc/authority message",
            "1",
            "role_change_arbiter",
            "admittance drivers (closed-loop UR-10, Jexo), plots",
            "name = [alpha, scale, damping_gain]: pcrc/robot_share's alpha and g as numbers, and"
            " 1 / g, the factor an admittance driver multiplies its damping by (1 = today's;"
            " more = more resistance as confidence falls); unsigned: a mux reads pcrc/robot_share",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "/diagnostics",
            "diagnostic_msgs/msg/DiagnosticArray",
            QosKind.STREAM,
            "1 Hz",
            "counters",
            "every pcrc node",
            "operators, echo",
            "per-node health: accepted/rejected counts, staleness, state",
            msg_type=DiagnosticArray,
            ordered=False,
        ),
        Topic(
            "/clock",
            "rosgraph_msgs/msg/Clock",
            QosKind.STREAM,
            "sim rate",
            "s",
            "sim / bag play --clock",
            "every node with use_sim_time",
            "simulated time",
            msg_type=Clock,
        ),
        # ---- commands: candidates and the mux output (closed-loop ANBOT, UR driver) ----
        Topic(
            "commands/operator",
            "std_msgs/msg/Float64MultiArray",
            QosKind.STREAM,
            "125 Hz",
            "rad/s",
            "closed-loop sim (admittance)",
            "command mux (role HUMAN)",
            "the operator's admittance command v = F / damping as 6 UR-10 joint velocities",
            msg_type=Float64MultiArray,  # unstamped: the mux judges arrival time
        ),
        Topic(
            "commands/planner",
            "std_msgs/msg/Float64MultiArray",
            QosKind.STREAM,
            "125 Hz",
            "rad/s",
            "closed-loop sim (path planner)",
            "command mux (role ROBOT)",
            "the path follower's command back onto and along the expected path, 6 joint"
            " velocities (zero while Bm is released)",
            msg_type=Float64MultiArray,  # unstamped: the mux judges arrival time
        ),
        Topic(
            "forward_velocity_controller/commands",
            "std_msgs/msg/Float64MultiArray",
            QosKind.STREAM,
            "125 Hz",
            "rad/s",
            "command mux",
            "UR driver (ros2_control) / closed-loop sim",
            "the forwarded command or a stop (zeros): the only command the robot executes",
            msg_type=Float64MultiArray,  # unstamped: the mux judges arrival time
        ),
        # ---- grip perception (thesis ch. 3; layout and fields in pcrc_msgs_py/grip.py) ----
        Topic(
            "grip/frame",
            "sensor_msgs/msg/Image",
            QosKind.SENSOR,
            "50 Hz",
            "raw P 0..127",
            "grip_publisher",
            "orientation_node",
            "TMMAS 10x16 mono8: rows along the bar, columns around it, column 1 on mark 1",
            msg_type=Image,
            decode=frame_from_image,
        ),
        Topic(
            "grip/sum",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "50 Hz",
            "P sums, count, 0/1",
            "grip_publisher",
            "reaction_node",
            "name = F_G (tared sum), F_G_raw, cells_over_25, grasped, sensor_ok (0: dead sensor,"
            " grasped 0)",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "grip/tare_sum",
            "sensor_msgs/msg/JointState",
            QosKind.LATCHED,
            "on tare",
            "P sum, frames",
            "grip_publisher",
            "orientation_node",
            "name = tare_sum (unloaded bar), frames averaged; frame_id = service, file or auto",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "grip/orientation",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "50 Hz while grasped",
            "mark, deg, probability",
            "orientation_node",
            "reports, echo",
            "name = position (1..17), angle_deg, confidence, p1..p17",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "grip/reaction",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "per event",
            "s, %",
            "reaction_node",
            "reports, echo",
            "frame_id = kind; name = kind (+1 unexpected, -1 human), lead_s, increase_pct,"
            " baseline, peak, has_force",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        # ---- the Jexo exoskeleton cell (an extension beyond the thesis; docs/guides/exoskeleton.md) ----
        Topic(
            "jexo/laser/pose",
            "geometry_msgs/msg/PoseStamped",
            QosKind.STREAM,
            "100 Hz",
            "m",
            "exoskeleton driver / jexo_simulator",
            "jexo_assist",
            "laser (blasting) point on the wall, frame wall, z = 0",
            msg_type=PoseStamped,
            decode=pose_from_msg,
        ),
        Topic(
            "jexo/grip/raw",
            "sensor_msgs/msg/Image",
            QosKind.SENSOR,
            "50 Hz",
            "raw P 0..127",
            "TMMAS driver / jexo_simulator",
            "jexo_assist",
            "TMMAS 10x16 mono8 frames as the hardware driver delivers them (layout of grip/frame)",
            msg_type=Image,
            decode=frame_from_image,
        ),
        Topic(
            "jexo/guidance/robot",
            "std_msgs/msg/Float64MultiArray",
            QosKind.SENSOR,
            "100 Hz while ROBOT",
            "N",
            "jexo_assist",
            "pcrc-mux (ROBOT source)",
            "guidance force F_R = [Fx, Fy, Fz] by eqs 3.2-3.4 on the locked path",
            msg_type=Float64MultiArray,  # unstamped: the mux judges arrival time
        ),
        Topic(
            "jexo/guidance",
            "std_msgs/msg/Float64MultiArray",
            QosKind.SENSOR,
            "forwarded / 125 Hz stops",
            "N",
            "pcrc-mux",
            "exoskeleton driver / jexo_simulator",
            "the guidance command the exoskeleton applies; all zeros (the mux's stop) = transparent",
            msg_type=Float64MultiArray,  # unstamped: the mux judges arrival time
        ),
        Topic(
            "pcrc/arbiter/authority",
            "diagnostic_msgs/msg/DiagnosticArray",
            QosKind.LATCHED,
            "10 Hz + on change",
            "HUMAN / ROBOT",
            "role_change_arbiter (remapped off pcrc/authority in the Jexo cell)",
            "jexo_assist (the confidence decision of rule A1)",
            "as pcrc/authority: the arbiter's decision, an input of the cell's rules",
            msg_type=DiagnosticArray,
            decode=_authority,
        ),
        Topic(
            "jexo/sim/injected",
            "sensor_msgs/msg/JointState",
            QosKind.STREAM,
            "per event",
            "s, %",
            "jexo_simulator (simulation only: the injected truth)",
            "tests, benchmarks",
            "stamp = event start; frame_id = kind; as grip/reaction: lead_s = injected"
            " t_force - t_grip, increase_pct = injected increase",
            msg_type=JointState,
            decode=decode_named_values,
            raw_decode=decode_named_values_cdr,
        ),
        Topic(
            "jexo/guidance/applied",
            "geometry_msgs/msg/WrenchStamped",
            QosKind.STREAM,
            "100 Hz",
            "N",
            "exoskeleton driver / jexo_simulator",
            "reports, bags",
            "the guidance force F_R actually applied (zero while transparent)",
            msg_type=WrenchStamped,
            decode=wrench_force,
        ),
    )
}


def topic(name: str) -> Topic:
    """The contract row of ``name``; KeyError lists the known topics."""
    try:
        return TOPICS[name]
    except KeyError:
        raise KeyError(f"{name!r} is not in the pcrc contract; known: {sorted(TOPICS)}") from None


def markdown_table() -> str:
    """The contract as a Markdown table."""
    head = "| topic | type | QoS | rate | units | producer | consumers | meaning |"
    rows = [head, "|" + "---|" * 8]
    for t in TOPICS.values():
        rows.append(
            f"| `{t.name}` | `{t.type}` | {t.qos.value} | {t.rate} | {t.units} | {t.producer}"
            f" | {t.consumers} | {t.meaning} |"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    print(markdown_table())
