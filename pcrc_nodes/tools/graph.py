"""Graph discovery and the "spin until a condition holds or a deadline passes" helper.

Everything here works against any ROS 2 node (pcrc's or not): it only reads the DDS graph.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from types import FrameType
from typing import NamedTuple

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.topic_endpoint_info import TopicEndpointInfo

from pcrc_nodes.tools.errors import BadNameError, TopicNotFoundError

__all__ = [
    "RosSession",
    "TopicType",
    "adapted_qos",
    "describe_topic",
    "node_names",
    "resolve_topic",
    "ros_session",
    "spin_until",
    "stop_on_signals",
    "topic_names_and_types",
    "wait_for_topic",
]

#: Reliability / durability choices of the ``--qos-*`` options; ``auto`` adapts to the publishers.
RELIABILITY = {
    "reliable": ReliabilityPolicy.RELIABLE,
    "best_effort": ReliabilityPolicy.BEST_EFFORT,
    "system_default": ReliabilityPolicy.SYSTEM_DEFAULT,
}
DURABILITY = {
    "volatile": DurabilityPolicy.VOLATILE,
    "transient_local": DurabilityPolicy.TRANSIENT_LOCAL,
    "system_default": DurabilityPolicy.SYSTEM_DEFAULT,
}


class TopicType(NamedTuple):
    """A topic and its (single) type, as the graph reports it."""

    name: str
    type: str


class RosSession(NamedTuple):
    """A private context, one node on it and a single-threaded executor spinning that node."""

    context: Context
    node: Node
    executor: Executor


@contextmanager
def ros_session(
    node_name: str, *, context: Context | None = None, args: Sequence[str] | None = None
) -> Iterator[RosSession]:
    """Create a node (and, unless given one, its own initialised ``Context``) and clean up after.

    ``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` come from the environment, as in any
    rclpy program. rclpy's own signal handlers are not installed: callers use `stop_on_signals`.
    """
    own = context is None
    ctx = Context() if context is None else context
    if own:
        rclpy.init(
            context=ctx,
            args=list(args) if args is not None else None,
            signal_handler_options=SignalHandlerOptions.NO,
        )
    node = Node(
        node_name,
        context=ctx,
        enable_rosout=False,
        start_parameter_services=False,
    )
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        yield RosSession(ctx, node, executor)
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        if own and ctx.ok():
            rclpy.shutdown(context=ctx)


@contextmanager
def stop_on_signals(
    stop: threading.Event, signals: Sequence[int] = (signal.SIGINT, signal.SIGTERM)
) -> Iterator[threading.Event]:
    """Set ``stop`` on SIGINT/SIGTERM instead of raising, restoring the old handlers after.

    The Python handlers do nothing: the interpreter's C handler writes the signal's number to
    a wakeup pipe and a watcher thread sets ``stop``. A Python handler runs in the main thread
    wherever it is, and ``stop.set()`` there deadlocked if it landed inside ``stop.wait()``,
    which holds the same lock. Only possible from the main thread; elsewhere it is a no-op
    (the caller owns signals).
    """
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    wanted = {int(s) for s in signals}
    read_fd, write_fd = os.pipe()
    os.set_blocking(write_fd, False)

    def _watch() -> None:
        while data := os.read(read_fd, 64):  # b"" once the write end is closed
            if wanted.intersection(data):
                stop.set()

    watcher = threading.Thread(target=_watch, name="pcrc-signals", daemon=True)
    watcher.start()
    old_fd = signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)

    def _handler(signum: int, frame: FrameType | None) -> None:
        pass

    previous = {s: signal.signal(s, _handler) for s in signals}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        signal.set_wakeup_fd(old_fd)
        os.close(write_fd)
        watcher.join(5.0)
        os.close(read_fd)


def spin_until(
    executor: Executor,
    predicate: Callable[[], bool],
    timeout: float | None,
    *,
    stop: threading.Event | None = None,
    period: float = 0.05,
) -> bool:
    """Spin ``executor`` until ``predicate()`` is true (True), or the deadline passes or ``stop``
    is set (False). ``timeout=None`` waits until ``stop``; the predicate is checked first."""
    deadline = None if timeout is None else time.monotonic() + timeout
    while True:
        if predicate():
            return True
        if stop is not None and stop.is_set():
            return False
        now = time.monotonic()
        if deadline is not None and now >= deadline:
            return False
        step = period if deadline is None else max(0.0, min(period, deadline - now))
        executor.spin_once(timeout_sec=step)


def resolve_topic(node: Node, topic: str) -> str:
    """The fully qualified name of ``topic`` as seen from ``node`` (``chatter`` -> ``/chatter``);
    ToolError naming the rule an invalid name breaks."""
    try:
        return str(node.resolve_topic_name(topic))
    except Exception as e:  # rclpy raises its RCLError (not importable as API) for bad names
        why = str(e).removeprefix("failed to resolve name: ").split(", at ", 1)[0]
        raise BadNameError(f"{topic!r} is not a valid topic name: {why}") from None


def topic_names_and_types(node: Node, *, include_hidden: bool = False) -> list[TopicType]:
    """Every topic in the graph with its type(s) joined by ``, `` (sorted by name)."""
    rows = []
    for name, types in node.get_topic_names_and_types():
        if not include_hidden and any(part.startswith("_") for part in name.split("/")):
            continue
        rows.append(TopicType(name, ", ".join(types)))
    return sorted(rows)


def node_names(node: Node, *, include_self: bool = False) -> list[str]:
    """Fully qualified names of the nodes in the graph, sorted (``/ns/name``)."""
    own = node.get_fully_qualified_name()
    names = set()
    for name, namespace in node.get_node_names_and_namespaces():
        fq = f"{namespace.rstrip('/')}/{name}"
        if include_self or fq != own:
            names.add(fq)
    return sorted(names)


def wait_for_topic(
    session: RosSession,
    topic: str,
    timeout: float | None,
    *,
    stop: threading.Event | None = None,
) -> TopicType:
    """Wait until ``topic`` has at least one publisher with a known type; raise
    `TopicNotFoundError` after ``timeout`` seconds. Several types on one topic are an error."""
    name = resolve_topic(session.node, topic)

    def _types() -> list[str]:
        return sorted({i.topic_type for i in session.node.get_publishers_info_by_topic(name)})

    found = spin_until(session.executor, lambda: bool(_types()), timeout, stop=stop)
    types = _types()
    if not found or not types:
        raise TopicNotFoundError(
            f"topic {name!r} has no publisher"
            + (f" after waiting {timeout:g} s" if timeout is not None else "")
            + " (check the name, and that ROS_DOMAIN_ID matches the publisher's)"
        )
    if len(types) > 1:
        raise TopicNotFoundError(f"topic {name!r} has several types {types}: cannot choose one")
    return TopicType(name, types[0])


def adapted_qos(
    publishers: Sequence[TopicEndpointInfo],
    *,
    reliability: str = "auto",
    durability: str = "auto",
    depth: int = 10,
) -> QoSProfile:
    """A subscription QoS that hears every publisher (like ``ros2 topic echo``'s choice).

    ``auto`` reliability is reliable only if every publisher offers reliable (a reliable reader
    does not match a best-effort writer); ``auto`` durability is transient-local only if every
    publisher offers it, so a latched publisher's last message is delivered to the late joiner.
    """
    offers = [p.qos_profile for p in publishers]
    if reliability == "auto":
        rel = (
            ReliabilityPolicy.RELIABLE
            if offers and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offers)
            else ReliabilityPolicy.BEST_EFFORT
        )
    else:
        rel = RELIABILITY[reliability]
    if durability == "auto":
        dur = (
            DurabilityPolicy.TRANSIENT_LOCAL
            if offers and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offers)
            else DurabilityPolicy.VOLATILE
        )
    else:
        dur = DURABILITY[durability]
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=rel, durability=dur)


def _policy(value: object) -> str:
    name = getattr(value, "name", str(value))
    return str(name).upper()


def describe_topic(node: Node, topic: str, *, verbose: bool = False) -> str:
    """``ros2 topic info [-v]``: the topic's type and its publisher and subscription counts,
    with each endpoint's node and QoS when ``verbose``."""
    name = resolve_topic(node, topic)
    pubs = node.get_publishers_info_by_topic(name)
    subs = node.get_subscriptions_info_by_topic(name)
    types = sorted({i.topic_type for i in [*pubs, *subs]})
    lines = [f"Type: {', '.join(types)}", f"Publisher count: {len(pubs)}"]
    if verbose:
        lines += ["", *_endpoints(pubs)]
    lines.append(f"Subscription count: {len(subs)}")
    if verbose:
        lines += ["", *_endpoints(subs)]
    return "\n".join(lines)


def _endpoints(infos: Sequence[TopicEndpointInfo]) -> list[str]:
    out = []
    for i in infos:
        q = i.qos_profile
        out += [
            f"Node name: {i.node_name}",
            f"Node namespace: {i.node_namespace}",
            f"Topic type: {i.topic_type}",
            f"Endpoint type: {_policy(i.endpoint_type)}",
            "QoS profile:",
            f"  Reliability: {_policy(q.reliability)}",
            f"  History (Depth): {_policy(q.history)} ({q.depth})",
            f"  Durability: {_policy(q.durability)}",
            "",
        ]
    return out
