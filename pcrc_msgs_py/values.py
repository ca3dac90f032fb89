"""Domain values carried by standard messages, and their converters.

pcrc's numeric streams (signals, performance, confidence, control value) travel as
``sensor_msgs/JointState``: stamped, numeric, any length, readable with ``topic echo``:
``name[i]`` names the value in ``position[i]``. Driver inputs are decoded into small frozen
values here, validated once (NaN, wrong sizes, bad stamps are rejected with a reason).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState, Joy, Range

from pcrc_msgs_py.errors import MessageError

__all__ = [
    "MAX_STAMP_NS",
    "MAX_STAMP_S",
    "MAX_WIRE_FLOAT",
    "MAX_WIRE_INT",
    "JointPositions",
    "NamedValues",
    "NamedValuesEncoder",
    "Pose",
    "Twist2",
    "decode_joint_state",
    "decode_joy",
    "decode_named_values",
    "force_from_fields",
    "from_named_values",
    "joint_positions",
    "joy_buttons",
    "ns_to_stamp",
    "odometry_velocity",
    "pose_from_fields",
    "pose_from_msg",
    "range_value",
    "stamp_to_ns",
    "to_named_values",
    "wrench_force",
]

_NS = 1_000_000_000

#: the range every number from the wire is checked against before arithmetic: integer
#: nanoseconds, sequence numbers and epochs fit a signed 64-bit integer (what rmw, rosbag2 and
#: the CDR readers hold them in); a time in seconds stays below the same bound
MAX_WIRE_INT = 2**63 - 1
MAX_STAMP_NS = MAX_WIRE_INT
MAX_STAMP_S = MAX_STAMP_NS / _NS
#: the largest magnitude a float from the wire may have (positions, forces, named values)
MAX_WIRE_FLOAT = 1e150


def stamp_to_ns(stamp: TimeMsg) -> int:
    """A header stamp in integer nanoseconds."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> TimeMsg:
    """Integer nanoseconds as a header stamp (rejects negative times)."""
    if ns < 0:
        raise MessageError("negative_stamp", f"{ns} ns")
    return TimeMsg(sec=ns // _NS, nanosec=ns % _NS)


def _check_stamp(ns: int) -> int:
    if ns <= 0:
        raise MessageError("zero_or_negative_stamp", f"stamp {ns} ns")
    return ns


def _finite(values: Sequence[float], what: str) -> None:
    """Every value finite and within +-MAX_WIRE_FLOAT (so squares and sums of a few stay
    finite in the arithmetic after: a 1e300 N force made |F| overflow to inf)."""
    if all(map(math.isfinite, values)) and max(map(abs, values), default=0.0) <= MAX_WIRE_FLOAT:
        return  # the common case, without a Python loop
    for i, v in enumerate(values):
        if not math.isfinite(v):
            raise MessageError("non_finite", f"{what}[{i}] = {v}")
        if abs(v) > MAX_WIRE_FLOAT:
            raise MessageError("out_of_range", f"{what}[{i}] = {v}")


@dataclass(frozen=True, slots=True)
class NamedValues:
    """Stamped named numbers (signals, performance, confidence, control value)."""

    stamp_ns: int
    names: tuple[str, ...]
    values: tuple[float, ...]
    rates: tuple[float, ...] = ()
    flags: tuple[float, ...] = ()
    frame: str = ""

    def as_dict(self) -> dict[str, float]:
        """name -> value."""
        return dict(zip(self.names, self.values, strict=True))


def to_named_values(v: NamedValues) -> JointState:
    """Encode as JointState (position = values, velocity = rates, effort = flags)."""
    msg = JointState()
    msg.header.stamp = ns_to_stamp(v.stamp_ns)
    msg.header.frame_id = v.frame
    msg.name = list(v.names)
    # array('d', ...) converts to float as the setters would, which then check only the type
    # code; a new JointState's velocity and effort are empty already
    msg.position = array("d", v.values)
    if v.rates:
        msg.velocity = array("d", v.rates)
    if v.flags:
        msg.effort = array("d", v.flags)
    return msg


class NamedValuesEncoder:
    """Encodes named values with fixed names into one reused JointState, the same message
    :func:`to_named_values` builds: a publisher serialises at ``publish``, so re-using the
    message saves rebuilding (and re-checking) the names on every tick."""

    def __init__(self, names: Sequence[str], frame: str = "") -> None:
        self.msg = JointState()
        self.msg.name = list(names)
        self.msg.header.frame_id = frame
        self._flags: tuple[float, ...] | None = None
        self._no_rates = True  # a new JointState's velocity is empty

    def encode(
        self,
        stamp_ns: int,
        values: Sequence[float],
        rates: Sequence[float] = (),
        flags: tuple[float, ...] = (),
    ) -> JointState:
        """The message for one sample (valid until the next call)."""
        if stamp_ns < 0:
            raise MessageError("negative_stamp", f"{stamp_ns} ns")
        m = self.msg
        st = m.header.stamp
        st.sec = stamp_ns // _NS
        st.nanosec = stamp_ns % _NS
        # array('d', ...) converts to float as the setter would, and the setter then only checks
        # the type code instead of every element
        m.position = array("d", values)
        if rates or not self._no_rates:
            m.velocity = array("d", rates)
            self._no_rates = not rates
        if flags != self._flags:
            m.effort = array("d", flags)
            self._flags = flags
        return m


def checked_named_values(
    stamp_ns: int,
    names: tuple[str, ...],
    values: tuple[float, ...],
    rates: tuple[float, ...],
    flags: tuple[float, ...],
    frame: str,
    *,
    unique: bool | None = None,
) -> NamedValues:
    """The named-values contract's checks, in their order (sizes, duplicate names, finite
    values, the stamp), shared by the message-object and the CDR decoders; ``unique`` says
    whether the names are distinct when the caller knows already."""
    n = len(names)
    if n != len(values):
        raise MessageError("size_mismatch", f"{n} names, {len(values)} values")
    if not (unique if unique is not None else len(set(names)) == n):
        raise MessageError("duplicate_name", ", ".join(names))
    for extra, what in ((rates, "velocity"), (flags, "effort")):
        if extra and len(extra) != n:
            raise MessageError("size_mismatch", f"{what} has {len(extra)} entries")
    _finite(values, "position")
    if rates:
        _finite(rates, "velocity")
    if flags:
        _finite(flags, "effort")
    return NamedValues(_check_stamp(stamp_ns), names, values, rates, flags, frame)


def from_named_values(msg: JointState) -> NamedValues:
    """Decode and validate a named-values JointState."""
    # rosidl fields are typed by their setters: names are str, the arrays hold floats
    velocity = msg.velocity
    effort = msg.effort
    header = msg.header
    stamp = header.stamp
    return checked_named_values(
        stamp.sec * _NS + stamp.nanosec,
        tuple(msg.name),
        tuple(msg.position),
        tuple(velocity) if velocity else (),
        tuple(effort) if effort else (),
        header.frame_id,
    )


def decode_named_values(msg: JointState) -> tuple[int, NamedValues]:
    """(stamp ns, named values): the contract decoder of pcrc's numeric streams."""
    v = from_named_values(msg)
    return v.stamp_ns, v


@dataclass(frozen=True, slots=True)
class JointPositions:
    """A driver's joint positions by name (``joint_states``)."""

    names: tuple[str, ...]
    position: tuple[float, ...]

    def select(self, joints: Sequence[str]) -> np.ndarray:
        """Positions in the order of ``joints``; rejects a missing joint or a non-finite one."""
        index = {n: i for i, n in enumerate(self.names)}
        missing = [j for j in joints if j not in index]
        if missing:
            raise MessageError("missing_joint", ", ".join(missing))
        q = np.array([self.position[index[j]] for j in joints], dtype=float)
        _finite(q.tolist(), "position")
        return q


def decode_joint_state(msg: JointState) -> tuple[int, JointPositions]:
    """(stamp ns, joint positions by name) from a driver's JointState."""
    names = tuple(msg.name)
    pos = tuple(msg.position)
    if len(names) != len(pos):
        raise MessageError("size_mismatch", f"{len(names)} names, {len(pos)} positions")
    return _check_stamp(stamp_to_ns(msg.header.stamp)), JointPositions(names, pos)


def joint_positions(msg: JointState, joints: Sequence[str]) -> tuple[int, np.ndarray]:
    """(stamp ns, positions in the order of ``joints``) from a driver's JointState."""
    names = tuple(msg.name)
    pos = tuple(msg.position)
    if len(names) != len(pos):
        raise MessageError("size_mismatch", f"{len(names)} names, {len(pos)} positions")
    q = JointPositions(names, pos).select(joints)
    return _check_stamp(stamp_to_ns(msg.header.stamp)), q


def wrench_force(msg: WrenchStamped) -> tuple[int, np.ndarray]:
    """(stamp ns, force vector N) from a load cell's WrenchStamped."""
    f = msg.wrench.force
    return force_from_fields(stamp_to_ns(msg.header.stamp), (f.x, f.y, f.z))


def force_from_fields(stamp_ns: int, force: Sequence[float]) -> tuple[int, np.ndarray]:
    """:func:`wrench_force` of the fields read from a message (a replay's decoder): every
    component finite and within `MAX_WIRE_FLOAT` (``non_finite``, ``out_of_range``), then the
    stamp (``zero_or_negative_stamp``)."""
    v = np.array(force, dtype=float)
    _finite(v.tolist(), "force")
    return _check_stamp(stamp_ns), v


@dataclass(frozen=True, slots=True)
class Pose:
    """A position (m) and unit quaternion (x, y, z, w)."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


def pose_from_msg(msg: PoseStamped) -> tuple[int, Pose]:
    """(stamp ns, pose) from a PoseStamped; rejects a non-unit quaternion."""
    p, o = msg.pose.position, msg.pose.orientation
    return pose_from_fields(stamp_to_ns(msg.header.stamp), (p.x, p.y, p.z), (o.x, o.y, o.z, o.w))


def pose_from_fields(
    stamp_ns: int, position: Sequence[float], orientation: Sequence[float]
) -> tuple[int, Pose]:
    """:func:`pose_from_msg` of the fields read from a message (a replay's decoder): position
    and quaternion finite and within `MAX_WIRE_FLOAT`, the quaternion unit within 1e-3
    (``bad_quaternion``), then the stamp."""
    x, y, z = position
    qx, qy, qz, qw = orientation
    pos = (float(x), float(y), float(z))
    quat = (float(qx), float(qy), float(qz), float(qw))
    _finite(pos + quat, "pose")
    norm = math.sqrt(sum(q * q for q in quat))
    if abs(norm - 1.0) > 1e-3:
        raise MessageError("bad_quaternion", f"|q| = {norm:.4f}")
    return _check_stamp(stamp_ns), Pose(pos, quat)


def joy_buttons(msg: Joy) -> tuple[int, tuple[int, ...], tuple[float, ...]]:
    """(stamp ns, buttons, axes) from a Joy message."""
    axes = tuple(float(a) for a in msg.axes)
    _finite(axes, "axes")
    return _check_stamp(stamp_to_ns(msg.header.stamp)), tuple(int(b) for b in msg.buttons), axes


def decode_joy(msg: Joy) -> tuple[int, tuple[int, ...]]:
    """(stamp ns, buttons) from a Joy message (axes checked, not returned)."""
    stamp, buttons, _ = joy_buttons(msg)
    return stamp, buttons


@dataclass(frozen=True, slots=True)
class Twist2:
    """Planar velocity (m/s) from odometry."""

    vx: float
    vy: float


def odometry_velocity(msg: Odometry) -> tuple[int, Twist2]:
    """(stamp ns, planar velocity) from Odometry (twist in the child frame)."""
    t = msg.twist.twist.linear
    vals = (float(t.x), float(t.y))
    _finite(vals, "twist")
    return _check_stamp(stamp_to_ns(msg.header.stamp)), Twist2(*vals)


def range_value(msg: Range) -> tuple[int, float]:
    """(stamp ns, range m); out-of-limits readings clamp to the sensor's limits as REP 117 says
    only for +-inf; NaN is rejected."""
    r = float(msg.range)
    if math.isnan(r):
        raise MessageError("non_finite", "range = nan")
    if math.isinf(r):  # REP 117: +inf = nothing within max range, -inf = closer than min
        r = float(msg.max_range) if r > 0 else float(msg.min_range)
    return _check_stamp(stamp_to_ns(msg.header.stamp)), r
