"""The contract binds every topic to its message class and decoder."""

from __future__ import annotations

from pcrc_msgs_py.contract import TOPICS
from pcrc_msgs_py.values import NamedValues, NamedValuesEncoder, from_named_values, to_named_values


def test_every_topic_names_its_message_class() -> None:
    """``type`` is the bound class's ``pkg/msg/Name``."""
    for t in TOPICS.values():
        assert t.msg_type is not None, t.name
        pkg = t.msg_type.__module__.split(".")[0]
        assert t.type == f"{pkg}/msg/{t.msg_type.__name__}", t.name


def test_stamped_topics_decode_to_stamp_and_value() -> None:
    """Every stamped pcrc stream decodes a default-built valid message to (stamp, value)."""
    nv = NamedValues(123, ("a",), (0.5,))
    stamp, value = TOPICS["pcrc/signals"].decode(to_named_values(nv))  # type: ignore[misc]
    assert (stamp, value) == (123, nv)
    undecoded = {n for n, t in TOPICS.items() if t.decode is None}
    commands = {
        "commands/operator",
        "commands/planner",
        "forward_velocity_controller/commands",
        "jexo/guidance/robot",
        "jexo/guidance",
    }
    # unstamped commands: the mux judges them by arrival (pcrc_nodes/core/act/mux.py)
    assert undecoded == {"pcrc/robot_in_control", "/diagnostics", "/clock", *commands}


def test_encoder_builds_what_to_named_values_builds() -> None:
    """The re-used message decodes like a fresh one, tick after tick."""
    enc = NamedValuesEncoder(("C", "phi.a"))
    for k, flags in enumerate(((0.0, 1.0), (0.0, 1.0), (1.0, 0.0))):
        v = NamedValues(10**9 + k, ("C", "phi.a"), (0.1 * k, 0.2), (0.3, 0.4), flags)
        assert from_named_values(enc.encode(v.stamp_ns, v.values, v.rates, v.flags)) == v
