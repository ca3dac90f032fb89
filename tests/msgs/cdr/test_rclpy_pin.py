"""The codec pinned against rclpy: for generated messages of every type pcrc reads (empty
sequences, empty strings and strings holding NUL bytes among them), what pcrc's readers give
for ``serialize_message``'s bytes equals what ``deserialize_message`` gives for them, field by
field; and the JointState writer writes exactly rclpy's bytes."""

from __future__ import annotations

import importlib
import math
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message

from pcrc_msgs_py.cdr import SCHEMAS, Schema
from pcrc_msgs_py.cdr import columns as cdr
from pcrc_msgs_py.cdr.joint_state import encode_named_values, read_joint_state
from pcrc_msgs_py.cdr.pose import read_pose_stamped
from pcrc_msgs_py.values import NamedValues

_INTS = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}
#: text with NUL bytes and multi-byte characters (no lone surrogates: rclpy cannot encode them)
text = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=6) | st.sampled_from(
    ["", "\x00", "a\x00b", "\x00tail", "ü"]
)


def _primitive(kind: str) -> st.SearchStrategy[Any]:
    if kind == "bool":
        return st.booleans()
    if kind == "byte":
        return st.binary(min_size=1, max_size=1)
    if kind == "float32":
        return st.floats(width=32)
    if kind == "float64":
        return st.floats()
    lo, hi = _INTS[kind]
    return st.integers(lo, hi)


def _value(ftype: Any) -> st.SearchStrategy[Any]:
    """Values for one field of a schema: dicts for structs, lists for sequences and arrays."""
    if isinstance(ftype, str):
        return text if ftype == "string" else _primitive(ftype)
    if ftype and isinstance(ftype[0], tuple):
        return _struct(ftype)
    kind, elem = ftype[0], ftype[1]
    if elem == "empty":
        return st.just([])
    inner = _struct(elem) if isinstance(elem, tuple) else _value(elem)
    if kind == "array":
        return st.lists(inner, min_size=int(ftype[2]), max_size=int(ftype[2]))
    return st.lists(inner, max_size=4)


def _struct(schema: Schema) -> st.SearchStrategy[dict[str, Any]]:
    return st.fixed_dictionaries({name: _value(ftype) for name, ftype in schema})


def _class(msgtype: str) -> Any:
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _element_class(parent: Any, field: str) -> Any:
    t = parent.SLOT_TYPES[list(parent.__slots__).index(f"_{field}")].value_type
    return getattr(importlib.import_module(".".join(t.namespaces)), t.name)


def _fill(msg: Any, schema: Schema, values: dict[str, Any]) -> Any:
    """``msg`` with ``values`` set (rclpy message classes, nested and sequences of structs)."""
    for name, ftype in schema:
        v = values[name]
        if isinstance(ftype, tuple) and ftype and isinstance(ftype[0], tuple):
            _fill(getattr(msg, name), ftype, v)
        elif isinstance(ftype, tuple) and isinstance(ftype[1], tuple):
            cls = _element_class(msg, name)
            setattr(msg, name, [_fill(cls(), ftype[1], e) for e in v])
        else:
            setattr(msg, name, v)
    return msg


def _number(kind: str, v: Any) -> Any:
    if isinstance(v, bytes):
        return v[0]
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return v


def _flat(msg: Any, schema: Schema, prefix: str = "") -> dict[str, Any]:
    """rclpy's message as :func:`columns.read` gives it: dotted paths, numbers as tuples."""
    out: dict[str, Any] = {}
    for name, ftype in schema:
        path, v = f"{prefix}{name}", getattr(msg, name)
        if isinstance(ftype, str):
            out[path] = v if ftype == "string" else (_number(ftype, v),)
        elif ftype and isinstance(ftype[0], tuple):
            out.update(_flat(v, ftype, f"{path}."))
        elif ftype[1] == "empty":
            continue
        elif isinstance(ftype[1], tuple):
            for i, e in enumerate(v):
                out.update(_flat(e, ftype[1], f"{path}[{i}]."))
        elif ftype[1] == "string":
            out[path] = tuple(v)
        else:
            out[path] = tuple(_number(ftype[1], x) for x in v)
    return out


def _normal(got: dict[str, Any]) -> dict[str, Any]:
    """A reader's fields with NaN comparable."""
    return {
        k: tuple(_number("", x) for x in v) if isinstance(v, tuple) and not _texts(v) else v
        for k, v in got.items()
    }


def _texts(v: tuple[Any, ...]) -> bool:
    return bool(v) and isinstance(v[0], str)


def _ours(raw: bytes, msgtype: str) -> dict[str, Any]:
    return _normal(cdr.read(raw, 0, len(raw), SCHEMAS[msgtype]))


@pytest.mark.parametrize("msgtype", sorted(SCHEMAS))
def test_every_type_reads_what_rclpy_reads(msgtype: str) -> None:
    """One reader (grouped, one by one, and in lockstep) gives rclpy's fields for rclpy's bytes."""
    schema = SCHEMAS[msgtype]

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(values=_struct(schema))
    def check(values: dict[str, Any]) -> None:
        raw = serialize_message(_fill(_class(msgtype)(), schema, values))
        theirs = _flat(deserialize_message(raw, _class(msgtype)), schema)
        assert _ours(raw, msgtype) == theirs
        grouped = cdr.decode(raw + raw, [0, len(raw)], [len(raw), 2 * len(raw)], schema)
        assert grouped.errors == [] and grouped.fallback == [] and grouped.count == 2
        rows = cdr.read_all(raw, [0], [len(raw)], schema)
        assert rows.errors == [] and rows.fallback == []
        assert rows.values[0] is not None
        assert _normal(rows.values[0]) == theirs
        if msgtype == "sensor_msgs/msg/JointState":
            m = deserialize_message(raw, _class(msgtype))
            stamp, frame, names, pos, vel, eff = read_joint_state(raw)
            assert stamp == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            assert (frame, names) == (m.header.frame_id, tuple(m.name))
            for ours, theirs_ in ((pos, m.position), (vel, m.velocity), (eff, m.effort)):
                assert [_number("", x) for x in ours] == [_number("", x) for x in theirs_]
        if msgtype == "geometry_msgs/msg/PoseStamped":
            m = deserialize_message(raw, _class(msgtype))
            p, o = m.pose.position, m.pose.orientation
            want = (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id)
            got = read_pose_stamped(raw)
            assert got[:3] == want
            assert [_number("", x) for x in (*got.position, *got.orientation)] == [
                _number("", x) for x in (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
            ]

    check()


def test_empty_float_sequences_leave_rclpy_bytes_after_the_message() -> None:
    """rclpy's JointState with empty position/velocity/effort carries 8 bytes after its last
    field; every reader ignores them, and the writer (which does not write them) gives the
    same fields. rclpy leaves its padding unset (whatever its buffer held: seen as b"osi" after
    the empty frame_id in one process, zeros in another), so it is compared all but that."""
    from sensor_msgs.msg import JointState

    raw = serialize_message(JointState())
    lay = cdr.walk(raw, 0, len(raw), SCHEMAS["sensor_msgs/msg/JointState"])
    assert len(raw) - lay.end == 8
    ours = encode_named_values(NamedValues(0, (), ()))
    assert len(ours) == lay.end
    # every field's bytes (the stamp's sec and nanosec at 4..12), the encapsulation's options
    spans = [*lay.structure, (4, 8), (2, 2)]
    covered = sorted({i for a, n in spans for i in range(a, a + n)})
    assert [raw[i] for i in covered] == [ours[i] for i in covered]
    assert all(ours[i] == 0 for i in set(range(len(ours))) - set(covered))  # padding: 0
    assert read_joint_state(raw) == read_joint_state(ours) == (0, "", (), (), (), ())


@settings(max_examples=60, deadline=None)
@given(frame=text, names=st.lists(text, max_size=4), data=st.data())
def test_the_writer_writes_rclpy_bytes_or_refuses_a_nul(
    frame: str, names: list[str], data: st.DataObject
) -> None:
    """JointState bytes from pcrc's writer are rclpy's (but for the padding and spare bytes rclpy leaves unset); text that
    holds a NUL (rclpy would send it cut short) is refused with ``bad_string``."""
    from sensor_msgs.msg import JointState

    from pcrc_msgs_py.errors import MessageError

    values = data.draw(
        st.lists(st.floats(allow_nan=False), min_size=len(names), max_size=len(names))
    )
    v = NamedValues(7 * 10**9 + 3, tuple(names), tuple(values), frame=frame)
    if any("\x00" in s for s in (frame, *names)):
        with pytest.raises(MessageError, match="bad_string"):
            encode_named_values(v)
        return
    msg = JointState(name=names, position=values)
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 3
    raw = serialize_message(msg)
    ours = encode_named_values(v)
    assert len(raw) >= len(ours)  # rclpy sizes its buffer with unset bytes to spare
    lay = cdr.walk(ours, 0, len(ours), SCHEMAS["sensor_msgs/msg/JointState"])
    spans = [*lay.structure, *((off, 8 * n) for off, _dtype, n in lay.numbers.values())]
    spans.append((2, 2))  # the encapsulation's options
    covered = sorted({i for a, n in spans for i in range(a, a + n)})
    assert [raw[i] for i in covered] == [ours[i] for i in covered]  # all but rclpy's padding
    assert set(range(len(ours))) - set(covered) <= {  # padding only, which pcrc writes as 0
        i for i in range(len(ours)) if ours[i] == 0
    }
