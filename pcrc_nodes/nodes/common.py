"""What every pcrc node shares: typed parameter declaration, one ``subscribe`` that decodes,
checks stamps and counts rejections for every input, rejection counting on ``/diagnostics``,
and a clean ``main``."""

from __future__ import annotations

import os
import sys
import time
import weakref
from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any, TypedDict, TypeVar

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from pcrc_msgs_py.cdr.joint_state import encode_named_values
from pcrc_msgs_py.contract import MATCHED_KEY, QosKind, qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import NamedValues, ns_to_stamp
from pcrc_nodes.core.safety.health import LAST_REJECTED_KEY, HealthCounts
from pcrc_nodes.core.stream.stamps import StampGuard
from pcrc_nodes.errors import CONFIG_EXIT_CODE, ConfigError, PcrcError

__all__ = [
    "FUTURE_TOLERANCE_S",
    "LAST_REJECTED_KEY",
    "Health",
    "NodeOptions",
    "SignalPublisher",
    "arrival_ns",
    "declare",
    "declare_future_tolerance",
    "decodes",
    "now_ns",
    "run_node",
    "run_nodes",
    "share_inputs",
    "steady_ns",
    "subscribe",
]


class NodeOptions(TypedDict, total=False):
    """The keyword options of rclpy's ``Node`` that a pcrc node passes on: tests give
    ``context`` and ``parameter_overrides``, the container ``cli_args``."""

    context: Context | None
    cli_args: list[str] | None
    namespace: str | None
    use_global_arguments: bool
    enable_rosout: bool
    start_parameter_services: bool
    parameter_overrides: list[Parameter] | None
    allow_undeclared_parameters: bool
    automatically_declare_parameters_from_overrides: bool
    enable_logger_service: bool


T = TypeVar("T", bool, int, float, str, list[bool], list[int], list[float], list[str])

_STEADY = Clock(clock_type=ClockType.STEADY_TIME)


def steady_ns() -> int:
    """Local steady (monotonic) time in ns: for watchdogs, never for model time. The same
    CLOCK_MONOTONIC as rclpy's STEADY_TIME clock (its timers), read without a C call into
    rcl (0.1 against 1 µs: the arbiter and the mux read it per message)."""
    return time.monotonic_ns()


#: the most an arrival is believed to precede its callback (a system clock that jumped ahead
#: between the two would make a message look older; older than this it is stale anyway)
_MAX_QUEUED_NS = 60_000_000_000


def arrival_ns(info: Mapping[str, Any] | None, now_ns: int) -> int:
    """When the middleware received a message, on the steady clock: ``now_ns`` (the callback's
    steady time) less how long the message waited, from rmw's ``received_timestamp`` in the
    ``MessageInfo`` a wait-set executor hands a two-argument callback (system clock ns, as
    Fast DDS stamps it). Without one (or with a system clock that went back meanwhile), the
    callback's own time: a queued message then looks fresher than it is, never staler."""
    rx = 0 if info is None else info.get("received_timestamp") or 0
    if not isinstance(rx, int) or rx <= 0:
        return now_ns
    waited = time.time_ns() - rx
    return now_ns - min(max(waited, 0), _MAX_QUEUED_NS)


def with_info(fn: Callable[[Any, Mapping[str, Any] | None], None]) -> Any:
    """``fn`` as a subscription callback of exactly two parameters, which rclpy calls with the
    message and its MessageInfo (for :func:`arrival_ns`; a callback that can take one
    parameter gets the message alone)."""

    def callback(msg: Any, info: Mapping[str, Any]) -> None:
        fn(msg, info)

    return callback


def now_ns(clock: Clock) -> int:
    """A clock's time in ns, read without building an rclpy ``Time`` (about 0.5 against
    4.5 µs: this is read once per received message)."""
    handle = clock.handle
    with handle:
        return int(handle.get_now().nanoseconds)


def declare(
    node: Node,
    name: str,
    default: T,
    description: str,
    *,
    low: float | None = None,
    high: float | None = None,
    read_only: bool = True,
) -> T:
    """Declare a parameter with a descriptor (type, range, read-only) and return its value."""
    desc = ParameterDescriptor(description=description, read_only=read_only)
    if low is not None and high is not None:
        if isinstance(default, bool):
            pass
        elif isinstance(default, int):
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=0)]
        elif isinstance(default, float):
            desc.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)
            ]
    try:
        value = node.declare_parameter(name, default, desc).value
    except (InvalidParameterValueException, InvalidParameterTypeException):
        raise ConfigError(_parameter_error(node, name, default, low, high)) from None
    if isinstance(default, float) and isinstance(value, int):
        value = float(value)
    if type(value) is not type(default):
        raise ConfigError(
            f"parameter {node.get_fully_qualified_name()}.{name}: expected"
            f" {type(default).__name__}, got {value!r}"
        )
    return value


def _parameter_error(
    node: Node, name: str, default: object, low: float | None, high: float | None
) -> str:
    """One line for a parameter override rclpy refused: name, expected type and range, value."""
    given = getattr(node, "_parameter_overrides", {}).get(name)
    value = given.value if given is not None else "?"
    kind = type(default).__name__
    where = f" in [{low:g}, {high:g}]" if low is not None and high is not None else ""
    return (
        f"parameter {node.get_fully_qualified_name()}.{name} = {value!r}: expected"
        f" {'an' if kind[0] in 'aeiou' else 'a'} {kind}{where}"
    )


#: Default tolerance (s) for stamps ahead of the clock (the tracker's ``future_tolerance``).
FUTURE_TOLERANCE_S = 1.0
#: At most one rejection is logged per this many ns (all are counted).
_LOG_EVERY_NS = 5_000_000_000


class Health:
    """Publishes a node's :class:`HealthCounts` (accepted and rejected inputs by reason, its
    state, the latest rejection) on /diagnostics.

    Publishers made with :meth:`publisher` also report how many subscriptions their DDS writer
    has matched (``matched:<topic>``), re-published the moment that changes: a third party
    cannot see pairwise matching in the ROS graph, and this is what readiness waits for.
    """

    def __init__(self, node: Node, period_s: float = 1.0) -> None:
        self.node = node
        self.counts = HealthCounts(self._log)
        self.accepted = self.counts.accepted
        self.rejected = self.counts.rejected
        self.state = self.counts.state
        self.level = DiagnosticStatus.OK
        self._pub = node.create_publisher(
            DiagnosticArray, "/diagnostics", qos_profile(QosKind.STREAM)
        )
        self._timer = node.create_timer(period_s, self.publish, clock=_STEADY)
        self._watched: list[Publisher] = []
        self._logged_ns = -_LOG_EVERY_NS  # the last rejection logged (steady ns)

    def publisher(self, msg_type: Any, key: str) -> Publisher:
        """A publisher on contract topic ``key`` (its QoS) whose matches are reported."""
        t = topic(key)
        pub = self.node.create_publisher(
            msg_type,
            t.name,
            qos_profile(t.qos),
            event_callbacks=PublisherEventCallbacks(matched=lambda _status: self.publish()),
        )
        self._watched.append(pub)
        return pub

    def accept(self, what: str) -> None:
        """Count one valid input."""
        self.counts.accept(what)

    def reject(self, what: str, reason: str, detail: str = "") -> None:
        """Count one rejected input (and log it, throttled)."""
        self.counts.reject(what, reason, detail)

    def _log(self, what: str, reason: str, detail: str) -> None:
        # throttled here, not by rclpy's throttle filter: rclpy identifies the call site
        # (inspect, file stats) on every call, about 0.5 ms per rejection under a flood
        now = time.monotonic_ns()
        if now - self._logged_ns < _LOG_EVERY_NS:
            return
        self._logged_ns = now
        self.node.get_logger().warning(f"rejected {what}: {reason} {detail}".rstrip())

    def publish(self) -> None:
        """Publish the counters."""
        st = DiagnosticStatus()
        st.name = self.node.get_fully_qualified_name()
        st.hardware_id = "pcrc"
        st.level = self.level if not self.rejected else max(self.level, DiagnosticStatus.WARN)
        st.message = "rejecting input" if self.rejected else "ok"
        last = self.counts.last_rejection
        vals = [
            KeyValue(key=f"accepted.{k}", value=str(v)) for k, v in sorted(self.accepted.items())
        ]
        vals += [
            KeyValue(key=f"rejected.{k}", value=str(v)) for k, v in sorted(self.rejected.items())
        ]
        vals += [KeyValue(key=k, value=v) for k, v in self.counts.state_items()]
        if last:
            vals.append(KeyValue(key=LAST_REJECTED_KEY, value=last))
        vals += [
            KeyValue(key=f"{MATCHED_KEY}{p.topic_name}", value=str(p.get_subscription_count()))
            for p in self._watched
        ]
        st.values = vals
        arr = DiagnosticArray()
        arr.header.stamp = ns_to_stamp(max(0, self.node.get_clock().now().nanoseconds))
        arr.status = [st]
        self._pub.publish(arr)


def declare_future_tolerance(node: Node) -> float:
    """The ``future_tolerance`` parameter every subscribing node declares (s)."""
    return declare(
        node,
        "future_tolerance",
        FUTURE_TOLERANCE_S,
        "s: inputs stamped further ahead of the ROS clock (of the system clock before /clock"
        " starts) are rejected",
        low=0.0,
        high=60.0,
    )


class _Input:
    """One node's input through :func:`subscribe`: decode, stamp checks and counting for that
    node. ``peers`` are other nodes' inputs of the same topic in this process that this
    subscription also delivers to (:func:`share_inputs`): the message is decoded once."""

    def __init__(
        self,
        node: Node,
        key: str,
        on_value: Callable[[int, Any, int], None],
        health: Health,
        what: str | None,
        future_tolerance: float,
        check: Callable[[Any], None] | None,
        wants: Collection[str] | None,
    ) -> None:
        t = topic(key)
        decode = t.decode
        if decode is None:
            raise ValueError(f"contract topic {key!r} has no decoder")
        self.node = node
        self.key = key
        self.topic = t
        self.decode = decode
        # serialized bytes, decoded straight from CDR, when the contract has a raw decoder and
        # no check needs the message object (a signature verifier reads its fields)
        self.raw_decode = t.raw_decode if check is None else None
        self.label = what or key.rsplit("/", 1)[-1]
        self.guard = StampGuard(round(future_tolerance * 1e9), ordered=t.ordered)
        self.clock = node.get_clock()
        self.health = health
        self.counts = health.counts
        self.on_value = on_value
        self.check = check
        self.wants = frozenset(wants) if wants is not None else None
        self.peers: list[_Input] = []
        self.sub: Subscription | None = None
        self.shared = False  # another member's subscription delivers to this one

    def on_message(self, msg: Any) -> None:
        """The subscription callback: check, decode once, deliver to this input and peers.
        ``msg`` is the serialized message on a raw subscription, else the message object (also
        accepted on a raw one: tests and tools call the callback with either)."""
        try:
            if type(msg) is bytes and self.raw_decode is not None:
                stamp, value = self.raw_decode(msg)
            else:
                if self.check is not None:
                    self.check(msg)
                stamp, value = self.decode(msg)
        except MessageError as e:
            self.counts.reject(self.label, e.reason, e.detail)
            for p in self.peers:
                p.counts.reject(p.label, e.reason, e.detail)
            return
        self.deliver(stamp, value)
        for p in self.peers:
            p.deliver(stamp, value)

    def deliver(self, stamp: int, value: Any) -> None:
        """A decoded message for this node: its stamp checks, then ``on_value`` (skipped for
        named values without a name this node reads)."""
        now = now_ns(self.clock)
        reason = self.guard.check(self.label, stamp, now)
        if reason is not None:
            self.counts.reject(
                self.label, reason, f"stamp {stamp / 1e9:.3f} s, ROS time {now / 1e9:.3f} s"
            )
            return
        wants = self.wants
        if wants is not None and wants.isdisjoint(value.names):
            return
        try:
            self.on_value(stamp, value, now)
        except MessageError as e:
            self.counts.reject(self.label, e.reason, e.detail)


class _ArrivalInput:
    """One node's input judged on its arrival, not on a stamp (:func:`subscribe` with
    ``arrival=True``): ``check`` first (a MessageError it raises is a counted rejection), then
    ``on_value(arrival_ns, message, now_ns)`` on the steady clock: the arrival is the
    callback's time, or the middleware's receive time (:func:`arrival_ns`) where the callback
    is given the MessageInfo (``receive_time=True``)."""

    def __init__(
        self,
        health: Health,
        label: str,
        on_value: Callable[[int, Any, int], None],
        check: Callable[[Any], None] | None,
    ) -> None:
        self.counts = health.counts
        self.label = label
        self.on_value = on_value
        self.check = check

    def on_message(self, msg: Any, info: Mapping[str, Any] | None = None) -> None:
        """The subscription callback (``info``: the MessageInfo, where :func:`with_info`
        asks rclpy for it; else the arrival is now)."""
        try:
            if self.check is not None:
                self.check(msg)
            now = steady_ns()
            self.on_value(arrival_ns(info, now), msg, now)
        except MessageError as e:
            self.counts.reject(self.label, e.reason, e.detail)


#: every node's inputs made by subscribe(), for share_inputs
_INPUTS: weakref.WeakKeyDictionary[Node, list[_Input]] = weakref.WeakKeyDictionary()


def subscribe(
    node: Node,
    key: str,
    on_value: Callable[[int, Any, int], None],
    health: Health,
    *,
    what: str | None = None,
    future_tolerance: float = FUTURE_TOLERANCE_S,
    check: Callable[[Any], None] | None = None,
    wants: Collection[str] | None = None,
    name: str | None = None,
    arrival: bool = False,
    receive_time: bool = False,
    msg_type: Any = None,
    qos: QoSProfile | None = None,
) -> Subscription:
    """Subscribe contract topic ``key`` the same way for every node: decode with the
    contract's decoder, reject far-future stamps (against the ROS clock, or the system clock
    while ROS time has not started) and, on single-stream topics, stamps that do not increase;
    count every rejection by reason under ``what`` (default: the topic's last name part).
    Accepted values go to ``on_value(stamp_ns, value, now_ns)`` with the ROS time read once;
    a MessageError it raises is counted as a rejection too. ``check`` (e.g. a signature
    verifier) sees the message object first; a MessageError it raises rejects the message.
    Topics with a raw decoder in the contract (the JointState ones) are subscribed raw
    (unless ``check`` is given): the serialized bytes are decoded straight from CDR, with
    malformed bytes rejected and counted like any other bad message.
    ``wants`` (named-values topics): the names this node reads; a message with none of them
    is checked and counted the same, but not given to ``on_value``. ``name``: the topic's
    name when it is not the contract's (a driver's own topic for the contract's message, e.g.
    a grip publisher's raw frames), with the contract topic's type, decoder and QoS.

    ``arrival=True``: the input is judged on its arrival, not on a stamp: unstamped commands
    (the mux's candidates, a simulator's command) and decisions a consumer judges by source,
    sequence and epoch (``pcrc/authority``, ``pcrc/robot_share``). The message goes, as
    received, through ``check`` (a MessageError it raises is counted under ``what``) to
    ``on_value(arrival_ns, message, now_ns)``, both on the steady clock; a MessageError
    ``on_value`` raises is counted too. The arrival is the callback's time, or, with
    ``receive_time=True``, the middleware's receive time from the MessageInfo (only a
    wait-set executor hands it over: the mux spins one; rclpy's events executor fails on such
    a callback). Here ``msg_type`` and ``qos`` may stand in for the contract row's: a mux
    forwards the one message type it is configured for, and takes its candidates best effort
    so that it matches any publisher."""
    if arrival:
        if wants is not None:
            raise ValueError("subscribe(arrival=True) takes the whole message: no wants")
        row = topic(key)
        judged = _ArrivalInput(health, what or key.rsplit("/", 1)[-1], on_value, check)
        return node.create_subscription(
            row.msg_type if msg_type is None else msg_type,
            name or row.name,
            with_info(judged.on_message) if receive_time else judged.on_message,
            qos_profile(row.qos) if qos is None else qos,
        )
    if msg_type is not None or qos is not None:
        raise ValueError("subscribe(): msg_type and qos are the contract's for stamped inputs")
    inp = _Input(node, key, on_value, health, what, future_tolerance, check, wants)
    t = inp.topic
    inp.sub = node.create_subscription(
        t.msg_type,
        name or t.name,
        inp.on_message,
        qos_profile(t.qos),
        raw=inp.raw_decode is not None,
    )
    _INPUTS.setdefault(node, []).append(inp)
    return inp.sub


def _ignore(_raw: bytes) -> None:
    """A shared member's own subscription: the group's one decoding subscription serves it."""


def decodes(sub: Subscription) -> bool:
    """Whether ``sub`` decodes what it takes (False: a member's placeholder that
    :func:`share_inputs` left in the graph; both kinds take serialized bytes on JointState
    topics, so ``sub.raw`` does not tell them apart)."""
    return sub.callback is not _ignore


def share_inputs(nodes: Sequence[Node]) -> int:
    """In a composed group, let one subscription per (resolved) topic deliver to every member
    that subscribed it through :func:`subscribe` (without a ``check``): the message is taken
    and decoded once, then each member applies its own stamp checks, counting and name filter,
    as its own subscription would. The other members keep a subscription in the graph (what
    readiness and players' ``min_subscribers`` count) that takes messages raw, never converted
    to Python nor decoded, and drops them. Returns how many members were folded in."""
    leaders: dict[tuple[str, str], _Input] = {}
    saved = 0
    for node in nodes:
        for inp in _INPUTS.get(node, []):
            if inp.check is not None or inp.sub is None or inp.shared:
                continue
            name = inp.sub.topic_name
            leader = leaders.setdefault((inp.key, name), inp)
            if leader is inp:
                continue
            node.destroy_subscription(inp.sub)
            t = inp.topic
            inp.sub = node.create_subscription(
                t.msg_type, t.name, _ignore, qos_profile(t.qos), raw=True
            )
            inp.shared = True
            leader.peers.append(inp)
            inp.health.state[f"input {name}"] = f"via {leader.node.get_fully_qualified_name()}"
            saved += 1
    return saved


class SignalPublisher:
    """Publishes extractor output on ``pcrc/signals``: one message per stamp, in order
    (serialized here, :func:`pcrc_msgs_py.cdr.joint_state.encode_named_values`)."""

    def __init__(self, health: Health) -> None:
        from sensor_msgs.msg import JointState

        self._pub = health.publisher(JointState, "pcrc/signals")

    def publish(self, samples: Sequence[tuple[int, str, float]]) -> None:
        """Group ``(stamp, name, value)`` samples by stamp and publish each group."""
        groups: dict[int, tuple[list[str], list[float]]] = {}
        for stamp, name, value in samples:
            names, values = groups.setdefault(stamp, ([], []))
            names.append(name)
            values.append(value)
        for stamp in sorted(groups):
            names, values = groups[stamp]
            self._pub.publish(encode_named_values(NamedValues(stamp, tuple(names), tuple(values))))


#: ``PCRC_EXECUTOR`` values: rclpy's C++ events executor (default) or the Python one.
EXECUTORS = ("events", "single")


def make_executor(context: Any = None, choice: str | None = None) -> Any:
    """The executor a pcrc node spins in (in ``context``, default rclpy's): ``choice``, else
    ``PCRC_EXECUTOR`` (events | single).

    The events executor (rclpy >= 7.1.4) dispatches in C++: a tracker spends about half the CPU
    per received message of the SingleThreadedExecutor's Python wait loop (see ``benchmarks/
    load.py``), and the live C1 suite about half in total. ``single`` is the fallback.
    """
    if choice is None:
        choice = os.environ.get("PCRC_EXECUTOR", EXECUTORS[0])
    if choice not in EXECUTORS:
        raise ConfigError(f"PCRC_EXECUTOR = {choice!r}: expected one of {', '.join(EXECUTORS)}")
    if choice == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def run_node(
    factory: Callable[[], Node], args: Sequence[str] | None = None, executor: str | None = None
) -> int:
    """Init rclpy, spin the node until Ctrl-C / SIGTERM, shut down cleanly; exit code (2 and
    one line on stderr for a configuration error, a :class:`PcrcError`). ``executor``: see
    :func:`make_executor` (None: ``PCRC_EXECUTOR``)."""
    return run_nodes([factory], args, executor=executor)


def run_nodes(
    factories: Sequence[Callable[[], Node]],
    args: Sequence[str] | None = None,
    setup: Callable[[list[Node]], object] | None = None,
    executor: str | None = None,
) -> int:
    """:func:`run_node` for several nodes in one process and one context (a composed group):
    one executor spins them all (``setup`` sees them first); the first configuration error
    stops the whole group."""
    argv = list(sys.argv if args is None else args)
    rclpy.init(args=argv)
    nodes: list[Node] = []
    try:
        # SIGTERM is rclpy's (rclpy.init installs it): it shuts the context down from its own
        # thread. A Python handler runs in the main thread, and one calling try_shutdown()
        # deadlocked when it landed inside rclpy.ok(), which holds the same lock
        for factory in factories:
            nodes.append(factory())
        if setup is not None:
            setup(nodes)
        ex = make_executor(choice=executor)
        for node in nodes:
            ex.add_node(node)
        try:
            # spin_once in a loop, not spin(): the events executor's spin() in rclpy 7.1.5
            # keeps the GIL and ignores shutdown; each spin_once returns within 1 s
            while rclpy.ok():
                ex.spin_once(timeout_sec=1.0)
        except RuntimeError:
            # A signal can land inside rclpy's message conversion while shutting down; that is
            # a clean stop, anything else is a real error.
            if rclpy.ok():
                raise
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except PcrcError as e:  # bad parameters / configuration: say so in one line and stop
        print(f"pcrc node: error: {e}", file=sys.stderr)
        return CONFIG_EXIT_CODE
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
