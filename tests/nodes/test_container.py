"""pcrc-container: the nodes of a composed group share one context and stay separate ROS
nodes with their own names, namespace, parameters (files and overrides) and remappings; a
configuration error in any of them stops the group with exit 2 and one line."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_msgs_py.values import NamedValues, ns_to_stamp, to_named_values
from pcrc_nodes.launch.cell import ROOT, load_cell
from pcrc_nodes.launch.compose import units
from pcrc_nodes.nodes.common import decodes, share_inputs
from pcrc_nodes.nodes.container import parse_members, share_clock
from pcrc_nodes.nodes.tracker_node import TrackerNode
from tests.nodes.graph import isolated_env

pytestmark = pytest.mark.dds


def _c1(tmp: Path, **node_changes: dict) -> Path:
    cell = yaml.safe_load((ROOT / "config" / "cells" / "anbot_grit_blasting.yaml").read_text())
    cell["case_study"] = str(ROOT / cell["case_study"])
    cell["parameter_files"] = [str(ROOT / f) for f in cell["parameter_files"]]
    for n in cell["nodes"]:
        n.update(node_changes.get(n["name"], {}))
    p = tmp / "cell.yaml"
    p.write_text(yaml.safe_dump(cell))
    return p


def test_group_members_stay_separate_nodes(tmp_path: Path) -> None:
    """Built from the default group's command line in one context: nine nodes, each with its
    own name, the cell's namespace, its parameter-file values, overrides and remaps; one
    /clock subscription per (remapped) clock topic keeps every member's sim time."""
    remap = {"remappings": {"/clock": "/elsewhere/clock"}}
    cell, path = load_cell(str(_c1(tmp_path, tracker_p=remap)))
    group = units(cell, path.parent, compose=True)[0]
    _, members = parse_members(group.cmd[1:])
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(isolated_env()["ROS_DOMAIN_ID"]))
    nodes = []
    try:
        nodes = [m.factory(ctx)() for m in members]
        by = {n.get_name(): n for n in nodes}
        assert list(by) == [m.name for m in members] == list(group.nodes)
        assert {n.get_namespace() for n in nodes} == {"/anbot"}
        assert len({n.get_fully_qualified_name() for n in nodes}) == len(nodes)
        # from config/params/anbot.yaml (/**/blasting, /**/switches)
        assert by["blasting"].get_parameter("min_speed").value == 0.02
        assert by["switches"].get_parameter("signals").value == ["bm", "bb"]
        # the cell's per-node overrides
        comps = {
            n: by[f"tracker_{n}"].get_parameter("component").value for n in ["w", "theta", "p", "F"]
        }
        assert comps == {"w": "w", "theta": "theta", "p": "p", "F": "F"}
        assert all(n.get_parameter("use_sim_time").value is True for n in nodes)
        # a remapping is the node's own
        assert by["tracker_p"].resolve_topic_name("/clock") == "/elsewhere/clock"
        assert by["tracker_w"].resolve_topic_name("/clock") == "/clock"
        # one /clock subscription per clock topic drives every member's clock
        assert share_clock(nodes) == len(nodes) - 2
        subscribed = [n.get_name() for n in nodes if n._time_source._clock_sub is not None]
        assert subscribed == ["switches", "tracker_p"]
        pub = Node("clock_source", context=ctx)
        nodes.append(pub)
        ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        main, other = (
            pub.create_publisher(Clock, "/clock", qos),
            pub.create_publisher(Clock, "/elsewhere/clock", qos),
        )
        want = {n.get_name(): (77 if n.get_name() == "tracker_p" else 42) for n in nodes[:-1]}

        def clocks_follow() -> bool:
            main.publish(Clock(clock=ns_to_stamp(42 * 10**9)))
            other.publish(Clock(clock=ns_to_stamp(77 * 10**9)))
            ex.spin_once(timeout_sec=0.05)
            return all(
                by[name].get_clock().now().nanoseconds == t * 10**9 for name, t in want.items()
            )

        deadline = time.monotonic() + 20.0
        while not clocks_follow():
            assert time.monotonic() < deadline, {
                name: by[name].get_clock().now().nanoseconds for name in want
            }
        ex.shutdown()
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_bad_parameter_in_a_group_exits_2_with_one_line(tmp_path: Path) -> None:
    """An out-of-range value given to one member stops the container: exit 2, one line naming
    the parameter, its range and the value, no traceback."""
    bad = {"parameters": {"component": "F", "stale_after": 1000.0}}
    cell, path = load_cell(str(_c1(tmp_path, tracker_F=bad)))
    group = units(cell, path.parent, compose=True)[0]
    r = subprocess.run(group.cmd, capture_output=True, text=True, timeout=60, env=isolated_env())
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines()[-1] == (
        "pcrc node: error: parameter /anbot/tracker_F.stale_after = 1000.0: expected a float"
        " in [0.01, 60]"
    )
    assert "Traceback" not in r.stderr


def test_one_signals_subscription_feeds_each_tracker_its_names(tmp_path: Path) -> None:
    """share_inputs leaves one decoding pcrc/signals subscription in the group: a message is
    decoded once and reaches only the trackers that read one of its names; a malformed one is
    counted by every tracker, as their own subscriptions would."""
    cell, path = load_cell(str(_c1(tmp_path)))
    group = units(cell, path.parent, compose=True)[0]
    _, members = parse_members(group.cmd[1:])
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(isolated_env()["ROS_DOMAIN_ID"]))
    nodes: list[Node] = []
    try:
        nodes = [m.factory(ctx)() for m in members]
        trackers = [n for n in nodes if isinstance(n, TrackerNode)]
        assert len(trackers) == 4
        topic_name = trackers[0].resolve_topic_name("pcrc/signals")
        before = sum(1 for n in nodes for s in n.subscriptions if s.topic_name == topic_name)
        assert before >= 4
        assert share_inputs(nodes) == before - 1
        decoding = [
            n.get_name()
            for n in nodes
            for s in n.subscriptions
            if s.topic_name == topic_name and decodes(s)
        ]
        assert len(decoding) == 1  # the others' stay in the graph, dropping what they take
        assert (
            sum(1 for n in nodes for s in n.subscriptions if s.topic_name == topic_name) == before
        )
        leader = decoding[0]
        assert all(
            t.health.state[f"input {topic_name}"] == f"via /anbot/{leader}"
            for t in trackers
            if t.get_name() != leader
        )
        w = next(t for t in trackers if t.get_name() == "tracker_w")
        name = sorted(w.core.engine.held.names)[0]
        only_w = {t.get_name() for t in trackers if name in t.core.engine.held.names}
        pub = Node("signals_source", namespace="/anbot", context=ctx)
        nodes.append(pub)
        out = pub.create_publisher(JointState, "pcrc/signals", qos_profile(QosKind.STREAM))
        ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        good = to_named_values(NamedValues(time.time_ns(), (name,), (0.5,)))
        bad = to_named_values(NamedValues(time.time_ns() + 1, (name,), (0.5,)))
        bad.position = [0.5, 0.6]  # two values for one name
        deadline = time.monotonic() + 20.0
        while out.get_subscription_count() < 1:
            ex.spin_once(timeout_sec=0.05)
            assert time.monotonic() < deadline, "the shared subscription never matched"
        out.publish(good)
        out.publish(bad)

        def counted() -> bool:
            return all(t.health.rejected["signals.size_mismatch"] == 1 for t in trackers)

        while not counted():
            ex.spin_once(timeout_sec=0.05)
            assert time.monotonic() < deadline, {t.get_name(): t.health.rejected for t in trackers}
        got = {t.get_name() for t in trackers if t.health.accepted[name] == 1}
        assert got == only_w
        ex.shutdown()
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)
