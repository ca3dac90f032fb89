"""The ROS 2 Jazzy definitions of the message types pcrc reads, in the notation of pcrc's CDR
readers (a test checks them against rosbags' type store)."""

from __future__ import annotations

from typing import Any

__all__ = ["PRIMITIVES", "SCHEMAS", "FieldType", "Schema"]

#: primitive name -> (numpy little-endian dtype, size = alignment)
PRIMITIVES: dict[str, tuple[str, int]] = {
    "bool": ("u1", 1),
    "byte": ("u1", 1),
    "uint8": ("u1", 1),
    "int8": ("i1", 1),
    "uint16": ("<u2", 2),
    "int16": ("<i2", 2),
    "uint32": ("<u4", 4),
    "int32": ("<i4", 4),
    "float32": ("<f4", 4),
    "uint64": ("<u8", 8),
    "int64": ("<i8", 8),
    "float64": ("<f8", 8),
}

#: A field's type: a primitive name, ``"string"``, a nested struct (field list), a sequence
#: ``("seq", element)`` or a fixed array ``("array", element, n)`` (elements primitive,
#: string, or a struct: element ``i``'s fields are then named ``path[i].field``).
FieldType = str | tuple[Any, ...]
#: A struct: its fields in declaration order.
Schema = tuple[tuple[str, FieldType], ...]

_TIME: Schema = (("sec", "int32"), ("nanosec", "uint32"))
_HEADER: Schema = (("stamp", _TIME), ("frame_id", "string"))
_VEC3: Schema = (("x", "float64"), ("y", "float64"), ("z", "float64"))
_QUAT: Schema = (("x", "float64"), ("y", "float64"), ("z", "float64"), ("w", "float64"))
_POSE: Schema = (("position", _VEC3), ("orientation", _QUAT))
_TWIST: Schema = (("linear", _VEC3), ("angular", _VEC3))

#: The message types pcrc decodes itself (ROS 2 Jazzy definitions; a test checks them
#: against rosbags' type store).
SCHEMAS: dict[str, Schema] = {
    "sensor_msgs/msg/JointState": (
        ("header", _HEADER),
        ("name", ("seq", "string")),
        ("position", ("seq", "float64")),
        ("velocity", ("seq", "float64")),
        ("effort", ("seq", "float64")),
    ),
    "geometry_msgs/msg/PoseStamped": (("header", _HEADER), ("pose", _POSE)),
    "geometry_msgs/msg/WrenchStamped": (
        ("header", _HEADER),
        ("wrench", (("force", _VEC3), ("torque", _VEC3))),
    ),
    "sensor_msgs/msg/Joy": (
        ("header", _HEADER),
        ("axes", ("seq", "float32")),
        ("buttons", ("seq", "int32")),
    ),
    "nav_msgs/msg/Odometry": (
        ("header", _HEADER),
        ("child_frame_id", "string"),
        ("pose", (("pose", _POSE), ("covariance", ("array", "float64", 36)))),
        ("twist", (("twist", _TWIST), ("covariance", ("array", "float64", 36)))),
    ),
    "sensor_msgs/msg/Range": (
        ("header", _HEADER),
        ("radiation_type", "uint8"),
        ("field_of_view", "float32"),
        ("min_range", "float32"),
        ("max_range", "float32"),
        ("range", "float32"),
        ("variance", "float32"),
    ),
    "sensor_msgs/msg/Image": (
        ("header", _HEADER),
        ("height", "uint32"),
        ("width", "uint32"),
        ("encoding", "string"),
        ("is_bigendian", "uint8"),
        ("step", "uint32"),
        ("data", ("seq", "uint8")),
    ),
    # MultiArrayLayout.dim is a sequence of structs: decoded here only when empty (as every
    # pcrc publisher sends it); otherwise the caller falls back to the full decoder.
    "std_msgs/msg/Float64MultiArray": (
        ("layout", (("dim", ("seq", "empty")), ("data_offset", "uint32"))),
        ("data", ("seq", "float64")),
    ),
    "std_msgs/msg/Bool": (("data", "bool"),),
    "diagnostic_msgs/msg/DiagnosticArray": (
        ("header", _HEADER),
        (
            "status",
            (
                "seq",
                (
                    ("level", "byte"),
                    ("name", "string"),
                    ("message", "string"),
                    ("hardware_id", "string"),
                    ("values", ("seq", (("key", "string"), ("value", "string")))),
                ),
            ),
        ),
    ),
}
