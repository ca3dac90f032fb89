"""The bridge: the live ROS graph as Foxglove WebSocket channels, with frames and a 3-D scene.

Conventions of the standard foxglove_bridge: each ROS topic is a channel named like the topic,
with its ros2msg schema and the raw CDR payloads (subscribed with ``raw=True``: nothing is
decoded on the way); channels appear and disappear with the graph's publishers; a ROS topic is
subscribed only while a Foxglove client subscribes its channel. Image topics (the best-effort
``grip/frame``) are forwarded at most ``frame_rate`` times a second.

The subscriptions live on a second node that no executor spins: a timer drains them every
``drain_period`` (every queued message, in order, none skipped), so a message costs one take
instead of one executor wake-up each. The inputs of the derived channels that no client
subscribes (``joint_states``, ``nozzle/pose``) are read with a queue of one, newest only, once
per frame.

Derived channels, since the wheels ship no ``tf2_msgs``: ``<ns>/view/tf`` (``foxglove.
FrameTransforms``: wall -> base_link -> every UR-10 link from ``joint_states`` through
Pinocchio, wall -> nozzle from ``nozzle/pose``) and ``<ns>/view/scene`` (``foxglove.
SceneUpdate``: wall, expected path, arm, blasting point), at most ``tf_rate`` a second. The wall
and the path are also published to ROS as a latched ``visualization_msgs/MarkerArray`` on
``<ns>/view/markers``, for a lab's own RViz. A Jexo exoskeleton cell (recognised by its
``jexo/laser/pose``) gets the same from its own URDF (wall -> jexo_aim -> every Jexo link, wall
-> laser_point where its laser beam meets the wall, both loops), plus ``<ns>/view/grip_force``
(JSON: F_G, the tared sum of each raw grip frame, every frame, not throttled).

The server (Rust, its own threads) starts before any ROS object exists, so a refused bind
never touches the graph; its listener callbacks only queue requests, which a ROS timer
applies, so every ROS call stays on the executor's thread.
"""

from __future__ import annotations

import json
import logging
import queue
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any, NamedTuple

import foxglove
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.websocket import ChannelView, Client
from geometry_msgs.msg import Point
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from pcrc_msgs_py.cdr.joint_state import read_joint_state
from pcrc_msgs_py.cdr.pose import read_pose_stamped
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_nodes.tools.graph import adapted_qos
from pcrc_nodes.view.derive import (
    GRIP_FORCE_SCHEMA,
    Deriver,
    GripForce,
    frame_transforms,
    kind_for_topics,
    stamp_ns,
)
from pcrc_nodes.view.errors import BindError
from pcrc_nodes.view.frames import WORLD_FRAME
from pcrc_nodes.view.loglimit import LogLimit
from pcrc_nodes.view.scene import CellGeometry
from pcrc_nodes.view.schemas import ros2msg_schema

__all__ = [
    "Bridge",
    "RequestListener",
    "ServerLog",
    "ViewConfig",
    "joint_state",
    "marker_array",
    "pose_stamped",
    "server_log_diagnostics",
    "start_server",
]

_IMAGE = "sensor_msgs/msg/Image"
#: ROS queue of a forwarded topic: a second of a 100 Hz topic between two drains (images: 10,
#: as before, they are large and throttled anyway)
_DEPTH = 100
_IMAGE_DEPTH = 10


class ViewConfig(NamedTuple):
    """What ``pcrc view`` bridges and how."""

    namespace: str = ""
    host: str = "127.0.0.1"
    port: int = 8765
    #: Image topics (the grip frames) are forwarded at most this often, Hz
    frame_rate: float = 10.0
    #: frame transforms and the scene are sent at most this often, Hz
    tf_rate: float = 20.0
    #: how often the graph is re-read for new and vanished topics, s
    discovery_period: float = 1.0
    #: how often the subscribed topics are drained (every queued message forwarded), s
    drain_period: float = 0.025
    geometry: CellGeometry | None = None


def start_server(config: ViewConfig, listener: Any, name: str = "pcrc view") -> Any:
    """Start the Foxglove WebSocket server; a refused bind raises `BindError` naming the
    address and what to do, instead of the SDK's bare exception."""
    try:
        return foxglove.start_server(
            name=name, host=config.host, port=config.port, server_listener=listener
        )
    except Exception as e:  # the SDK raises RuntimeError with the OS reason
        reason = str(e).strip() or type(e).__name__
        raise BindError(
            f"cannot serve Foxglove on {config.host}:{config.port}: {reason} "
            "(is another pcrc view or foxglove_bridge using the port? choose another with --port)"
        ) from None


class ServerLog(logging.Handler):
    """The SDK server's log (Python logger ``foxglove``) as pcrc view's own one-line messages:
    who connected, who left and how (a client gone without a closing handshake is said so).
    Its warnings and errors (one per malformed client message, one per failed send) pass
    through a :class:`~pcrc_nodes.view.loglimit.LogLimit`: a few lines per client and reason,
    then one a period, all counted (``limit.counts()``, on ``/diagnostics``)."""

    _REGISTERED = re.compile(r"Registered client (\S+)")
    _ERROR = re.compile(r"Error receiving from client (\S+?): (.+)")
    _UNREGISTERED = re.compile(r"Unregistered client (\S+)")

    def __init__(self, write: Callable[[str], None], limit: LogLimit | None = None) -> None:
        super().__init__(logging.INFO)
        self._write = write
        self._abrupt: dict[str, str] = {}
        self.limit = limit or LogLimit()

    @classmethod
    def install(cls, write: Callable[[str], None]) -> ServerLog:
        """Route the ``foxglove`` logger to ``write`` (and nowhere else)."""
        handler = cls(write)
        logger = logging.getLogger("foxglove")
        logger.handlers[:] = [handler]
        logger.setLevel(logging.INFO)
        logger.propagate = False
        foxglove.set_log_level("INFO")
        return handler

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if m := self._REGISTERED.search(text):
            self._write(f"client {m[1]} connected")
        elif m := self._ERROR.search(text):
            self._abrupt[m[1]] = m[2]
        elif m := self._UNREGISTERED.search(text):
            how = self._abrupt.pop(m[1], None)
            self._write(
                f"client {m[1]} left"
                + (f" abruptly ({how})" if how else "")
                + "; its subscriptions are dropped, the cell is not affected"
            )
            if (held := self.limit.leave(m[1])) is not None:
                self._write(held)
        elif (
            record.levelno >= logging.WARNING
            and (line := self.limit.offer(text, record.created)) is not None
        ):
            self._write(f"server: {line}")


class RequestListener:
    """Foxglove server callbacks (called on the server's threads): queue, never touch ROS."""

    def __init__(self, requests: queue.SimpleQueue[tuple[str, int, int]]) -> None:
        self._requests = requests

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self._requests.put(("subscribe", client.id, channel.id))

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        # also called for every channel of a client that disconnects, cleanly or not
        self._requests.put(("unsubscribe", client.id, channel.id))


@dataclass
class _Bridged:
    """One ROS topic and its channel."""

    topic: str
    type: str
    channel: Any
    min_period: float = 0.0
    last_sent: float = -1e18
    sub: Any = None
    #: "all": every message is taken (forwarded or fed to F_G); "latest": a queue of one, the
    #: newest only (a derived channel's input no client subscribes)
    mode: str = ""
    depth: int = _DEPTH
    #: the newest message taken, not yet derived from (joint states, nozzle pose)
    latest: bytes | None = None
    forwarded: int = 0
    dropped: int = 0
    clients: set[int] = field(default_factory=set)


class Bridge:
    """The ROS side of ``pcrc view``: discovery, raw subscriptions, derived frames and scene.

    Start the server first with a `RequestListener` on a queue, then build the bridge with the
    node (rclpy) and that queue.
    """

    def __init__(
        self,
        node: Node,
        config: ViewConfig,
        requests: queue.SimpleQueue[tuple[str, int, int]],
        log: Callable[[str], None] | None = None,
        server_log: ServerLog | None = None,
    ) -> None:
        self.node = node
        self.config = config
        self._requests = requests
        self._log = log or (lambda s: print(f"pcrc view: {s}", file=sys.stderr, flush=True))
        ns = config.namespace.rstrip("/")
        self._ns = ns
        self._bridged: dict[str, _Bridged] = {}
        self._by_channel: dict[int, _Bridged] = {}
        self.geometry = config.geometry or CellGeometry.anbot()
        self.deriver = Deriver(self.geometry)
        self._joint_topic = f"{ns}/joint_states"
        self._pose_topic: str | None = f"{ns}/nozzle/pose"
        self._tf_channel: Any = None
        self._scene_channel: Any = None
        self._grip_channel: Any = None
        self.grip_force = GripForce()
        self._grip_topics = (f"{ns}/grip/frame", f"{ns}/grip/tare_sum")
        self._derived_clients: dict[int, set[int]] = {}
        self.errors = 0
        self._markers: Any = None  # created once the cell shows a robot (joint_states)
        # the subscriptions' node: never spun, so no message wakes the executor; drained below
        self._poll_node = Node(
            f"{node.get_name()}_poll",
            context=node.context,
            start_parameter_services=False,
            enable_rosout=False,
        )
        node.create_timer(config.discovery_period, self._guarded(self.discover))
        node.create_timer(0.05, self._guarded(self.apply_requests))
        self._drain_timer = node.create_timer(config.drain_period, self._guarded(self.drain))
        self._frames_timer = node.create_timer(
            1.0 / config.tf_rate, self._guarded(self.send_derived)
        )
        self._server_log = server_log
        self._diagnostics: Any = None
        if server_log is not None:  # the server's refusals, counted, once a second
            self._diagnostics = node.create_publisher(
                DiagnosticArray, "/diagnostics", qos_profile(QosKind.STREAM)
            )
            node.create_timer(1.0, self._guarded(self.publish_diagnostics))
        self._drain_timer.cancel()  # running only while some topic is subscribed
        self._frames_timer.cancel()  # running only while a client wants frames or the scene
        self.discover()

    def _guarded(self, step: Callable[[], None]) -> Callable[[], None]:
        """A timer callback that reports and counts its failure instead of ending the bridge."""

        def run() -> None:
            try:
                step()
            except Exception as e:  # the cell's graph is not ours: never die of it
                self.errors += 1
                self._log(f"{step.__name__} failed ({self.errors} errors): {type(e).__name__}: {e}")

        return run

    # -- graph -------------------------------------------------------------------------------

    def _wanted(self, name: str) -> bool:
        if not self._ns:
            return True
        return name.startswith(self._ns + "/") or name == "/diagnostics"

    def discover(self) -> None:
        """Advertise a channel for each new topic with publishers, drop the vanished ones."""
        present: dict[str, str] = {}
        for name, types in self.node.get_topic_names_and_types():
            if len(types) != 1 or not self._wanted(name):
                continue
            if any(p.startswith("_") for p in name.split("/")):
                continue
            if not self.node.count_publishers(name):
                continue
            present[name] = types[0]
        for name in list(self._bridged):
            b = self._bridged[name]
            now = present.get(name)
            if now != b.type:
                why = "no publisher left" if now is None else f"its type is now {now}"
                self._log(f"stopped bridging {name} [{b.type}]: {why}")
                self._close(b)
        for name, type_name in present.items():
            if name not in self._bridged:
                self._open(name, type_name)
        if self._tf_channel is None and self._joint_topic in present:
            self._choose_kind(set(present))
        self._derived(self._joint_topic in present)

    def _choose_kind(self, present: set[str]) -> None:
        """Derive for the cell the graph shows: the Jexo if its laser pose is there."""
        kind = kind_for_topics(present, self._ns, self.config.geometry)
        if kind.name == self.deriver.kind.name:
            return
        self.deriver = Deriver(kind=kind)
        self.geometry = kind.geometry
        self._pose_topic = f"{self._ns}/{kind.pose_topic}" if kind.pose_topic else None
        self._log(f"deriving frames and scene of a {kind.name} cell")

    def _open(self, name: str, type_name: str) -> None:
        try:
            schema = ros2msg_schema(type_name)
        except Exception as e:  # a type nobody here can describe: say so once, skip it
            self._log(f"not bridging {name} [{type_name}]: {e}")
            self._bridged[name] = _Bridged(name, type_name, None)
            return
        channel = foxglove.Channel(
            name,
            message_encoding="cdr",
            schema=foxglove.Schema(name=type_name, encoding="ros2msg", data=schema.encode()),
        )
        image = type_name == _IMAGE
        period = 1.0 / self.config.frame_rate if image else 0.0
        b = _Bridged(
            name, type_name, channel, min_period=period, depth=_IMAGE_DEPTH if image else _DEPTH
        )
        self._bridged[name] = b
        self._by_channel[channel.id()] = b

    def _close(self, b: _Bridged) -> None:
        self._unsubscribe(b)
        if b.channel is not None:
            self._by_channel.pop(b.channel.id(), None)
            b.channel.close()
        self._bridged.pop(b.topic, None)

    def _derived(self, robot_present: bool) -> None:
        if robot_present and self._markers is None:
            self._markers = self.node.create_publisher(
                MarkerArray,
                f"{self._ns}/view/markers",
                QoSProfile(
                    depth=1,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL,
                ),
            )
            self._markers.publish(marker_array(self.geometry))
        if robot_present and self._tf_channel is None:
            self._tf_channel = FrameTransformsChannel(f"{self._ns}/view/tf")
            self._scene_channel = SceneUpdateChannel(f"{self._ns}/view/scene")
            if self.deriver.kind.grip_force:
                self._grip_channel = foxglove.Channel(
                    f"{self._ns}/view/grip_force",
                    message_encoding="json",
                    schema=foxglove.Schema(
                        name="pcrc.GripForce",
                        encoding="jsonschema",
                        data=json.dumps(GRIP_FORCE_SCHEMA).encode(),
                    ),
                )
        elif not robot_present and self._tf_channel is not None:
            for ch in self._channels_derived():
                self._derived_clients.pop(ch.id(), None)
                ch.close()
            self._tf_channel = self._scene_channel = self._grip_channel = None
        self._reconcile()

    # -- client requests ---------------------------------------------------------------------

    def apply_requests(self) -> None:
        """Apply the queued subscribe / unsubscribe requests of the clients."""
        changed = False
        while True:
            try:
                op, client, channel_id = self._requests.get_nowait()
            except queue.Empty:
                break
            changed = True
            b = self._by_channel.get(channel_id)
            if b is not None:
                clients = b.clients
            elif channel_id in {c.id() for c in self._channels_derived()}:
                clients = self._derived_clients.setdefault(channel_id, set())
            else:  # a channel closed since (its topic vanished): nothing to hold
                continue
            if op == "subscribe":
                clients.add(client)
            else:
                clients.discard(client)
        if changed:
            self._reconcile()

    def _derived_wanted(self) -> bool:
        return any(
            self._derived_clients.get(ch.id())
            for ch in (self._tf_channel, self._scene_channel)
            if ch is not None
        )

    def _grip_wanted(self) -> bool:
        ch = self._grip_channel
        return ch is not None and bool(self._derived_clients.get(ch.id()))

    def _channels_derived(self) -> list[Any]:
        return [
            c for c in (self._tf_channel, self._scene_channel, self._grip_channel) if c is not None
        ]

    def _reconcile(self) -> None:
        """Hold a ROS subscription exactly for the topics some client needs: every message of
        a forwarded topic (and of the grip topics behind F_G), the newest of a derived
        channel's input that is not forwarded."""
        derived, grip = self._derived_wanted(), self._grip_wanted()
        for b in list(self._bridged.values()):
            if b.channel is None:
                continue
            mode = (
                "all"
                if b.clients or (grip and b.topic in self._grip_topics)
                else "latest"
                if derived and b.topic in (self._joint_topic, self._pose_topic)
                else ""
            )
            if mode != b.mode:
                self._unsubscribe(b)
            if mode and b.sub is None:
                qos = adapted_qos(
                    self.node.get_publishers_info_by_topic(b.topic),
                    depth=b.depth if mode == "all" else 1,
                )
                b.sub = self._poll_node.create_subscription(
                    _MSG_CLASSES.get(b.type) or _message_class(b.type),
                    b.topic,
                    _never_called,  # the node is not spun: `drain` takes the messages
                    qos,
                    raw=True,
                )
                b.mode = mode
        _run_while(self._drain_timer, any(b.mode == "all" for b in self._bridged.values()))
        _run_while(self._frames_timer, derived)

    def _unsubscribe(self, b: _Bridged) -> None:
        if b.sub is not None:
            self._poll_node.destroy_subscription(b.sub)
        b.sub, b.mode, b.latest = None, "", None

    # -- data --------------------------------------------------------------------------------

    def drain(self) -> None:
        """Take every queued message of the forwarded topics, in order, and pass each on."""
        for b in list(self._bridged.values()):
            if b.mode == "all":
                self._drain(b)

    def _drain(self, b: _Bridged) -> None:
        sub = b.sub
        if sub is None:
            return
        handle, msg_type = sub.handle, sub.msg_type
        with handle:
            # at most a queue's worth: a topic faster than the taking cannot hold the loop
            for _ in range(b.depth if b.mode == "all" else 1):
                got = handle.take_message(msg_type, True)
                if got is None:
                    return
                try:
                    self._forward(b, got[0])
                except Exception as e:  # a bad message never stops the bridge
                    self._dropped(b, e)

    def send_derived(self) -> None:
        """Frames and scene from the newest joint state (and nozzle pose), if a new one came."""
        if not self._derived_wanted():
            return
        joints = self._bridged.get(self._joint_topic)
        pose = self._bridged.get(self._pose_topic) if self._pose_topic else None
        for b in (pose, joints):
            if b is not None and b.mode:
                self._drain(b)
        if pose is not None and pose.latest is not None:
            data, pose.latest = pose.latest, None
            self._guarded_message(pose, self._on_pose, data)
        if joints is not None and joints.latest is not None:
            data, joints.latest = joints.latest, None
            self._guarded_message(joints, self._send_frames, data)

    def _guarded_message(self, b: _Bridged, step: Callable[[bytes], None], data: bytes) -> None:
        try:
            step(data)
        except Exception as e:  # a bad message never stops the bridge
            self._dropped(b, e)

    def _dropped(self, b: _Bridged, e: Exception) -> None:
        """Count a message that could not be passed on; say the first."""
        self.errors += 1
        if self.errors == 1:
            self._log(f"dropped a message of {b.topic}: {type(e).__name__}: {e}")

    def _forward(self, b: _Bridged, data: bytes) -> None:
        if b.clients:
            now = time.monotonic()
            if now - b.last_sent >= b.min_period:
                b.last_sent = now
                b.channel.log(data, log_time=time.time_ns())
                b.forwarded += 1
            else:
                b.dropped += 1
        if b.topic == self._joint_topic or b.topic == self._pose_topic:
            b.latest = data  # derived from at the next frame (`send_derived`)
        elif b.topic in self._grip_topics and self._grip_wanted():
            self._on_grip(b.topic, data)

    def _on_grip(self, topic: str, data: bytes) -> None:
        if topic == self._grip_topics[1]:
            self.grip_force.on_tare(deserialize_message(data, JointState))
            return
        msg = deserialize_message(data, Image)
        value = self.grip_force.on_frame(msg)
        if value is not None and self._grip_channel is not None:
            self._grip_channel.log(json.dumps(value).encode(), log_time=time.time_ns())

    def _on_pose(self, data: bytes) -> None:
        self.deriver.on_pose(pose_stamped(data))

    def _send_frames(self, data: bytes) -> None:
        msg = joint_state(data)
        frames = self.deriver.frames(msg)
        if frames is None:
            return
        stamp, log_time = stamp_ns(msg), time.time_ns()
        if self._tf_channel is not None:
            self._tf_channel.log(frame_transforms(stamp, frames), log_time=log_time)
        if self._scene_channel is not None:
            self._scene_channel.log(self.deriver.scene(stamp), log_time=log_time)

    def publish_diagnostics(self) -> None:
        """The server log's counts by reason on ``/diagnostics`` (WARN once any was seen)."""
        if self._server_log is None or self._diagnostics is None:
            return
        self._diagnostics.publish(
            server_log_diagnostics(
                self._server_log.limit,
                self.node.get_name(),
                self.node.get_clock().now().nanoseconds,
            )
        )

    def stats(self) -> dict[str, tuple[int, int]]:
        """Per bridged topic: messages forwarded and dropped by the throttle."""
        return {b.topic: (b.forwarded, b.dropped) for b in self._bridged.values()}

    def close(self) -> None:
        """Close every channel (clients see them unadvertised) and drop the subscriptions."""
        for b in list(self._bridged.values()):
            self._close(b)
        for ch in self._channels_derived():
            ch.close()
        self._tf_channel = self._scene_channel = self._grip_channel = None
        self._drain_timer.cancel()
        self._frames_timer.cancel()
        self._poll_node.destroy_node()


def server_log_diagnostics(limit: LogLimit, name: str, stamp_ns: int) -> DiagnosticArray:
    """One DiagnosticStatus for the server log's counts: totals, then the 10 most frequent
    reasons (``seen N, held back M``)."""
    counts = limit.counts()
    seen = sum(c.seen for c in counts)
    held = sum(c.held for c in counts)
    st = DiagnosticStatus()
    st.name = f"{name}: client messages"
    st.level = DiagnosticStatus.WARN if seen else DiagnosticStatus.OK
    st.message = (
        f"{seen} server errors/warnings ({held} log lines held back)" if seen else "no errors"
    )
    st.values = [KeyValue(key="seen", value=str(seen)), KeyValue(key="held_back", value=str(held))]
    st.values += [
        KeyValue(key=f"reason: {c.reason}", value=f"seen {c.seen}, held back {c.held}")
        for c in counts[:10]
    ]
    arr = DiagnosticArray()
    arr.header.stamp.sec, arr.header.stamp.nanosec = divmod(max(0, stamp_ns), 1_000_000_000)
    arr.status = [st]
    return arr


def _never_called(_data: bytes) -> None:
    """The callback of a subscription on the unspun node (rclpy wants one)."""


def _run_while(timer: Any, wanted: bool) -> None:
    """Run ``timer`` while ``wanted``, else hold it."""
    if wanted and timer.is_canceled():
        timer.reset()
    elif not wanted and not timer.is_canceled():
        timer.cancel()


_MSG_CLASSES: dict[str, Any] = {}


def _message_class(type_name: str) -> Any:
    from pcrc_nodes.tools.types import get_message

    cls = get_message(type_name)
    _MSG_CLASSES[type_name] = cls
    return cls


def marker_array(g: CellGeometry) -> MarkerArray:
    """The wall (a cube) and each expected path (a line strip) in the wall frame, for RViz."""
    centre, q = g.wall_pose()
    wall = Marker()
    wall.header.frame_id = WORLD_FRAME
    wall.ns, wall.id, wall.type, wall.action = "pcrc_view", 0, Marker.CUBE, Marker.ADD
    wall.pose.position.x, wall.pose.position.y, wall.pose.position.z = map(float, centre)
    o = wall.pose.orientation
    o.x, o.y, o.z, o.w = map(float, q)
    wall.scale.x, wall.scale.y, wall.scale.z = float(g.size[0]), float(g.size[1]), 0.04
    wall.color = ColorRGBA(r=0.85, g=0.8, b=0.7, a=0.6)
    markers = [wall]
    for k, points in enumerate(g.all_path_points(), start=1):
        path = Marker()
        path.header.frame_id = WORLD_FRAME
        path.ns, path.id, path.type, path.action = "pcrc_view", k, Marker.LINE_STRIP, Marker.ADD
        path.pose.orientation.w = 1.0
        path.scale.x = 0.015
        path.color = ColorRGBA(r=0.12, g=0.35, b=0.95, a=1.0)
        path.points = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in points]
        markers.append(path)
    return MarkerArray(markers=markers)


def joint_state(data: bytes) -> SimpleNamespace:
    """``header``, ``name`` and ``position`` of a serialized JointState, with the attribute
    paths of the message :class:`Deriver` reads (decoded by pcrc's CDR codec)."""
    stamp, frame, names, position, _v, _e = read_joint_state(data)
    sec, nanosec = divmod(stamp, 1_000_000_000)
    header = SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec), frame_id=frame)
    return SimpleNamespace(header=header, name=list(names), position=list(position))


def pose_stamped(data: bytes) -> SimpleNamespace:
    """``header`` and ``pose`` of a serialized PoseStamped, as :func:`joint_state`."""
    m = read_pose_stamped(data)
    (px, py, pz), (qx, qy, qz, qw) = m.position, m.orientation
    stamp = SimpleNamespace(sec=m.sec, nanosec=m.nanosec)
    return SimpleNamespace(
        header=SimpleNamespace(stamp=stamp, frame_id=m.frame_id),
        pose=SimpleNamespace(
            position=SimpleNamespace(x=px, y=py, z=pz),
            orientation=SimpleNamespace(x=qx, y=qy, z=qz, w=qw),
        ),
    )
