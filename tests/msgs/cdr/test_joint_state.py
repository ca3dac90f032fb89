"""The JointState CDR codec: the bytes rclpy and a live publisher produce, the values rclpy's
deserializer gives, and malformed bytes rejected with a countable reason."""

from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.context import Context
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from pcrc_msgs_py.cdr.joint_state import (
    CdrNamedValuesEncoder,
    decode_joint_state_cdr,
    decode_named_values_cdr,
    encode_named_values,
    named_values_from_cdr,
    read_joint_state,
)
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import (
    MAX_WIRE_FLOAT,
    NamedValues,
    decode_joint_state,
    decode_named_values,
    from_named_values,
    ns_to_stamp,
    to_named_values,
)
from tests.helpers.dds import ros_context, wait_for

TS = get_typestore(Stores.ROS2_JAZZY)
JS = "sensor_msgs/msg/JointState"

# names: any text a ROS string holds (UTF-8, no NUL), unicode and lengths across alignments
texts = st.text(
    st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=9
)
#: what the decoders accept: finite, within +-MAX_WIRE_FLOAT
finite = st.floats(-MAX_WIRE_FLOAT, MAX_WIRE_FLOAT)


@st.composite
def named_values(draw: st.DrawFn) -> NamedValues:
    names = tuple(draw(st.lists(texts, max_size=6, unique=True)))
    n = len(names)
    values = tuple(draw(st.lists(finite, min_size=n, max_size=n)))
    rates = tuple(draw(st.sampled_from([(), tuple(0.5 * i for i in range(n))])))
    flags = tuple(draw(st.sampled_from([(), (1.0,) * n])))
    return NamedValues(draw(st.integers(1, 2**31 * 10**9 - 1)), names, values, rates, flags,
                       draw(texts))  # fmt: skip


def _rosbags(v: NamedValues) -> bytes:
    """The same message serialized by rosbags (an independent CDR writer, zero padding)."""
    t = TS.types
    sec, nsec = divmod(v.stamp_ns, 10**9)
    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id=v.frame
    )
    msg = t[JS](
        header=header,
        name=list(v.names),
        position=np.array(v.values, dtype=np.float64),
        velocity=np.array(v.rates, dtype=np.float64),
        effort=np.array(v.flags, dtype=np.float64),
    )
    return bytes(TS.serialize_cdr(msg, JS))


@settings(max_examples=400, deadline=None)
@given(named_values())
def test_encoding_is_what_rclpy_serializes(v: NamedValues) -> None:
    """encode_named_values writes rclpy's serialization of to_named_values(v): equal bytes
    except padding, which rclpy leaves uninitialised (the wire has zeros, as written here)."""
    mine = encode_named_values(v)
    msg = to_named_values(v)
    theirs = serialize_message(msg)
    assert deserialize_message(mine, JointState) == msg
    # rclpy's buffer may run past the message (unused, uninitialised bytes): it reads the same
    assert len(theirs) >= len(mine)
    assert deserialize_message(theirs[: len(mine)], JointState) == msg
    differ = [i for i in range(len(mine)) if mine[i] != theirs[i]]
    assert all(mine[i] == 0 for i in differ), differ  # only rclpy's unset padding differs
    assert mine == _rosbags(v)  # an independent writer agrees on every byte
    assert (
        CdrNamedValuesEncoder(v.names, v.frame).encode(v.stamp_ns, v.values, v.rates, v.flags)
        == mine
    )


@settings(max_examples=400, deadline=None)
@given(named_values())
def test_decoding_gives_what_rclpy_gives(v: NamedValues) -> None:
    """Bytes from rclpy (garbage padding) and from the encoder decode to from_named_values of
    the deserialized message."""
    msg = to_named_values(v)
    for raw in (serialize_message(msg), encode_named_values(v)):
        assert named_values_from_cdr(raw) == from_named_values(deserialize_message(raw, JointState))
        assert named_values_from_cdr(raw) == v


weird = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, 1.0, -1e308])


@st.composite
def joint_states(draw: st.DrawFn) -> JointState:
    """Any JointState, valid or not as named values (sizes, duplicates, NaN, stamps)."""
    m = JointState()
    m.header.stamp.sec = draw(st.integers(-(2**31), 2**31 - 1))
    m.header.stamp.nanosec = draw(st.integers(0, 999_999_999))
    m.name = draw(st.lists(st.sampled_from(["a", "b", "C", "", "é"]), max_size=4))
    m.position = draw(st.lists(weird, max_size=5))
    m.velocity = draw(st.lists(weird, max_size=3))
    m.effort = draw(st.lists(weird, max_size=3))
    return m


def _outcome(f: Any, arg: Any) -> Any:
    try:
        return f(arg)
    except MessageError as e:
        return ("rejected", e.reason)


@settings(max_examples=500, deadline=None)
@given(joint_states())
def test_rejections_have_the_typed_decoders_reasons(m: JointState) -> None:
    """Any JointState: the raw decoders accept what the typed ones accept, with the same
    value, and reject the rest with the same reason."""
    raw = serialize_message(m)
    assert _outcome(named_values_from_cdr, raw) == _outcome(from_named_values, m)
    assert _outcome(decode_named_values_cdr, raw) == _outcome(decode_named_values, m)
    # joint positions may hold NaN (JointPositions.select rejects it): compare the reprs
    assert repr(_outcome(decode_joint_state_cdr, raw)) == repr(_outcome(decode_joint_state, m))


SAMPLE = NamedValues(10**18 + 5, ("path_error", "bm", "bb"), (0.01, 1.0, 1.0), frame="wall")


def test_every_truncation_is_rejected_as_truncated() -> None:
    """Each proper prefix of a message is rejected (reason truncated), never a traceback."""
    raw = encode_named_values(SAMPLE)
    for k in range(len(raw)):
        with pytest.raises(MessageError) as e:
            named_values_from_cdr(raw[:k])
        assert e.value.reason == "truncated", (k, e.value)


def _patched(raw: bytes, offset: int, value: bytes) -> bytes:
    return raw[:offset] + value + raw[offset + len(value) :]


@pytest.mark.parametrize(
    ("offset", "value", "reason"),
    [
        (12, struct.pack("<I", 2**32 - 1), "truncated"),  # frame_id length past the end
        (24, struct.pack("<I", 2**31), "truncated"),  # name count past the end
        (28, struct.pack("<I", 400), "truncated"),  # name[0] length past the end
        (16, b"w\xffl", "bad_string"),  # frame_id not UTF-8
        (32, b"pa\x00h", "bad_string"),  # a NUL inside name[0]
        (42, b"X", "bad_string"),  # name[0] not NUL-terminated
        (0, b"\x05\x05", "bad_encapsulation"),
        (0, b"\x00\x00", "bad_cdr"),  # little-endian bytes marked big-endian: rclpy refuses
    ],
)
def test_malformed_bytes_are_rejected_with_a_reason(offset: int, value: bytes, reason: str) -> None:
    """Bad lengths, counts, strings and encapsulations: a MessageError naming the reason."""
    raw = encode_named_values(SAMPLE)
    assert raw[28:32] == struct.pack("<I", 11) and raw[32:43] == b"path_error\x00"  # the layout
    with pytest.raises(MessageError) as e:
        named_values_from_cdr(_patched(raw, offset, value))
    assert e.value.reason == reason


def test_a_huge_position_count_is_rejected_without_allocating() -> None:
    """A count of 2^32 - 1 float64s in a short message is truncated, not a 32 GB read."""
    raw = encode_named_values(SAMPLE)
    at = raw.index(struct.pack("<I", 3), 44)  # the position count after the names
    with pytest.raises(MessageError) as e:
        named_values_from_cdr(_patched(raw, at, struct.pack("<I", 2**32 - 1)))
    assert e.value.reason == "truncated"


def test_nan_is_rejected_as_by_the_typed_decoder() -> None:
    """NaN in position: non_finite, with the index, as from_named_values says."""
    v = NamedValues(10**9, ("a", "b"), (0.5, math.nan))
    with pytest.raises(MessageError, match=r"position\[1\] = nan") as e:
        named_values_from_cdr(encode_named_values(v))
    assert e.value.reason == "non_finite"


@settings(max_examples=1000, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.binary(max_size=120), st.sampled_from([b"\x00\x01\x00\x00", b"", b"\x00\x00\x00\x00"]))
def test_random_bytes_never_raise_anything_else(tail: bytes, head: bytes) -> None:
    """Random bytes: a value or a MessageError, nothing else (the node counts it)."""
    raw = head + tail
    for f in (named_values_from_cdr, decode_joint_state_cdr, read_joint_state):
        _outcome(f, raw)
    slow = _outcome(named_values_from_cdr, raw)  # the contract decoder's written-out path
    assert repr(_outcome(decode_named_values_cdr, raw)) == repr(
        slow if isinstance(slow, tuple) else (slow.stamp_ns, slow)
    )


def test_big_endian_cdr_is_read_through_rclpy() -> None:
    """A big-endian message (valid CDR, not what Fast DDS sends here) decodes the same."""
    msg = TS.types[JS](
        header=TS.types["std_msgs/msg/Header"](
            stamp=TS.types["builtin_interfaces/msg/Time"](sec=7, nanosec=9), frame_id="f"
        ),
        name=["a", "bb"],
        position=np.array([0.25, -1.5]),
        velocity=np.array([], dtype=np.float64),
        effort=np.array([], dtype=np.float64),
    )
    raw = bytes(TS.serialize_cdr(msg, JS, little_endian=False))
    assert raw[:2] == b"\x00\x00"
    assert named_values_from_cdr(raw) == NamedValues(7 * 10**9 + 9, ("a", "bb"), (0.25, -1.5),
                                                     frame="f")  # fmt: skip


def test_encoder_rejects_stamps_a_header_cannot_hold() -> None:
    """Negative and past-int32 stamps: a MessageError, as ns_to_stamp gives."""
    enc = CdrNamedValuesEncoder(("a",))
    for ns, reason in ((-1, "negative_stamp"), (2**31 * 10**9, "stamp_out_of_range")):
        with pytest.raises(MessageError) as e:
            enc.encode(ns, (1.0,))
        assert e.value.reason == reason


CASES = [
    SAMPLE,
    NamedValues(1, (), ()),  # every sequence empty
    NamedValues(2, ("a",), (0.5,), (0.1,), (1.0,)),  # doubles 8-aligned right after the count
    NamedValues(3, ("ab",), (0.5,)),  # doubles after 4 bytes of padding
    NamedValues(4, ("Ω", "フロー", "😀x"), (1.0, 2.0, 3.0), frame="ünï"),
]


@pytest.mark.dds  # publishes over DDS to capture the bytes
def test_the_wire_carries_exactly_these_bytes() -> None:
    """Live: a typed publisher puts exactly the encoder's bytes on the wire, and bytes
    published raw reach a typed subscriber (topic echo) as the message to_named_values
    builds."""
    with ros_context() as ctx:
        _wire(ctx)


def _wire(ctx: Context) -> None:
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ctx)
    node = Node("cdr_wire", context=ctx)
    ex.add_node(node)
    raw_in: list[bytes] = []
    typed_in: list[JointState] = []
    qos = qos_profile(QosKind.STREAM)
    node.create_subscription(JointState, "typed_out", raw_in.append, qos, raw=True)
    node.create_subscription(JointState, "raw_out", typed_in.append, qos)
    typed_pub = node.create_publisher(JointState, "typed_out", qos)
    raw_pub = node.create_publisher(JointState, "raw_out", qos)
    try:
        assert wait_for(lambda: typed_pub.get_subscription_count() > 0, 10.0, ex)
        assert wait_for(lambda: raw_pub.get_subscription_count() > 0, 10.0, ex)
        for v in CASES:
            typed_pub.publish(to_named_values(v))
            raw_pub.publish(encode_named_values(v))
        assert wait_for(lambda: len(raw_in) == len(typed_in) == len(CASES), 10.0, ex)
        assert raw_in == [encode_named_values(v) for v in CASES]
        assert typed_in == [to_named_values(v) for v in CASES]
    finally:
        node.destroy_node()
        ex.shutdown()


def test_stamps_match_ns_to_stamp() -> None:
    """The stamp written is ns_to_stamp's (sec, nanosec)."""
    raw = encode_named_values(SAMPLE)
    st_ = ns_to_stamp(SAMPLE.stamp_ns)
    assert struct.unpack_from("<iI", raw, 4) == (st_.sec, st_.nanosec)
