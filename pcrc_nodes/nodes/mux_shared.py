"""The command mux's shared-control modes, ``blend`` and ``scale`` (``pcrc-mux mode:=...``).

Both read ``pcrc/robot_share`` through a :class:`~pcrc_msgs_py.share.ShareConsumer` (the
authority's source, key and timeout) and act only on its verdict combined with the authority
consumer's (:func:`pcrc_nodes.core.act.blend.effective_alpha`), never on a single message:

* ``blend``: :class:`pcrc_nodes.core.act.blend.BlendMux`: a blend on arrival once every
  weighted source has a new command, stops on the output timer;
* ``scale``: switch mode's rules (:class:`pcrc_nodes.core.act.mux.CommandMux`), the forwarded
  command scaled to ``|u| <= v_max * g`` (HUMAN) or ``|u| <= v_max`` (ROBOT); a human command
  without a valid share is replaced by a stop.

Velocity commands only (``twist``, ``twist_stamped``, ``float64_multi_array`` with
``command_interface`` ``velocity``): anything else is refused at start-up with one line.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.clock import Clock
from rclpy.publisher import Publisher
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityConsumer
from pcrc_msgs_py.share import ShareConsumer
from pcrc_nodes.core.act.blend import BlendMux, OutputKind, effective_alpha, scale_to
from pcrc_nodes.core.act.mux import CommandMux, MuxSource, MuxTiming, Verdict
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import Health

__all__ = ["MODES", "VELOCITY_TYPES", "MuxHost", "MuxHostConfig", "SharedModes", "check_mode"]

#: the mux's modes: ``switch`` (the default, today's), ``blend`` and ``scale``
MODES = ("switch", "blend", "scale")
#: command types blend and scale accept
VELOCITY_TYPES = ("twist", "twist_stamped", "float64_multi_array")


def check_mode(mode: str, msg_type: str, interface: str) -> None:
    """Refuse a mode the command type cannot take, with one line."""
    if mode not in MODES:
        raise ConfigError(f"parameter mode: {mode!r}, expected one of {list(MODES)}")
    if mode == "switch":
        return
    if msg_type not in VELOCITY_TYPES or interface != "velocity":
        what = msg_type if msg_type not in VELOCITY_TYPES else f"{msg_type} ({interface})"
        raise ConfigError(
            f"parameter mode: {mode!r} blends or scales velocity commands only"
            f" ({', '.join(VELOCITY_TYPES)} with command_interface velocity), got {what}:"
            " a position command is not a velocity to weigh"
        )


def _twist_values(t: Twist) -> tuple[float, ...]:
    return (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)


def _set_twist(t: Twist, v: Sequence[float]) -> None:
    t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = (
        float(x) for x in v
    )


class MuxHostConfig(Protocol):
    """What the shared modes read of the mux's :class:`~pcrc_nodes.nodes.mux_node.MuxConfig`."""

    @property
    def msg_type(self) -> str: ...
    @property
    def sources(self) -> tuple[MuxSource, ...]: ...
    @property
    def frame_id(self) -> str: ...
    @property
    def timing(self) -> MuxTiming: ...


class MuxHost(Protocol):
    """What the shared modes use of their :class:`~pcrc_nodes.nodes.mux_node.MuxNode` (a
    protocol: the node's module imports this one, and an import back would be a circle)."""

    @property
    def cfg(self) -> MuxHostConfig: ...

    consumer: AuthorityConsumer
    health: Health
    mux: CommandMux
    pub: Publisher

    def now_ns(self) -> int: ...
    def publish_stop_now(self, now: int) -> None: ...
    def stop_message(self) -> Any: ...
    def get_clock(self) -> Clock: ...


class SharedModes:
    """``blend`` or ``scale`` for a :class:`~pcrc_nodes.nodes.mux_node.MuxNode` (which keeps
    switch mode's own code)."""

    def __init__(self, node: MuxHost, mode: str, v_max: float, jump: float) -> None:
        self.node = node
        self.mode = mode
        self.v_max = v_max
        cfg = node.cfg
        self.share = ShareConsumer(
            source=node.consumer.source,
            timeout_ns=node.consumer.timeout_ns,
            key=node.consumer.key,
        )
        self.blend = BlendMux(cfg.sources, cfg.timing, jump=jump) if mode == "blend" else None
        self.values: Callable[[Any], tuple[float, ...]] = (
            (lambda m: tuple(m.data))
            if cfg.msg_type == "float64_multi_array"
            else (lambda m: _twist_values(m.twist))
            if cfg.msg_type == "twist_stamped"
            else _twist_values
        )
        self.scaled_human = 0
        self.unscaled_stops = 0

    # -- verdicts ----------------------------------------------------------------------------

    def alpha(self, now_ns: int) -> float | None:
        """The alpha in force now (None: stop), from both consumers' verdicts."""
        v = self.share.verdict(now_ns)
        return effective_alpha(v.state, v.alpha, self.node.consumer.state(now_ns))

    def on_share(self, arrival: int, arr: DiagnosticArray, now: int) -> None:
        """A ``pcrc/robot_share`` message (the node subscribes it, judged on arrival),
        ``arrival`` and ``now`` on the steady clock."""
        before = dict(self.share.rejected)
        self.share.offer(arr, min(arrival, now))  # fresh from its arrival
        grew = [k for k, n in self.share.rejected.items() if n != before.get(k, 0)]
        if grew:
            self.node.health.reject("robot_share", grew[0])
        else:
            self.node.health.accept("robot_share")
        if self.blend is not None and self.blend.share(self.alpha(now), now):
            self.node.publish_stop_now(now)

    def authority(self, arr: DiagnosticArray, now_ns: int, rx_ns: int | None = None) -> bool:
        """Blend mode: an authority message received at ``rx_ns`` (default ``now_ns``; its
        freshness counts from the arrival) through the mux's consumer, then the verdict
        re-judged at ``now_ns``; True: publish a stop now (a switch)."""
        self.node.consumer.offer(arr, now_ns if rx_ns is None else min(rx_ns, now_ns))
        assert self.blend is not None
        return self.blend.share(self.alpha(now_ns), now_ns)

    # -- commands and ticks ------------------------------------------------------------------

    def command(self, index: int, msg: Any, now_ns: int, rx_ns: int | None = None) -> None:
        """A valid command from source ``index`` arrived (at ``rx_ns``, the middleware's
        receive time on the steady clock, when known)."""
        node = self.node
        if self.blend is not None:
            out = self.blend.command(index, self.values(msg), self.alpha(now_ns), now_ns, rx_ns)
            if self.blend.take_stop():
                node.publish_stop_now(now_ns)
            if out.kind is OutputKind.BLEND:
                node.pub.publish(self.message(out.values))
            return
        verdict = node.mux.command(index, now_ns, rx_ns)
        if node.mux.take_stop():
            node.publish_stop_now(now_ns)
        if verdict is not Verdict.FORWARDED:
            return
        role = node.cfg.sources[index].role
        limit = self.v_max
        if role is Authority.HUMAN:
            v = self.share.verdict(now_ns)
            if not v.valid:
                self.unscaled_stops += 1
                node.pub.publish(node.stop_message())
                return
            limit = self.v_max * v.scale
            self.scaled_human += 1
        if math.isinf(limit):
            node.pub.publish(msg)
            return
        node.pub.publish(self.message(scale_to(self.values(msg), limit)))

    def tick(self, now_ns: int) -> None:
        """The output timer: blend's or switch mode's (scale) stop rule."""
        node = self.node
        if self.blend is None:
            if node.mux.tick(now_ns):
                node.pub.publish(node.stop_message())
            return
        if self.blend.tick(self.alpha(now_ns), now_ns).kind is OutputKind.STOP:
            node.pub.publish(node.stop_message())

    def message(self, values: Sequence[float]) -> Any:
        """A command of the mux's type carrying ``values``."""
        node = self.node
        kind = node.cfg.msg_type
        if kind == "float64_multi_array":
            return Float64MultiArray(data=[float(x) for x in values])
        if kind == "twist":
            t = Twist()
            _set_twist(t, values)
            return t
        m = TwistStamped()
        m.header.stamp = node.get_clock().now().to_msg()
        m.header.frame_id = node.cfg.frame_id
        _set_twist(m.twist, values)
        return m

    def report(self, st: dict[str, str], now_ns: int) -> None:
        """This mode's lines in the mux's ``/diagnostics`` state."""
        st["mode"] = self.mode
        v = self.share.verdict(now_ns)
        st["share"] = v.state
        st["alpha"] = "" if not v.valid else repr(v.alpha)
        st["scale"] = repr(v.scale)
        for why, n in self.share.rejected.items():
            st[f"share_rejected.{why}"] = str(n)
        if self.blend is not None:
            b = self.blend.status
            st["authority"] = self.node.consumer.state(now_ns)  # the verdict blend obeys
            a = self.blend.alpha
            weighted = (
                []
                if a is None
                else [r for r, w in ((Authority.HUMAN, 1 - a), (Authority.ROBOT, a)) if w > 0]
            )
            active = [self.blend.active(r, now_ns) for r in weighted]
            st["active"] = ",".join(self.node.cfg.sources[i].name for i in active if i is not None)
            st["reason"] = self.blend.reason(now_ns)
            st["blend.outputs"] = str(b.outputs)
            st["stops"] = str(b.stops)
            st["switches"] = str(b.switches)
            for i, s in enumerate(node_sources(self.node)):
                st[f"used.{s}"] = str(b.used[i])
        else:
            st["scale.human"] = str(self.scaled_human)
            st["scale.stops"] = str(self.unscaled_stops)


def node_sources(node: MuxHost) -> tuple[str, ...]:
    """The mux's source names."""
    return tuple(s.name for s in node.cfg.sources)
