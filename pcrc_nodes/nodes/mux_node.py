"""command_mux (``pcrc-mux``): forwards commands only from the source whose role holds authority.

Subscribes ``pcrc/authority`` (judged by ``AuthorityConsumer``, whose verdict the core obeys) and N
command topics of one type, each with a role (HUMAN or ROBOT); publishes ``output_topic``: the
authorised source's fresh commands as they arrive, or a stop at ``output_rate`` whenever nothing
may be forwarded. The rules live in :mod:`pcrc_nodes.core.act.mux`; this node converts and publishes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, Unpack

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from pcrc_msgs_py.authority import AuthorityConsumer, AuthorityMsg, KeyFileError, load_key_from
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_msgs_py.errors import MessageError
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    declare,
    run_node,
    steady_ns,
    subscribe,
)
from pcrc_nodes.nodes.mux_shared import MODES, SharedModes, check_mode

__all__ = ["MSG_TYPES", "MuxConfig", "MuxNode", "build_consumer", "main", "offer_authority"]

_NS = 1_000_000_000

#: ``msg_type`` values and their ROS types.
MSG_TYPES: dict[str, Any] = {
    "twist_stamped": TwistStamped,
    "twist": Twist,
    "float64_multi_array": Float64MultiArray,
    "joint_trajectory": JointTrajectory,
}

#: Commands go out reliable, like the topics of ros2_control's controllers and MoveIt Servo.
OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@dataclass(frozen=True, slots=True)
class MuxConfig:
    """The mux's parameters, converted once."""

    msg_type: str
    sources: tuple[MuxSource, ...]
    source_topics: tuple[str, ...]
    output_topic: str
    output_rate: float
    command_timeout: float
    authority_timeout: float
    authority_source: str
    switch_hold: float
    stop_size: int
    joint_names: tuple[str, ...]
    frame_id: str
    joint_states_topic: str
    authority_key_file: str
    #: ``switch`` (today's), ``blend`` or ``scale`` (:mod:`pcrc_nodes.nodes.mux_shared`)
    mode: str
    command_interface: str
    v_max: float
    blend_jump: float

    @property
    def timing(self) -> MuxTiming:
        """The core's time rules in ns."""
        return MuxTiming(
            command_timeout_ns=round(self.command_timeout * _NS),
            authority_timeout_ns=round(self.authority_timeout * _NS),
            switch_hold_ns=round(self.switch_hold * _NS),
            output_period_ns=round(_NS / self.output_rate),
        )


def _strings(node: Node, name: str, description: str) -> tuple[str, ...]:
    """Declare a read-only string-array parameter (default empty) and return its value."""
    desc = ParameterDescriptor(description=description, read_only=True)
    try:
        value = node.declare_parameter(name, Parameter.Type.STRING_ARRAY, desc).value
    except (InvalidParameterTypeException, InvalidParameterValueException) as e:
        raise ConfigError(f"parameter {node.get_fully_qualified_name()}.{name}: {e}") from None
    if value is None:
        return ()
    if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
        raise ConfigError(
            f"parameter {node.get_fully_qualified_name()}.{name}: expected a list of strings,"
            f" got {value!r}"
        )
    return tuple(value)


def parse_sources(
    names: Sequence[str], topics: Sequence[str], roles: Sequence[str]
) -> tuple[MuxSource, ...]:
    """The parallel arrays ``sources`` / ``source_topics`` / ``source_roles`` as sources;
    ValueError names the parameter and the value."""
    if not names:
        raise ConfigError("parameter sources: at least one source is needed, got []")
    if len(topics) != len(names):
        raise ConfigError(
            f"parameter source_topics: {len(topics)} topics {list(topics)} for"
            f" {len(names)} sources {list(names)}"
        )
    if len(roles) != len(names):
        raise ConfigError(
            f"parameter source_roles: {len(roles)} roles {list(roles)} for"
            f" {len(names)} sources {list(names)}"
        )
    known = [a.value for a in Authority]
    out = []
    for name, role in zip(names, roles, strict=True):
        if role not in known:
            raise ConfigError(
                f"parameter source_roles: {role!r} for source {name!r}, expected {known}"
            )
        if not name:
            raise ConfigError(f"parameter sources: empty source name in {list(names)}")
        out.append(MuxSource(name, Authority(role)))
    if len(set(names)) != len(names):
        raise ConfigError(f"parameter sources: names must be unique, got {list(names)}")
    if any(not t for t in topics):
        raise ConfigError(f"parameter source_topics: empty topic name in {list(topics)}")
    return tuple(out)


def build_consumer(
    node: Node, source: str, timeout_s: float, key: bytes | None = None
) -> AuthorityConsumer:
    """The one place the mux's ``AuthorityConsumer`` is built; with ``key`` it accepts only
    messages signed with it (HMAC-SHA256, see ``pcrc_msgs_py.authority``).

    ``source`` '' accepts any arbiter; a relative name is resolved in the mux's namespace."""
    if source and not source.startswith("/"):
        ns = node.get_namespace().rstrip("/")
        source = f"{ns}/{source}"
    return AuthorityConsumer(source=source or None, timeout_ns=round(timeout_s * _NS), key=key)


def offer_authority(
    consumer: AuthorityConsumer,
    mux: CommandMux,
    arr: DiagnosticArray | AuthorityMsg,
    now_ns: int,
    rx_ns: int | None = None,
) -> bool:
    """An authority message (or one already decoded), received at ``rx_ns`` (default
    ``now_ns``) and read at ``now_ns``, through the consumer (its freshness counts from the
    arrival); the mux then obeys the consumer's verdict (accepted or not, the message may have
    changed it: a contradiction is a conflict). True: publish a stop now."""
    mux.refresh(now_ns)  # a lapse before this message is a switch too
    rx = now_ns if rx_ns is None else min(rx_ns, now_ns)
    if isinstance(arr, AuthorityMsg):
        consumer.offer_msg(arr, rx)
    else:
        consumer.offer(arr, rx)
    mux.refresh(now_ns)
    return mux.take_stop()


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def _twist_ok(t: Twist) -> str | None:
    v = (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)
    return None if _finite(v) else "non_finite"


def _check(msg_type: str, stop_size: int) -> Callable[[Any], str | None]:
    """The validity check of one command type: None, or the rejection reason."""
    if msg_type == "twist":
        return _twist_ok
    if msg_type == "twist_stamped":
        return lambda m: _twist_ok(m.twist)

    def array(m: Float64MultiArray) -> str | None:
        if len(m.data) != stop_size:
            return "wrong_size"
        return None if _finite(m.data) else "non_finite"

    def trajectory(m: JointTrajectory) -> str | None:
        n = len(m.joint_names)
        if n == 0 or len(set(m.joint_names)) != n:
            return "bad_joint_names"
        for p in m.points:
            for field in (p.positions, p.velocities, p.accelerations, p.effort):
                if len(field) not in (0, n):
                    return "wrong_size"
                if not _finite(field):
                    return "non_finite"
        return None

    return array if msg_type == "float64_multi_array" else trajectory


def _rejecting(check: Callable[[Any], str | None]) -> Callable[[Any], None]:
    """``check`` as subscribe() takes it: a reason becomes a MessageError (counted there)."""

    def run(msg: Any) -> None:
        reason = check(msg)
        if reason is not None:
            raise MessageError(reason)

    return run


def _joint_state_ok(msg: JointState) -> None:
    if len(msg.name) != len(msg.position) or not _finite(msg.position):
        raise MessageError("bad_message")


class MuxNode(Node):
    """Authority-gated command mux: N sources with roles, one output, a stop when in doubt."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("command_mux", **kwargs)
        msg_type = declare(self, "msg_type", "twist_stamped", f"one of {', '.join(MSG_TYPES)}")
        if msg_type not in MSG_TYPES:
            raise ConfigError(
                f"parameter msg_type: {msg_type!r}, expected one of {list(MSG_TYPES)}"
            )
        names = _strings(self, "sources", "command source names")
        topics = _strings(self, "source_topics", "command topic per source")
        roles = _strings(self, "source_roles", "role per source: HUMAN or ROBOT")
        self.cfg = MuxConfig(
            msg_type=msg_type,
            sources=parse_sources(names, topics, roles),
            source_topics=topics,
            output_topic=declare(self, "output_topic", "cmd_out", "the mux's output topic"),
            output_rate=declare(
                self,
                "output_rate",
                125.0,
                "Hz of stops while nothing may be forwarded",
                low=1.0,
                high=2000.0,
            ),
            command_timeout=declare(
                self,
                "command_timeout",
                0.1,
                "s (steady clock): a source whose newest command is older is stale",
                low=0.001,
                high=60.0,
            ),
            authority_timeout=declare(
                self,
                "authority_timeout",
                0.5,
                "s (steady clock) without an accepted authority message before a stop",
                low=0.01,
                high=60.0,
            ),
            authority_source=declare(
                self, "authority_source", "", "expected arbiter node name ('' = any)"
            ),
            switch_hold=declare(
                self,
                "switch_hold",
                0.2,
                "s of stop after an authority change before the new source is forwarded",
                low=0.0,
                high=60.0,
            ),
            stop_size=declare(
                self,
                "stop_size",
                6,
                "joints in a Float64MultiArray stop (zero velocities)",
                low=1,
                high=1000,
            ),
            joint_names=_strings(self, "joint_names", "joints of a JointTrajectory stop"),
            frame_id=declare(self, "frame_id", "", "header.frame_id of a TwistStamped stop"),
            joint_states_topic=declare(
                self,
                "joint_states_topic",
                "joint_states",
                "JointState topic a JointTrajectory stop holds the measured positions of",
            ),
            authority_key_file=declare(
                self,
                "authority_key_file",
                "",
                "file with the HMAC key pcrc/authority is signed with (chmod 600); empty:"
                " $PCRC_AUTHORITY_KEY_FILE, else unsigned messages are accepted",
            ),
            mode=declare(self, "mode", "switch", f"one of {', '.join(MODES)}"),
            command_interface=declare(
                self,
                "command_interface",
                "velocity",
                "what a float64_multi_array command sets (velocity, position, effort);"
                " blend and scale take velocity only",
            ),
            v_max=declare(
                self,
                "v_max",
                math.inf,
                "scale mode: the largest command norm (HUMAN: times g), inf: no limit",
            ),
            blend_jump=declare(
                self,
                "blend_jump",
                0.5,
                "blend mode: an alpha change larger than this at once is a switch (stop and hold)",
                low=0.01,
                high=0.99,
            ),
        )
        if msg_type == "joint_trajectory" and not self.cfg.joint_names:
            raise ConfigError(
                "parameter joint_names: a joint_trajectory mux needs the joints, got []"
            )
        key_file = self.cfg.authority_key_file
        try:
            key = load_key_from(key_file)
        except KeyFileError as e:
            raise ConfigError(str(e)) from None
        self.consumer = build_consumer(
            self, self.cfg.authority_source, self.cfg.authority_timeout, key
        )
        self.mux = CommandMux(self.cfg.sources, self.cfg.timing, self.consumer)
        self.health = Health(self)
        self.shared = self._shared_modes()
        self._type = MSG_TYPES[msg_type]
        self._hold: dict[str, float] = {}  # measured joint positions (JointTrajectory stops)
        self._last_state_ns = 0
        self.pub = self.create_publisher(self._type, self.cfg.output_topic, OUTPUT_QOS)
        # every input judged on arrival (subscribe's arrival mode: the middleware's receive
        # time, from the MessageInfo a wait-set executor hands the callback; see main())
        self.authority_sub = subscribe(
            self, "pcrc/authority", self._on_authority, self.health, arrival=True, receive_time=True
        )
        if self.shared is not None:  # blend or scale: the robot's share too
            self.share_sub = subscribe(
                self,
                "pcrc/robot_share",
                self.shared.on_share,
                self.health,
                arrival=True,
                receive_time=True,
            )
        check = _rejecting(_check(msg_type, self.cfg.stop_size))
        self.command_subs = [
            subscribe(
                self,
                "commands/operator" if src.role is Authority.HUMAN else "commands/planner",
                partial(self._on_command, i),
                self.health,
                arrival=True,
                receive_time=True,
                what=f"command.{src.name}",
                name=name,
                msg_type=self._type,
                qos=qos_profile(QosKind.SENSOR),  # best effort: matches any command publisher
                check=check,
            )
            for i, (src, name) in enumerate(zip(self.cfg.sources, topics, strict=True))
        ]
        self.joint_states_sub = None
        if msg_type == "joint_trajectory":
            self.joint_states_sub = subscribe(
                self,
                "joint_states",
                self._on_joint_states,
                self.health,
                arrival=True,
                receive_time=True,
                name=self.cfg.joint_states_topic,
                msg_type=JointState,
                qos=qos_profile(QosKind.SENSOR),
                check=_joint_state_ok,
            )
        self.create_timer(
            1.0 / self.cfg.output_rate, self._tick, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self._refresh_state(steady_ns())  # nothing is authorised yet: the first tick stops

    # -- callbacks ---------------------------------------------------------------------------

    def _on_authority(self, arrival: int, arr: DiagnosticArray, now: int) -> None:
        before = dict(self.consumer.rejected)
        if self.shared is not None and self.shared.blend is not None:  # blend: the verdicts
            if self.shared.authority(arr, now, arrival):
                self._stop(now)
        elif offer_authority(self.consumer, self.mux, arr, now, arrival):
            self._stop(now)
        grew = [k for k, v in self.consumer.rejected.items() if v != before.get(k, 0)]
        if grew:
            self.health.reject("authority", grew[0])
        else:
            self.health.accept("authority")

    def _on_command(self, index: int, arrival: int, msg: Any, now: int) -> None:
        # checked by subscribe() (a bad command is counted as command.<source>.<reason>)
        if self.shared is not None:  # blend or scale
            self.shared.command(index, msg, now, arrival)
            return
        verdict = self.mux.command(index, now, arrival)
        if self.mux.take_stop():
            self._stop(now)
        if verdict is Verdict.FORWARDED:
            self.pub.publish(msg)

    def _on_joint_states(self, _arrival: int, msg: JointState, _now: int) -> None:
        # checked by subscribe() (_joint_state_ok)
        self._hold.update(zip(msg.name, msg.position, strict=True))

    def _tick(self) -> None:
        now = steady_ns()
        if self.shared is not None:  # blend or scale
            self.shared.tick(now)
            if now - self._last_state_ns > _NS // 2:
                self._refresh_state(now)
            return
        switched = self.mux.switching(now)
        if self.mux.tick(now):
            self._publish_stop()
        if switched:  # the authority lapsed: report it at once
            self._refresh_state(now)
            self.health.publish()
        if now - self._last_state_ns > _NS // 2:
            self._refresh_state(now)

    # -- shared control (blend, scale) -------------------------------------------------------

    def _shared_modes(self) -> SharedModes | None:
        """The ``mode`` parameter: None for switch mode (today's), else blend or scale."""
        cfg = self.cfg
        check_mode(cfg.mode, cfg.msg_type, cfg.command_interface)
        if not cfg.v_max > 0:
            raise ConfigError(f"parameter v_max: {cfg.v_max}, expected > 0 (inf: no limit)")
        if cfg.mode == "switch":
            return None
        return SharedModes(self, cfg.mode, cfg.v_max, cfg.blend_jump)

    def now_ns(self) -> int:
        """The mux's steady clock (ns)."""
        return steady_ns()

    def publish_stop_now(self, now: int) -> None:
        """A stop outside the output timer (a switch), reported at once."""
        self._stop(now)

    # -- output ------------------------------------------------------------------------------

    def _stop(self, now: int) -> None:
        """A stop outside the output timer (a switch, counted by the core's take_stop); the
        switch is reported on /diagnostics at once."""
        self._publish_stop()
        self._refresh_state(now)
        self.health.publish()

    def _publish_stop(self) -> None:
        self.pub.publish(self.stop_message())

    def stop_message(self) -> Any:
        """The safe output of this mux's type: zero twist / zero velocities / hold position."""
        kind = self.cfg.msg_type
        if kind == "twist":
            return Twist()
        if kind == "twist_stamped":
            m = TwistStamped()
            m.header.stamp = self.get_clock().now().to_msg()
            m.header.frame_id = self.cfg.frame_id
            return m
        if kind == "float64_multi_array":
            return Float64MultiArray(data=[0.0] * self.cfg.stop_size)
        # joint_trajectory_controller's own hold (its set_hold_position): one point at the
        # measured positions with zero velocities, stamp 0 = start now; an empty trajectory
        # (cancel, as JTC's topic interface documents) until a joint state has arrived
        traj = JointTrajectory(joint_names=list(self.cfg.joint_names))
        traj.header.stamp = Time()
        if all(j in self._hold for j in self.cfg.joint_names):
            n = len(self.cfg.joint_names)
            traj.points = [
                JointTrajectoryPoint(
                    positions=[self._hold[j] for j in self.cfg.joint_names],
                    velocities=[0.0] * n,
                    accelerations=[0.0] * n,
                    time_from_start=Duration(),
                )
            ]
        return traj

    def _refresh_state(self, now: int) -> None:
        self._last_state_ns = now
        st, status = self.health.state, self.mux.status
        active = self.mux.active(now)
        st["active"] = "" if active is None else self.cfg.sources[active].name
        role = self.mux.valid_authority(now)
        st["authority"] = "none" if role is None else role.value
        st["reason"] = self.mux.reason(now)
        st["stops"] = str(status.stops)
        st["switches"] = str(status.switches)
        for i, s in enumerate(self.cfg.sources):
            st[f"forwarded.{s.name}"] = str(status.forwarded[i])
            st[f"blocked.{s.name}"] = str(status.blocked[i])
        for why, n in status.blocked_by.items():
            st[f"blocked_by.{why}"] = str(n)
        last = self.consumer.last
        st["authority_epoch"] = "" if last is None else str(last.epoch)
        st["authority_seq"] = "" if last is None else str(last.seq)
        for why, n in self.consumer.rejected.items():
            st[f"authority_rejected.{why}"] = str(n)
        if self.shared is not None:
            self.shared.report(st, now)


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-mux``: spun by the wait-set executor, not the events executor.
    It serves the output timer and every subscription once per wait, so a flood on one command
    topic cannot queue ahead of the authority or the stops (the events executor's one FIFO
    queue let a flood delay the first stop to 753 ms after the last authority against a 508 ms
    bound), and it hands the callbacks the receive time (rclpy 7.1's events executor fails
    on two-argument callbacks)."""
    return run_node(MuxNode, args, executor="single")


if __name__ == "__main__":
    raise SystemExit(main())
