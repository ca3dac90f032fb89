"""Messages print as ``ros2 topic echo`` prints them."""

from __future__ import annotations

import pytest
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64, String

from pcrc_nodes.tools.errors import FieldError
from pcrc_nodes.tools.yamlfmt import get_field, message_to_plain, message_to_yaml


def _joints() -> JointState:
    m = JointState(name=["a", "b"], position=[1.0, 2.5])
    m.header.frame_id = "base"
    m.header.stamp.sec = 7
    return m


def test_nested_message_is_block_yaml_in_field_order() -> None:
    """Nested fields indent, arrays are block lists, empty arrays are []."""
    assert message_to_yaml(_joints()) == (
        "header:\n  stamp:\n    sec: 7\n    nanosec: 0\n  frame_id: base\n"
        "name:\n- a\n- b\nposition:\n- 1.0\n- 2.5\nvelocity: []\neffort: []\n"
    )


def test_scalar_and_string_fields_print_bare() -> None:
    """A scalar field prints as its value alone, without YAML's document end marker."""
    assert message_to_yaml(get_field(_joints(), "header.frame_id")) == "base\n"
    assert message_to_yaml(get_field(_joints(), "header.stamp.sec")) == "7\n"
    assert message_to_yaml(Float64(data=1.5)) == "data: 1.5\n"
    assert message_to_yaml(String(data="")) == "data: ''\n"


def test_long_arrays_are_cut_like_ros2() -> None:
    """Arrays beyond the truncation length end in '...'; None prints them whole."""
    img = Image(height=10, width=16, encoding="mono8", step=16, data=bytes(range(160)))
    cut = message_to_plain(img)["data"]
    assert len(cut) == 129 and cut[-1] == "..." and cut[:3] == [0, 1, 2]
    assert len(message_to_plain(img, truncate_length=None)["data"]) == 160
    assert message_to_plain(img, no_arr=True)["data"].endswith("length: 160>")


def test_bad_field_names_the_part_and_the_choices() -> None:
    """An unknown field raises FieldError naming it and listing the fields there are."""
    with pytest.raises(FieldError, match=r"no field 'foo' \(fields: frame_id, stamp\)"):
        get_field(_joints(), "header.foo")
    with pytest.raises(FieldError, match="no field 'x'"):
        get_field(_joints(), "position.x")
