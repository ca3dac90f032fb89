"""ros2msg schemas: the installed .msg texts joined as rosbag2 writes them, parsed by
Foxglove's own mcap_ros2 reader, which then decodes rclpy's CDR of every contract type."""

from __future__ import annotations

from typing import Any

import pytest
from rclpy.serialization import serialize_message

from pcrc_msgs_py.contract import TOPICS
from pcrc_nodes.tools.types import get_message
from pcrc_nodes.view.schemas import SEPARATOR, msg_file, ros2msg_schema

TYPES = sorted({t.type for t in TOPICS.values()} | {"visualization_msgs/msg/MarkerArray"})


@pytest.mark.parametrize("type_name", TYPES)
def test_schema_decodes_rclpy_cdr(type_name: str) -> None:
    """A default message of each type, serialised by rclpy, decodes through the schema."""
    schema = ros2msg_schema(type_name)
    decode = _decoder(type_name, schema)
    cls = get_message(type_name)
    msg = cls()
    decoded = decode(serialize_message(msg))
    for field in cls.get_fields_and_field_types():
        assert hasattr(decoded, field), f"{type_name}: {field} missing"


def test_schema_layout_is_rosbag2s() -> None:
    """Top-level text first, then each nested type after 80 '=' and 'MSG: pkg/Type', with the
    installed .msg comments and constants kept."""
    schema = ros2msg_schema("diagnostic_msgs/msg/DiagnosticArray")
    blocks = schema.split(f"\n{SEPARATOR}\n")
    assert blocks[0] == msg_file("diagnostic_msgs/msg/DiagnosticArray")
    names = [b.splitlines()[0] for b in blocks[1:]]
    assert names == [
        "MSG: std_msgs/Header",
        "MSG: builtin_interfaces/Time",
        "MSG: diagnostic_msgs/DiagnosticStatus",
        "MSG: diagnostic_msgs/KeyValue",
    ]
    assert "byte OK=0" in schema  # constants of DiagnosticStatus, as in the .msg file


def test_decoded_values_equal_the_message() -> None:
    """Values survive: a JointState's names and positions come back exactly."""
    from sensor_msgs.msg import JointState

    m = JointState(name=["C", "Omega"], position=[0.25, -1.5])
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 345
    d = _decoder("sensor_msgs/msg/JointState", ros2msg_schema("sensor_msgs/msg/JointState"))(
        serialize_message(m)
    )
    assert (d.name, d.position, d.header.stamp.sec, d.header.stamp.nanosec) == (
        ["C", "Omega"],
        [0.25, -1.5],
        12,
        345,
    )


def _decoder(type_name: str, schema: str) -> Any:
    """The Foxglove test client's decoder of a channel advertised with ``schema``."""
    from pcrc_nodes.view.client import decoder_for

    channel = {
        "encoding": "cdr",
        "schemaEncoding": "ros2msg",
        "schemaName": type_name,
        "schema": schema,
    }
    return decoder_for(channel)
