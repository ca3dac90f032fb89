"""Every number from the wire is range-checked before arithmetic (issue 22, item 3): every
subscription of every node, found on the built node itself, is fed messages of its type
filled with extreme finite values (+-1e300, 2**63, denormals, the integer types' bounds, numeric
strings past int64), in the shapes the decoders look for (authority arrays, named values with
the names the nodes read) and in arbitrary ones; each node's timers run after each message.
Nothing raises: out-of-range input is a counted rejection."""

from __future__ import annotations

import importlib
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rclpy.subscription import Subscription
from sensor_msgs.msg import JointState

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import reaction_from_msg
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.nodes.registry import COMPOSABLE

pytestmark = pytest.mark.dds  # builds every node in a context of its own

C4 = str(ROOT / "config" / "anbot_role_change.yaml")

#: every node class the project runs, with the parameters it needs to start in-process
NODES: dict[str, tuple[str, dict[str, Any]]] = {
    **{exe: (path, {}) for exe, path in COMPOSABLE.items()},
    "pcrc-tracker": (COMPOSABLE["pcrc-tracker"], {"case_study": C4, "component": "a"}),
    "pcrc-aggregator": (COMPOSABLE["pcrc-aggregator"], {"case_study": C4}),
    "pcrc-arbiter": (COMPOSABLE["pcrc-arbiter"], {"case_study": C4}),
    "pcrc-mux": (
        "pcrc_nodes.nodes.mux_node:MuxNode",
        {
            "sources": ["operator", "planner"],
            "source_topics": ["cmd/operator", "cmd/planner"],
            "source_roles": ["HUMAN", "ROBOT"],
        },
    ),
    "pcrc-jexo-assist": ("pcrc_nodes.nodes.jexo_assist_node:JexoAssistNode", {}),
    "pcrc-jexo-sim": ("pcrc_nodes.nodes.jexo_sim_node:JexoSimNode", {}),
}

EXTREME_FLOATS = [1e300, -1e300, -1.0, float(2**63), -float(2**63), 5e-324, -5e-324, 2.2e-308,
                  1.7976931348623157e308, -0.0, 0.0, 1.0, 0.5]  # fmt: skip
F32 = [3.4e38, -3.4e38, 1.4e-45, 1e-40, -0.0, 0.0, 1.0]  # what a float32 field can hold
#: the name sets one decoder reads together (a reaction, a joint state, a tracker's signals...)
GROUPS = [
    ["kind", "lead_s", "increase_pct", "baseline", "peak", "has_force", "decided_s"],
    ["kind", "lead_s", "increase_pct", "baseline", "peak", "has_force"],
    ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
     "wrist_2_joint", "wrist_3_joint"],
    ["C"], ["a"], ["a", "bm", "bb"], ["path_error", "bm", "accountable"], ["sum"], ["tare"],
    ["w", "F", "theta", "p"], ["grip_sum"],
]  # fmt: skip
BIG_STRINGS = ["1e300", str(2**63), str(2**64), "-1", str(-(2**63) - 1), "9" * 40, "nan",
               "inf", "0x10", " 7", "", "0"]  # fmt: skip
#: the names the nodes' named-values decoders look for, and the authority strings
NAMES = ["kind", "lead_s", "increase_pct", "baseline", "peak", "has_force", "decided_s", "C",
         "a", "w", "F", "theta", "p", "path_error", "bm", "bb", "accountable", "sum", "tare",
         "grip_sum", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
         "wrist_1_joint", "wrist_2_joint", "wrist_3_joint", "x", ""]  # fmt: skip
STRINGS = [*BIG_STRINGS, *NAMES, "HUMAN", "ROBOT", "pcrc/authority", "mono8", "/arbiter"]

_INT_BOUNDS = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
    "byte": (0, 255),
    "octet": (0, 255),
    "char": (0, 255),
}


def _ints(kind: str) -> st.SearchStrategy[int]:
    lo, hi = _INT_BOUNDS[kind]
    return st.one_of(st.sampled_from([lo, hi, 0, 1, -1 if lo < 0 else 2]), st.integers(lo, hi))


def _scalar(kind: str) -> st.SearchStrategy[Any]:
    if kind == "double":
        return st.sampled_from(EXTREME_FLOATS)
    if kind == "float":
        return st.sampled_from(F32)
    if kind == "boolean":
        return st.booleans()
    if kind == "string":
        return st.sampled_from(STRINGS)
    if kind in _INT_BOUNDS:
        return _ints(kind)
    raise KeyError(kind)


def _field(kind: str, depth: int) -> st.SearchStrategy[Any]:
    if kind.startswith("sequence<"):
        inner = kind[len("sequence<") : -1].split(",")[0]
        if inner in ("uint8", "octet", "byte"):
            return st.one_of(st.binary(max_size=200), st.just(bytes(160)))
        return st.lists(_field(inner, depth), max_size=8)
    if kind.endswith("]"):
        inner, n = kind[:-1].split("[")
        return st.lists(_field(inner, depth), min_size=int(n), max_size=int(n))
    if "/" in kind:
        pkg, name = kind.split("/")
        return messages(getattr(importlib.import_module(f"{pkg}.msg"), name), depth + 1)
    return _scalar(kind)


@st.composite
def _filled(draw: st.DrawFn, msg_type: type, depth: int) -> Any:
    m = msg_type()
    if depth > 4:
        return m
    for name, kind in msg_type.get_fields_and_field_types().items():
        setattr(m, name, draw(_field(kind, depth)))
    return m


def messages(msg_type: type, depth: int = 0) -> st.SearchStrategy[Any]:
    """Messages of ``msg_type`` with every field extreme; for the shapes the decoders parse,
    also well-formed ones holding extreme numbers."""
    base = _filled(msg_type, depth)
    if depth == 0 and msg_type is DiagnosticArray:
        return st.one_of(base, authority_arrays())
    if depth == 0 and msg_type is JointState:
        return st.one_of(base, named_values())
    return base


@st.composite
def authority_arrays(draw: st.DrawFn) -> DiagnosticArray:
    """An authority message in shape, with extreme stamp, seq, epoch, Omega and sig."""
    arr = draw(_filled(DiagnosticArray, 1))
    st_ = DiagnosticStatus(name="pcrc/authority", message=draw(st.sampled_from(["HUMAN", "ROBOT"])))
    st_.hardware_id = draw(st.sampled_from(["/arbiter", "/jexo/arbiter", ""]))
    keys = ["seq", "Omega", "model", "reason", "epoch", "sig"]
    st_.values = [
        KeyValue(
            key=k,
            value=draw(
                st.sampled_from(
                    [*BIG_STRINGS, repr(draw(st.sampled_from(EXTREME_FLOATS))), "model: x"]
                )
            ),
        )
        for k in keys
    ]
    arr.status = [st_]
    return arr


@st.composite
def named_values(draw: st.DrawFn) -> JointState:
    """A named-values JointState carrying names the nodes read, every value extreme."""
    m = draw(_filled(JointState, 1))
    group = draw(st.sampled_from(GROUPS))
    extra = draw(st.lists(st.sampled_from(NAMES), max_size=4))
    names = list(dict.fromkeys([*group, *extra]))
    m.name = names
    kinds = st.sampled_from([1.0, -1.0, 0.0, 1e300])  # mostly a valid reaction kind
    m.position = [draw(kinds if n == "kind" else st.sampled_from(EXTREME_FLOATS)) for n in names]
    m.header.stamp.sec = draw(st.one_of(st.integers(1, 2**31 - 1), _ints("int32")))
    m.velocity = []
    m.effort = []
    return m


def _build(context: Context, exe: str) -> Node:
    path, params = NODES[exe]
    mod, cls = path.split(":")
    factory = getattr(importlib.import_module(mod), cls)
    node: Node = factory(
        context=context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )
    return node


def _deliver(sub: Subscription, msg: Any) -> None:
    payload = serialize_message(msg) if sub.raw else msg
    if sub._callback_type is Subscription.CallbackType.WithMessageInfo:
        sub.callback(payload, {"received_timestamp": 2**63 - 1, "source_timestamp": 0})
    else:
        sub.callback(payload)


def _feed_one(sub: Subscription, timers: list[Any]) -> None:
    @FEED
    @given(messages(sub.msg_type))
    def feed(msg: Any) -> None:
        _deliver(sub, msg)
        for t in timers:
            t.callback()

    feed()


FEED = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))


@pytest.mark.parametrize("exe", sorted(NODES))
def test_no_subscription_of_any_node_crashes_on_extreme_numbers(context: Context, exe: str) -> None:
    """Per node, per subscription: generated extreme messages through its callback, then the
    node's timers; nothing raises."""
    node = _build(context, exe)
    try:
        subs = list(node.subscriptions)
        timers = list(node.timers)
        for sub in subs:
            _feed_one(sub, timers)
    finally:
        node.destroy_node()


def test_a_reaction_decided_at_1e300_is_a_counted_rejection(context: Context) -> None:
    """The probe's crash: one grip/reaction with decided_s = 1e300 raised OverflowError in the
    assist node (four of them used up its restarts). Now the decoder refuses it, and the node
    counts it."""
    m = JointState(
        name=["kind", "lead_s", "increase_pct", "baseline", "peak", "has_force", "decided_s"],
        position=[1.0, 0.2, 500.0, 100.0, 600.0, 1.0, 1e300],
    )
    m.header.stamp.sec = 5
    with pytest.raises(MessageError, match="out_of_range"):
        reaction_from_msg(m)
    later = JointState(name=m.name, position=[*m.position[:6], 1e20])  # finite, past any stamp
    later.header.stamp.sec = 5
    with pytest.raises(MessageError, match="decided_s = 1e"):
        reaction_from_msg(later)
    node = _build(context, "pcrc-jexo-assist")
    try:
        on_reaction = {s.topic_name: s.callback for s in node.subscriptions}["/grip/reaction"]
        on_reaction(m)  # through subscribe(), as the node takes it
        on_reaction(later)
        assert node.health.rejected == {"reaction.out_of_range": 2}  # type: ignore[attr-defined]
    finally:
        node.destroy_node()
