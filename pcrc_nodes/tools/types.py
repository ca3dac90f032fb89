"""Message classes by type name, rosbags type descriptions, and QoS between rclpy and rosbags.

rclpy names types ``pkg/msg/Type``; rosbags' ROS2_JAZZY typestore describes every type of the
standard interfaces. A type the typestore lacks (a foreign package's message) is described from
the rclpy class itself, so any topic whose Python message package is importable can be recorded.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterable
from typing import Any

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from pcrc_nodes.tools.errors import UnknownTypeError

__all__ = [
    "get_message",
    "jazzy_typestore",
    "msg_text",
    "qos_from_bag",
    "qos_to_bag",
    "typestore_for",
]

_TYPE_RE = re.compile(r"^(?P<pkg>\w+)/(?P<kind>msg|srv|action)/(?P<name>\w+)$")


def get_message(type_name: str) -> Any:
    """The rclpy message class of ``pkg/msg/Type`` (``pkg/Type`` accepted too)."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    m = _TYPE_RE.match("/".join(parts))
    if m is None:
        raise UnknownTypeError(f"{type_name!r} is not a message type name (expected pkg/msg/Type)")
    try:
        module = importlib.import_module(f"{m['pkg']}.{m['kind']}")
        cls = getattr(module, m["name"])
    except (ImportError, AttributeError):
        raise UnknownTypeError(
            f"message type {type_name!r} is not installed (no Python module {m['pkg']}.{m['kind']})"
        ) from None
    return cls


def jazzy_typestore() -> Typestore:
    """A fresh ROS2_JAZZY typestore (registering foreign types into it stays local)."""
    return get_typestore(Stores.ROS2_JAZZY)


_IDL_TO_MSG = {
    "boolean": "bool",
    "octet": "byte",
    "float": "float32",
    "double": "float64",
    "long double": "float64",
}


def _field_type(idl: str) -> tuple[str, list[str]]:
    """Turn one rclpy field type (``sequence<double, 3>``, ``int8[4]``, ``pkg/Type``) into the
    .msg spelling, returning it with the nested message types it refers to."""
    seq = re.match(r"^sequence<(.+?)(?:, (\d+))?>$", idl)
    if seq:
        inner, deps = _field_type(seq[1])
        return (f"{inner}[<={seq[2]}]" if seq[2] else f"{inner}[]"), deps
    arr = re.match(r"^(.+)\[(\d+)\]$", idl)
    if arr:
        inner, deps = _field_type(arr[1])
        return f"{inner}[{arr[2]}]", deps
    if "/" in idl:
        pkg, name = idl.split("/")
        return f"{pkg}/{name}", [f"{pkg}/msg/{name}"]
    bounded = re.match(r"^(w?string)<(\d+)>$", idl)
    if bounded:
        return f"{bounded[1]}<={bounded[2]}", []
    return _IDL_TO_MSG.get(idl, idl), []


def msg_text(type_name: str) -> tuple[str, list[str]]:
    """The .msg definition of an installed rclpy message type (fields only) and its nested
    types. Constants are left out: they do not enter the RIHS01 hash or the wire format."""
    cls = get_message(type_name)
    lines, deps = [], []
    for field, idl in cls.get_fields_and_field_types().items():
        spelled, nested = _field_type(idl)
        lines.append(f"{spelled} {field}")
        deps += nested
    return "\n".join(lines) + "\n", deps


def typestore_for(type_names: Iterable[str], store: Typestore | None = None) -> Typestore:
    """A typestore that describes every type in ``type_names`` (and what they nest), starting
    from ROS2_JAZZY and adding missing ones from the installed rclpy classes."""
    store = store if store is not None else jazzy_typestore()
    pending = [t for t in type_names if t not in store.fielddefs]
    seen: set[str] = set()
    while pending:
        name = pending.pop()
        if name in seen or name in store.fielddefs:
            continue
        seen.add(name)
        text, deps = msg_text(name)
        store.register(get_types_from_msg(text, name))
        pending += [d for d in deps if d not in store.fielddefs]
    return store


def _qos_time(d: Duration) -> QosTime:
    ns = int(d.nanoseconds)
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def qos_to_bag(q: QoSProfile) -> Qos:
    """An rclpy profile (e.g. a publisher's offered QoS) as rosbags' `Qos` for bag metadata."""
    return Qos(
        history=QosHistory(int(q.history)),
        depth=int(q.depth),
        reliability=QosReliability(int(q.reliability)),
        durability=QosDurability(int(q.durability)),
        deadline=_qos_time(q.deadline),
        lifespan=_qos_time(q.lifespan),
        liveliness=QosLiveliness(int(q.liveliness)),
        liveliness_lease_duration=_qos_time(q.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(q.avoid_ros_namespace_conventions),
    )


def _duration(t: QosTime) -> Duration:
    return Duration(nanoseconds=int(t.sec) * 1_000_000_000 + int(t.nsec))


def qos_from_bag(offers: Iterable[Qos], *, default_depth: int = 10) -> QoSProfile:
    """The publisher QoS to replay a topic with: reliable keep-last unless every recorded offer
    was best effort, transient-local only if every offer was (as rosbag2 adapts offers).
    Without recorded offers: reliable, volatile, keep-last ``default_depth``."""
    offers = list(offers)
    rel = ReliabilityPolicy.RELIABLE
    if offers and all(o.reliability == QosReliability.BEST_EFFORT for o in offers):
        rel = ReliabilityPolicy.BEST_EFFORT
    dur = DurabilityPolicy.VOLATILE
    if offers and all(o.durability == QosDurability.TRANSIENT_LOCAL for o in offers):
        dur = DurabilityPolicy.TRANSIENT_LOCAL
    profile = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=default_depth, reliability=rel, durability=dur
    )
    if len(offers) == 1:
        o = offers[0]
        if o.history == QosHistory.KEEP_LAST and o.depth > 0:
            profile.depth = o.depth
        if o.liveliness in (QosLiveliness.AUTOMATIC, QosLiveliness.MANUAL_BY_TOPIC):
            profile.liveliness = LivelinessPolicy(o.liveliness.value)
    return profile
