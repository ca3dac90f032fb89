"""Wire-contract converters: round trips and rejections."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseStamped
from hypothesis import given
from hypothesis import strategies as st
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import TOPICS, markdown_table
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import (
    MAX_WIRE_FLOAT,
    NamedValues,
    from_named_values,
    joint_positions,
    ns_to_stamp,
    pose_from_msg,
    stamp_to_ns,
    to_named_values,
)

finite = st.floats(-MAX_WIRE_FLOAT, MAX_WIRE_FLOAT, width=64)  # what the decoders accept


@given(
    st.integers(1, 2**62),
    st.lists(
        st.tuples(st.text("abcxyz_", min_size=1, max_size=8), finite),
        max_size=8,
        unique_by=lambda x: x[0],
    ),
)
def test_named_values_round_trip(stamp: int, items: list[tuple[str, float]]) -> None:
    """NamedValues -> JointState -> NamedValues is the identity."""
    nv = NamedValues(stamp, tuple(n for n, _ in items), tuple(v for _, v in items))
    assert from_named_values(to_named_values(nv)) == nv


@given(st.integers(0, 2**62))
def test_stamp_round_trip(ns: int) -> None:
    """Stamps survive ns -> Time -> ns."""
    assert stamp_to_ns(ns_to_stamp(ns)) == ns


@pytest.mark.parametrize(
    ("mutate", "reason"),
    [
        (lambda m: setattr(m, "position", [1.0]), "size_mismatch"),
        (lambda m: setattr(m, "position", [math.nan, 1.0]), "non_finite"),
        (lambda m: setattr(m, "name", ["a", "a"]), "duplicate_name"),
        (lambda m: setattr(m.header.stamp, "sec", 0), "zero_or_negative_stamp"),
        (lambda m: setattr(m, "velocity", [1.0]), "size_mismatch"),
    ],
)
def test_named_values_rejections(mutate, reason: str) -> None:
    """Malformed messages are rejected with a countable reason."""
    m = to_named_values(NamedValues(5 * 10**9, ("a", "b"), (1.0, 2.0)))
    mutate(m)
    with pytest.raises(MessageError) as e:
        from_named_values(m)
    assert e.value.reason == reason


def test_joint_positions_reorders_and_rejects_missing() -> None:
    """Driver joint order does not matter; a missing joint is named."""
    m = JointState(name=["b", "a"], position=[2.0, 1.0])
    m.header.stamp = ns_to_stamp(10)
    _, q = joint_positions(m, ["a", "b"])
    assert q.tolist() == [1.0, 2.0]
    with pytest.raises(MessageError, match="c"):
        joint_positions(m, ["a", "c"])


def test_pose_rejects_non_unit_quaternion() -> None:
    """A zero quaternion is not an orientation."""
    m = PoseStamped()
    m.header.stamp = ns_to_stamp(10)
    m.pose.orientation.w = 0.0
    with pytest.raises(MessageError) as e:
        pose_from_msg(m)
    assert e.value.reason == "bad_quaternion"


def test_contract_table_names_every_topic() -> None:
    """The printed contract table (python -m pcrc_msgs_py.contract) lists every topic."""
    table = markdown_table()
    for name in TOPICS:
        assert f"`{name}`" in table


def test_readme_wire_contract_rows_agree_with_the_contract() -> None:
    """Each row of the README's short wire-contract table names a contract topic with its
    type and QoS (no row drifts from pcrc_msgs_py.contract)."""
    readme = (Path(__file__).parents[2] / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## The wire contract") :]
    section = section[: section.index("\n## ", 3)]
    rows = [line.split(" | ") for line in section.splitlines() if line.startswith("| `")]
    assert len(rows) >= 3
    for cells in rows:
        name, typ, qos = cells[0].strip("| `"), cells[1].strip("`"), cells[2]
        t = TOPICS[name]
        assert typ == t.type.replace("/msg/", "/"), name
        assert qos.startswith(t.qos.value), name
