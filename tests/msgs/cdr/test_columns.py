"""The CDR field reader: its schemas are the Jazzy definitions, it reads what rclpy writes
(grouped or one by one), falls back where it must, and rejects malformed bytes with a reason."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype
from sensor_msgs.msg import Image, JointState, Joy, Range
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension

from pcrc_msgs_py.cdr import SCHEMAS, MessageError
from pcrc_msgs_py.cdr import columns as cdr

STORE = get_typestore(Stores.ROS2_JAZZY)


def _expand(msgtype: str) -> tuple[tuple[str, Any], ...]:
    """rosbags' Jazzy definition of ``msgtype`` in the schema notation of :mod:`cdr`."""

    def one(node: Any) -> Any:
        kind, rest = node
        if kind == Nodetype.BASE:
            return rest[0]
        if kind == Nodetype.NAME:
            return _expand(rest)
        elem = one(rest[0])
        if kind == Nodetype.SEQUENCE:
            return ("seq", elem)
        return ("array", elem, rest[1])

    return tuple((name, one(node)) for name, node in STORE.fielddefs[msgtype][1])


@pytest.mark.parametrize("msgtype", sorted(SCHEMAS))
def test_schemas_are_the_jazzy_definitions(msgtype: str) -> None:
    """Every schema has the fields, types and order of rosbags' Jazzy type store (the one
    liberty: a struct sequence that must be empty, MultiArrayLayout.dim)."""
    ours = SCHEMAS[msgtype]
    theirs = _expand(msgtype)
    if msgtype == "std_msgs/msg/Float64MultiArray":
        assert theirs[0][1][0][1][0] == "seq"  # dim: a sequence of MultiArrayDimension
        theirs = ((theirs[0][0], (("dim", ("seq", "empty")), theirs[0][1][1])), theirs[1])
    assert ours == theirs


def _decode_one(msg: Any, msgtype: str) -> cdr.Group:
    raw = serialize_message(msg)
    out = cdr.decode(raw, [0], [len(raw)], SCHEMAS[msgtype])
    assert out.errors == [] and out.fallback == [] and len(out.groups) == 1
    return out.groups[0]


finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
#: ROS strings are C strings: no NUL inside; UTF-8 text, so no lone surrogates (rclpy refuses
#: to serialize them: a generated '\ud800' frame failed the test in a clean-clone run)
text = st.text(
    alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12
)
names = st.lists(text, max_size=7)


@settings(max_examples=40, deadline=None)
@given(
    sec=st.integers(-(2**31), 2**31 - 1),
    nsec=st.integers(0, 999_999_999),
    frame=text,
    names=names,
    data=st.data(),
)
def test_joint_state_reads_what_rclpy_writes(
    sec: int, nsec: int, frame: str, names: list[str], data: st.DataObject
) -> None:
    """JointState: stamp, frame, names and the three float64 sequences, any lengths."""
    m = JointState()
    m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id = sec, nsec, frame
    m.name = names
    m.position = data.draw(st.lists(finite, max_size=7))
    m.velocity = data.draw(st.lists(finite, max_size=3))
    g = _decode_one(m, "sensor_msgs/msg/JointState")
    assert g.numbers["header.stamp.sec"][0, 0] == sec
    assert g.numbers["header.stamp.nanosec"][0, 0] == nsec
    assert g.strings["header.frame_id"] == frame
    assert g.strings["name"] == tuple(names)
    assert g.numbers["position"][0].tolist() == list(m.position)
    assert g.numbers["velocity"][0].tolist() == list(m.velocity)
    assert g.numbers["effort"].shape == (1, 0)


@settings(max_examples=25, deadline=None)
@given(frame=text, v=st.lists(finite, min_size=7, max_size=7))
def test_pose_and_wrench_read_what_rclpy_writes(frame: str, v: list[float]) -> None:
    """PoseStamped and WrenchStamped: every float64 at its offset after any frame id."""
    p = PoseStamped()
    p.header.frame_id = frame
    pp, po = p.pose.position, p.pose.orientation
    pp.x, pp.y, pp.z, po.x, po.y, po.z, po.w = v
    g = _decode_one(p, "geometry_msgs/msg/PoseStamped")
    got = [g.numbers[f"pose.position.{a}"][0, 0] for a in "xyz"]
    got += [g.numbers[f"pose.orientation.{a}"][0, 0] for a in "xyzw"]
    assert got == v
    w = WrenchStamped()
    w.header.frame_id = frame
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = v[:3]
    w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = v[3:6]
    g = _decode_one(w, "geometry_msgs/msg/WrenchStamped")
    assert [g.numbers[f"wrench.force.{a}"][0, 0] for a in "xyz"] == v[:3]
    assert [g.numbers[f"wrench.torque.{a}"][0, 0] for a in "xyz"] == v[3:6]


@settings(max_examples=25, deadline=None)
@given(
    axes=st.lists(st.floats(width=32, allow_nan=False), max_size=5),
    buttons=st.lists(st.integers(-(2**31), 2**31 - 1), max_size=9),
    frame=text,
    r=st.floats(width=32, allow_nan=False),
    vx=finite,
)
def test_joy_odometry_range_read_what_rclpy_writes(
    axes: list[float], buttons: list[int], frame: str, r: float, vx: float
) -> None:
    """Joy's float32 and int32 sequences, Odometry's twist behind two 36-float covariances,
    Range's float32 after a uint8."""
    j = Joy()
    j.header.frame_id, j.axes, j.buttons = frame, axes, buttons
    g = _decode_one(j, "sensor_msgs/msg/Joy")
    assert g.numbers["axes"][0].tolist() == axes
    assert g.numbers["buttons"][0].tolist() == buttons
    o = Odometry()
    o.header.frame_id, o.child_frame_id = frame, frame + "x"
    o.twist.twist.linear.x = vx
    o.pose.covariance[35] = 7.0
    g = _decode_one(o, "nav_msgs/msg/Odometry")
    assert g.numbers["twist.twist.linear.x"][0, 0] == vx
    assert g.numbers["pose.covariance"][0, 35] == 7.0
    assert g.strings["child_frame_id"] == frame + "x"
    rg = Range()
    rg.header.frame_id, rg.radiation_type, rg.range = frame, 1, r
    g = _decode_one(rg, "sensor_msgs/msg/Range")
    assert g.numbers["range"][0, 0] == np.float32(r)
    assert g.numbers["radiation_type"][0, 0] == 1


def test_image_bool_and_float64_multi_array() -> None:
    """Image's uint8 data, Bool, and Float64MultiArray with an empty layout."""
    im = Image()
    im.height, im.width, im.encoding, im.step = 10, 16, "mono8", 16
    im.data = bytes(range(160))
    g = _decode_one(im, "sensor_msgs/msg/Image")
    assert g.numbers["data"][0].tolist() == list(range(160))
    assert g.strings["encoding"] == "mono8"
    b = Bool()
    b.data = True
    assert _decode_one(b, "std_msgs/msg/Bool").numbers["data"][0, 0] == 1
    f = Float64MultiArray()
    f.data = [1.5, -2.0]
    g = _decode_one(f, "std_msgs/msg/Float64MultiArray")
    assert g.numbers["data"][0].tolist() == [1.5, -2.0]


def test_a_non_empty_struct_sequence_falls_back() -> None:
    """A layout with dimensions is left to the full decoder."""
    f = Float64MultiArray()
    f.layout.dim = [MultiArrayDimension(label="x", size=2, stride=2)]
    f.data = [1.0, 2.0]
    raw = serialize_message(f)
    out = cdr.decode(raw, [0], [len(raw)], SCHEMAS["std_msgs/msg/Float64MultiArray"])
    assert out.fallback == [0] and out.groups == [] and out.errors == []


def _joint_states(n: int) -> tuple[bytes, list[int], list[int], list[JointState]]:
    msgs, blob, starts, ends = [], b"", [], []
    for i in range(n):
        m = JointState()
        m.header.stamp.sec, m.header.stamp.nanosec = i, 1000 * i
        m.header.frame_id = "base" if i % 3 else "b"  # two layouts (and lengths) interleaved
        m.name = ["a", "bb"] if i % 5 else ["bb", "a"]  # same length, other bytes
        m.position = [float(i), -float(i)]
        raw = serialize_message(m)
        starts.append(len(blob))
        blob += raw
        ends.append(len(blob))
        msgs.append(m)
    return blob, starts, ends, msgs


def test_messages_of_several_layouts_are_grouped_and_each_read_right() -> None:
    """Interleaved layouts: each message lands in the group of its own layout, with its own
    stamp, names and values, whatever the group."""
    blob, starts, ends, msgs = _joint_states(40)
    out = cdr.decode(blob, starts, ends, SCHEMAS["sensor_msgs/msg/JointState"])
    assert out.errors == [] and out.fallback == [] and out.count == 40
    assert len(out.groups) == 4
    seen = set()
    for g in out.groups:
        for row, i in enumerate(g.index.tolist()):
            m = msgs[i]
            assert g.numbers["header.stamp.sec"][row, 0] == m.header.stamp.sec
            assert g.numbers["header.stamp.nanosec"][row, 0] == m.header.stamp.nanosec
            assert g.strings["header.frame_id"] == m.header.frame_id
            assert g.strings["name"] == tuple(m.name)
            assert g.numbers["position"][row].tolist() == list(m.position)
            seen.add(i)
    assert seen == set(range(40))
    few = cdr.decode(blob, starts, ends, SCHEMAS["sensor_msgs/msg/JointState"], max_templates=1)
    assert few.count == 40 and sorted(i for g in few.groups for i in g.index.tolist()) == list(
        range(40)
    )


def test_every_truncation_is_rejected_with_a_reason() -> None:
    """Each prefix shorter than the message's content is a counted 'truncated' rejection,
    never an exception, and nothing past the given end is read; the content ends where CDR's
    alignment (relative to the payload, after the 4-byte header) puts it."""
    m = JointState()
    m.header.frame_id = "base"
    m.name = ["shoulder", "elbow"]
    m.position = [1.0, 2.0]
    raw = serialize_message(m)  # Fast CDR may append unset bytes after the content
    # header 4 | stamp 8 | "base" 4+5, pad 3 | count 4 | "shoulder" 4+9, pad 3 | "elbow" 4+6,
    # pad 2 | count 4 | 2 float64 (8-aligned from byte 4: at 60) 16 | 2 empty counts 8
    content = 4 + 8 + 9 + 3 + 4 + 13 + 3 + 10 + 2 + 4 + 16 + 8
    assert content == 84 <= len(raw)
    schema = SCHEMAS["sensor_msgs/msg/JointState"]
    blob = raw + raw  # bytes after each prefix, so a reader running past its end would see them
    for n in range(len(raw) + 1):
        out = cdr.decode(blob, [len(raw)], [len(raw) + n], schema)
        if n < content:
            assert out.groups == [] and [e[1] for e in out.errors] == ["truncated"], n
        else:
            assert out.count == 1 and out.errors == [], n
            assert out.groups[0].numbers["position"][0].tolist() == [1.0, 2.0]


def test_wrong_lengths_and_headers_are_rejected_with_their_reasons() -> None:
    """A string or sequence count past the end, a string without its NUL, and an unknown
    encapsulation are each rejected with their reason; big-endian CDR falls back."""
    m = JointState()
    m.header.frame_id = "base"
    m.position = [1.0]
    raw = bytearray(serialize_message(m))
    schema = SCHEMAS["sensor_msgs/msg/JointState"]

    def reasons(b: bytes) -> tuple[list[str], list[int]]:
        out = cdr.decode(b, [0], [len(b)], schema)
        return [e[1] for e in out.errors], out.fallback

    long_string = bytearray(raw)
    long_string[12:16] = (10**6).to_bytes(4, "little")  # frame_id length
    assert reasons(bytes(long_string)) == (["truncated"], [])
    no_nul = bytearray(raw)
    no_nul[16 + 4] = ord("x")  # "base\0" -> "basex"
    assert reasons(bytes(no_nul)) == (["bad_string"], [])
    no_nul_empty = bytearray(raw)
    no_nul_empty[12:20] = (1).to_bytes(4, "little") + b"x\0\0\0"  # length 1, byte "x"
    assert reasons(bytes(no_nul_empty)) == (["bad_string"], [])
    big_count = bytearray(raw)
    big_count[28:32] = (2**31).to_bytes(4, "little")  # position count (after 0 names at 24)
    assert reasons(bytes(big_count)) == (["truncated"], [])
    assert reasons(b"\x07\x07\x00\x00" + bytes(raw[4:])) == (["bad_encapsulation"], [])
    assert reasons(b"\x00\x00\x00\x00" + bytes(raw[4:])) == ([], [0])


def test_a_zero_length_string_reads_as_empty_as_rclpy_reads_it() -> None:
    """A string whose length field is 0 (no NUL; Fast CDR writes 1 for ""): rclpy's
    deserialize_message reads "", and so do decode, read and read_all, the fields after it
    intact."""
    from rclpy.serialization import deserialize_message

    m = JointState()
    m.header.frame_id = "base"
    m.name = ["a", "bb"]
    m.position = [1.0, 2.0]
    raw = serialize_message(m)
    assert raw[12:16] == (5).to_bytes(4, "little") and raw[16:21] == b"base\0"
    zero = raw[:12] + (0).to_bytes(4, "little") + raw[24:]  # frame_id: length 0, no bytes
    ref = deserialize_message(zero, JointState)
    assert ref.header.frame_id == "" and list(ref.name) == ["a", "bb"]
    schema = SCHEMAS["sensor_msgs/msg/JointState"]
    got = cdr.read(zero, 0, len(zero), schema)
    assert got["header.frame_id"] == ref.header.frame_id
    assert got["name"] == tuple(ref.name) and got["position"] == tuple(ref.position)
    out = cdr.decode(zero, [0], [len(zero)], schema)
    assert out.errors == [] and out.fallback == []
    assert out.groups[0].strings["header.frame_id"] == ""
    assert out.groups[0].numbers["position"].tolist() == [list(ref.position)]
    blob, starts, ends = _concat([zero, raw, zero])
    rows = cdr.read_all(blob, starts, ends, schema)
    assert rows.errors == [] and [r["header.frame_id"] for r in rows.values] == ["", "base", ""]
    assert all(r["name"] == ("a", "bb") for r in rows.values)
    m = JointState()
    m.header.frame_id = "base"
    m.name = ["", "bb"]
    one = serialize_message(m)
    assert one[28:33] == (1).to_bytes(4, "little") + b"\0"  # "": length 1, NUL (+ padding)
    names = one[:28] + (0).to_bytes(4, "little") + one[36:]  # names[0]: length 0
    ref = deserialize_message(names, JointState)
    assert list(ref.name) == ["", "bb"]
    assert cdr.read(names, 0, len(names), schema)["name"] == ("", "bb")
    blob, starts, ends = _concat([names, one, names])
    rows = cdr.read_all(blob, starts, ends, schema)
    assert rows.errors == [] and [r["name"] for r in rows.values] == [("", "bb")] * 3


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=120), st.sampled_from(sorted(SCHEMAS)))
def test_garbage_never_raises(payload: bytes, msgtype: str) -> None:
    """Random bytes are decoded, rejected with a reason or left to the full decoder; the
    reader itself never raises."""
    out = cdr.decode(payload, [0], [len(payload)], SCHEMAS[msgtype])
    assert out.count + len(out.errors) + len(out.fallback) == 1
    for _i, reason, _detail in out.errors:
        assert reason in {"truncated", "bad_string", "bad_encapsulation"}


_KV = st.tuples(text, text)
_STATUS = st.tuples(st.integers(0, 255), text, text, text, st.lists(_KV, max_size=4))


def _diagnostic_array(sec: int, frame: str, statuses: list[Any]) -> Any:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    arr = DiagnosticArray()
    arr.header.stamp.sec, arr.header.frame_id = sec, frame
    for level, name, message, hw, values in statuses:
        s = DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id=hw)
        s.values = [KeyValue(key=k, value=v) for k, v in values]
        arr.status.append(s)
    return arr


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), text, st.lists(_STATUS, max_size=3))
def test_diagnostic_array_reads_what_rosbags_reads(
    sec: int, frame: str, statuses: list[Any]
) -> None:
    """A DiagnosticArray (sequences of structs holding strings) written by rclpy: `read` and
    `decode` give every field rosbags' own deserializer gives."""
    raw = serialize_message(_diagnostic_array(sec, frame, statuses))
    ref = STORE.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray")
    schema = SCHEMAS["diagnostic_msgs/msg/DiagnosticArray"]
    m = cdr.read(raw, 0, len(raw), schema)
    assert m["header.stamp.sec"] == (ref.header.stamp.sec,)
    assert m["header.frame_id"] == ref.header.frame_id
    assert len(ref.status) == len(statuses)
    for i, s in enumerate(ref.status):
        p = f"status[{i}]."
        assert m[p + "level"] == (int(s.level) & 0xFF,)  # an octet; rosbags reads it signed
        assert (m[p + "name"], m[p + "message"], m[p + "hardware_id"]) == (
            s.name,
            s.message,
            s.hardware_id,
        )
        got = [(m[f"{p}values[{k}].key"], m[f"{p}values[{k}].value"]) for k in range(len(s.values))]
        assert got == [(v.key, v.value) for v in s.values]
        assert f"{p}values[{len(s.values)}].key" not in m
    assert f"status[{len(ref.status)}].name" not in m
    out = cdr.decode(raw, [0], [len(raw)], schema)
    assert out.count == 1 and out.groups[0].strings == {
        k: v for k, v in m.items() if isinstance(v, str)
    }


def test_a_truncated_diagnostic_array_is_rejected_with_a_reason() -> None:
    """Every prefix of a DiagnosticArray short of its content is rejected as truncated (by
    `decode`, counted; by `read`, a CdrError), and a status count past the end is too."""
    raw = serialize_message(
        _diagnostic_array(7, "f", [(1, "pcrc/authority", "ROBOT", "/a", [("reason", "model: x")])])
    )
    schema = SCHEMAS["diagnostic_msgs/msg/DiagnosticArray"]
    full = cdr.walk(raw, 0, len(raw), schema).end
    for n in range(full):
        out = cdr.decode(raw, [0], [n], schema)
        assert [e[1] for e in out.errors] == ["truncated"], n
        with pytest.raises(MessageError, match="truncated"):
            cdr.read(raw, 0, n, schema)
    huge = bytearray(raw)
    huge[20:24] = (2**31).to_bytes(4, "little")  # the status count, after "f\0" + padding
    with pytest.raises(MessageError, match="status: 2147483648 elements"):
        cdr.read(bytes(huge), 0, len(huge), schema)


def _concat(raws: list[bytes]) -> tuple[bytes, list[int], list[int]]:
    blob, starts, ends = b"", [], []
    for r in raws:
        starts.append(len(blob))
        blob += r
        ends.append(len(blob))
    return blob, starts, ends


def _one_by_one(blob: bytes, starts: list[int], ends: list[int], schema: Any) -> list[Any]:
    out: list[Any] = []
    for s, e in zip(starts, ends, strict=True):
        try:
            out.append(cdr.read(blob, s, e, schema))
        except MessageError as err:
            out.append(err.reason)
        except cdr.UnsupportedError:
            out.append("fallback")
    return out


def _lockstep(blob: bytes, starts: list[int], ends: list[int], schema: Any) -> list[Any]:
    rows = cdr.read_all(blob, starts, ends, schema)
    got: list[Any] = list(rows.values)
    for i, reason, _ in rows.errors:
        assert got[i] is None
        got[i] = reason
    for i in rows.fallback:
        assert got[i] is None
        got[i] = "fallback"
    return got


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 2**31 - 1), text, st.lists(_STATUS, max_size=3)),
        min_size=1,
        max_size=6,
    ),
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 400), st.integers(0, 255)), max_size=4),
)
def test_lockstep_reading_equals_reading_one_by_one(msgs: list[Any], damage: list[Any]) -> None:
    """Messages of different string lengths and sequence counts, some cut short or with a
    byte changed: read_all gives each what read gives it alone, or the same reason."""
    raws = [serialize_message(_diagnostic_array(*m)) for m in msgs]
    for k, at, byte in damage:
        if k < len(raws) and raws[k]:
            r = bytearray(raws[k])
            r[at % len(r)] = byte
            raws[k] = bytes(r[: len(r) - at % 7])
    blob, starts, ends = _concat(raws)
    schema = SCHEMAS["diagnostic_msgs/msg/DiagnosticArray"]
    assert _lockstep(blob, starts, ends, schema) == _one_by_one(blob, starts, ends, schema)


def test_lockstep_reading_of_other_types_and_chosen_fields() -> None:
    """JointStates (string sequences, some empty) and Float64MultiArrays (a struct sequence
    that must be empty) read in lockstep as one by one; ``fields`` keeps only those asked."""
    blob, starts, ends, _ = _joint_states(12)
    js = JointState()
    js.position = [1.0]
    raw = serialize_message(js)  # no names: an empty string sequence
    blob2, s2, e2 = _concat([blob, raw])
    starts2, ends2 = [*starts, s2[1]], [*ends, e2[1]]
    schema = SCHEMAS["sensor_msgs/msg/JointState"]
    assert _lockstep(blob2, starts2, ends2, schema) == _one_by_one(blob2, starts2, ends2, schema)
    f = Float64MultiArray()
    f.data = [1.5]
    g = Float64MultiArray()
    g.layout.dim = [MultiArrayDimension(label="x", size=1, stride=1)]
    fb, fs, fe = _concat([serialize_message(f), serialize_message(g)])
    schema = SCHEMAS["std_msgs/msg/Float64MultiArray"]
    assert _lockstep(fb, fs, fe, schema) == [_one_by_one(fb, fs, fe, schema)[0], "fallback"]
    rows = cdr.read_all(blob, starts, ends, SCHEMAS["sensor_msgs/msg/JointState"], ["name"])
    assert all(set(v or {}) == {"name"} for v in rows.values)


def test_lockstep_reading_checks_every_string_utf8() -> None:
    """A string that is not UTF-8 rejects its message even when it is not asked for."""
    raw = bytearray(serialize_message(_diagnostic_array(1, "ab", [])))
    raw[16] = 0xFF  # "ab" -> "\xffb"
    rows = cdr.read_all(
        bytes(raw),
        [0],
        [len(raw)],
        SCHEMAS["diagnostic_msgs/msg/DiagnosticArray"],
        ["header.stamp.sec"],
    )
    assert rows.values == [None] and [e[1] for e in rows.errors] == ["bad_string"]


@settings(max_examples=100, deadline=None)
@given(st.lists(st.binary(max_size=80), min_size=1, max_size=4), st.sampled_from(sorted(SCHEMAS)))
def test_lockstep_garbage_is_what_reading_one_by_one_says(
    payloads: list[bytes], msgtype: str
) -> None:
    """Random bytes: read_all never raises and agrees with read, message by message."""
    blob, starts, ends = _concat(payloads)
    schema = SCHEMAS[msgtype]
    assert _lockstep(blob, starts, ends, schema) == _one_by_one(blob, starts, ends, schema)


def test_padding_that_differs_does_not_split_a_layout_but_a_string_does() -> None:
    """Messages equal but for their padding bytes (a writer may leave them unset) share one
    group; one of the same length whose name differs by a byte gets a group of its own."""
    msg = STORE.types["sensor_msgs/msg/JointState"]
    header = STORE.types["std_msgs/msg/Header"]
    stamp = STORE.types["builtin_interfaces/msg/Time"]

    def raw(names: list[str], sec: int) -> bytes:
        m = msg(
            header=header(stamp=stamp(sec=sec, nanosec=0), frame_id="f"),
            name=names,
            position=np.arange(len(names), dtype=float),
            velocity=np.zeros(0),
            effort=np.zeros(0),
        )
        return bytes(STORE.serialize_cdr(m, "sensor_msgs/msg/JointState"))

    names = ["ab", "cdef", "g"]  # 3 + 5 + 2 bytes with their NULs: padding after each
    base = raw(names, 1)
    lay = cdr.walk(base, 0, len(base), SCHEMAS["sensor_msgs/msg/JointState"])
    covered = {p for off, size in lay.structure for p in range(off, off + size)}
    numbers = {
        p
        for off, dtype, count in lay.numbers.values()
        for p in range(off, off + count * np.dtype(dtype).itemsize)
    }
    padding = [p for p in range(len(base)) if p not in covered and p not in numbers and p >= 4]
    assert padding  # the layout has padding bytes to dirty
    dirty = bytearray(raw(names, 2))
    for p in padding:
        dirty[p] = 0xAB
    other = raw(["ab", "cdeX", "g"], 3)
    assert len(other) == len(base)
    blob = base + bytes(dirty) + other
    n = len(base)
    starts = np.array([0, n, 2 * n], dtype=np.int64)
    out = cdr.decode(blob, starts, starts + n, SCHEMAS["sensor_msgs/msg/JointState"])
    assert sorted(sorted(g.index.tolist()) for g in out.groups) == [[0, 1], [2]]
    assert {g.strings["name"] for g in out.groups} == {tuple(names), ("ab", "cdeX", "g")}
