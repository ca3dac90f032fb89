"""Grip nodes over DDS: publisher frames and tare, orientation while grasped, reaction events."""

from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image, JointState
from std_srvs.srv import Trigger

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.grip import (
    Orientation,
    Reaction,
    Tare,
    frame_from_image,
    frame_to_image,
    grip_sum_to_msg,
    orientation_from_msg,
    orientation_to_msg,
    reaction_from_msg,
    reaction_to_msg,
    tare_to_msg,
)
from pcrc_msgs_py.values import ns_to_stamp
from pcrc_nodes.core.grip.classify import OrientationSVM
from pcrc_nodes.core.grip.dataset import make_study
from pcrc_nodes.core.jexo.plant import simulate
from pcrc_nodes.nodes.grip_publisher import GripPublisher, load_tare
from pcrc_nodes.nodes.orientation_node import OrientationNode
from pcrc_nodes.nodes.reaction_node import ReactionNode
from tests.nodes.graph import spin_until

pytestmark = pytest.mark.dds
CONFIG = Path(__file__).resolve().parents[2] / "config" / "grip.yaml"


def test_frame_and_values_round_trip():
    """Image, orientation and reaction conversions round-trip; bad frames are refused."""
    f = np.arange(160, dtype=np.uint8).reshape(10, 16) % 128
    stamp, back = frame_from_image(frame_to_image(123, f))
    assert stamp == 123 and np.array_equal(back, f)
    bad = frame_to_image(5, f)
    bad.encoding = "rgb8"
    with pytest.raises(MessageError, match="bad_encoding"):
        frame_from_image(bad)
    o = Orientation(7, 3, 42.4, tuple(np.full(17, 1 / 17)))
    assert orientation_from_msg(orientation_to_msg(o)) == o
    r = Reaction(9, "human_initiated", -0.3, 400.0, 100.0, 500.0)
    assert reaction_from_msg(reaction_to_msg(r)) == r
    r2 = Reaction(9, "unclassified", None, 150.0, 100.0, 250.0)
    assert reaction_from_msg(reaction_to_msg(r2)) == r2


def test_publisher_frames_tare_persisted(context: Context, tmp_path: Path) -> None:
    """Frames arrive as 10x16 mono8 with the grip sum; a tare is saved and reloaded."""
    tare_file = tmp_path / "tare.txt"
    params = [Parameter("tare_file", value=str(tare_file)), Parameter("rate_hz", value=200.0)]
    node = GripPublisher(
        context=context,
        parameter_overrides=params,
        cli_args=["--ros-args", "--params-file", str(CONFIG)],
    )
    probe = Node("probe", context=context)
    frames: list[Image] = []
    sums: list[JointState] = []
    tf, ts = topic("grip/frame"), topic("grip/sum")
    probe.create_subscription(Image, tf.name, frames.append, qos_profile(tf.qos))
    probe.create_subscription(JointState, ts.name, sums.append, qos_profile(ts.qos))
    client = probe.create_client(Trigger, "grip/tare")
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    try:
        assert spin_until(ex, lambda: len(frames) >= 10 and len(sums) >= 10, 10.0)
        stamp, f = frame_from_image(frames[-1])
        assert f.shape == (10, 16) and stamp > 0
        assert sums[-1].name == ["F_G", "F_G_raw", "cells_over_25", "grasped", "sensor_ok"]
        assert spin_until(ex, client.service_is_ready, 5.0)
        # The model source starts unloaded for 1 s: tare then.
        future = client.call_async(Trigger.Request())
        assert spin_until(ex, future.done, 5.0)
        assert future.result().success, future.result().message
        tare = load_tare(tare_file)
        assert tare is not None and tare.shape == (10, 16) and tare.sum() < 800
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()
    again = GripPublisher(context=context, parameter_overrides=params)
    try:
        assert again.tare_sum == pytest.approx(float(tare.sum()))
    finally:
        again.destroy_node()


def _counted(node: Any) -> int:
    """Every input message the node has counted, accepted or rejected."""
    return sum(node.health.accepted.values()) + sum(node.health.rejected.values())


def _received(node: ReactionNode) -> int:
    """Grip sums and wrenches the reaction node holds for its tick or has counted."""
    return len(node.grip_in) + len(node.force_in) + _counted(node)


def test_orientation_published_while_grasped(context: Context, tmp_path: Path) -> None:
    """A grasp at mark 5 gives orientation messages near mark 5; nothing while unloaded."""
    study = make_study(1, seed=0, frames=30)
    model = OrientationSVM(pca=True).fit(study.lf[1].X.astype(float), study.lf[1].y)
    params = [Parameter("tare_sum", value=float(study.sensor.bias.sum()))]
    node = OrientationNode(model=model, context=context, parameter_overrides=params)
    probe = Node("probe2", context=context)
    got: list[JointState] = []
    ti, to = topic("grip/frame"), topic("grip/orientation")
    pub = probe.create_publisher(Image, ti.name, qos_profile(ti.qos))
    probe.create_subscription(JointState, to.name, got.append, qos_profile(to.qos))
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    lr = study.lr[1]
    rows = np.flatnonzero(lr.grasp == lr.grasp[0])
    unloaded = study.sensor.unloaded(10, np.random.default_rng(0))
    try:
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0, 5.0)
        frames = [frame_to_image(1_000_000 * (i + 1), f) for i, f in enumerate(unloaded)]
        frames += [
            frame_to_image(1_000_000 * (i + 100), lr.X[r].reshape(10, 16))
            for i, r in enumerate(rows)
        ]
        for msg in frames:  # one at a time: best-effort frames are not queued up to be lost
            before = _counted(node)
            pub.publish(msg)
            spin_until(ex, lambda before=before: _counted(node) > before, 2.0)
        assert spin_until(ex, lambda: len(got) >= len(rows) // 2, 10.0)
        o = orientation_from_msg(got[-1])
        assert abs(o.position - int(lr.y[rows[0]])) % 17 in (0, 1, 16)
        assert sum(o.probabilities) == pytest.approx(1.0)
        assert o.stamp_ns >= 100 * 1_000_000  # no message for the unloaded frames
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()


def test_reaction_events_and_grip_signals(context: Context) -> None:
    """A simulated Jexo session through the node: events with kinds and the grip signals."""
    s = simulate(2, duration=20.0)
    node = ReactionNode(context=context, cli_args=["--ros-args", "--params-file", str(CONFIG)])
    probe = Node("probe3", context=context)
    events: list[JointState] = []
    signals: list[JointState] = []
    tr, tsig = topic("grip/reaction"), topic("pcrc/signals")
    probe.create_subscription(JointState, tr.name, events.append, qos_profile(tr.qos))
    probe.create_subscription(JointState, tsig.name, signals.append, qos_profile(tsig.qos))
    ps = probe.create_publisher(
        JointState, topic("grip/sum").name, qos_profile(topic("grip/sum").qos)
    )
    pw = probe.create_publisher(
        WrenchStamped, topic("handlebar/wrench").name, qos_profile(topic("handlebar/wrench").qos)
    )
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    try:
        assert spin_until(
            ex, lambda: ps.get_subscription_count() > 0 and pw.get_subscription_count() > 0, 5.0
        )
        j = sent = 0
        for i, tg in enumerate(s.t_grip):
            ns = round(tg * 1e9) + 1
            ps.publish(grip_sum_to_msg(ns, s.f_g[i], s.f_g[i], 0, True))
            while j < len(s.t) and s.t[j] <= tg:
                w = WrenchStamped()
                w.header.stamp = ns_to_stamp(round(s.t[j] * 1e9) + 1)
                w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = (float(v) for v in s.f_h[j])
                pw.publish(w)
                j += 1
                sent += 1
            sent += 1
            # wait until the node holds what was sent (readiness, not a sleep)
            spin_until(ex, lambda sent=sent: _received(node) >= sent, 2.0)
        n_true = sum(1 for e in s.events if e.t < 18.5)
        assert spin_until(ex, lambda: len(events) >= n_true, 15.0), (len(events), n_true)
        kinds = [reaction_from_msg(m).kind for m in events[:n_true]]
        truth = [e.kind.value for e in s.events[:n_true]]
        assert kinds == truth
        names = {n for m in signals for n in m.name}
        assert {"reflex_rate", "grasp_lost"} <= names
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()


def test_bad_input_is_counted_not_fatal(context: Context) -> None:
    """Wrong encoding, shape, stamps and NaN forces are rejected and counted."""
    study = make_study(1, seed=0, frames=10)
    model = OrientationSVM(pca=True).fit(study.lf[1].X.astype(float), study.lf[1].y)
    orient = OrientationNode(model=model, context=context)
    react = ReactionNode(context=context)
    try:
        f = np.zeros((10, 16), dtype=np.uint8)
        wrong = frame_to_image(10, f)
        wrong.encoding = "mono16"
        small = frame_to_image(10, f)
        small.height = 9
        hot = frame_to_image(10, f)
        hot.data = bytes([200] * 160)
        for m in (wrong, small, hot, frame_to_image(20, f), frame_to_image(20, f)):
            orient._on_frame(m)
        orient._tick()
        assert orient.health.accepted["frame"] == 1
        assert set(orient.health.rejected) == {
            "frame.bad_encoding",
            "frame.bad_shape",
            "frame.out_of_range",
            "frame.stamp_not_increasing",
        }
        w = WrenchStamped()
        w.header.stamp = ns_to_stamp(5)
        w.wrench.force.x = float("nan")
        react._on_wrench(w)
        bad_sum = grip_sum_to_msg(5, 1.0, 1.0, 0, False)
        bad_sum.name = ["x", "y", "z", "w", "v"]
        react._on_sum(bad_sum)
        react._on_sum(grip_sum_to_msg(6, 900.0, 900.0, 160, True, sensor_ok=False))
        react._tick()
        assert set(react.health.rejected) == {
            "wrench.non_finite",
            "grip_sum.missing_name",
            "grip_sum.sensor_dead",
        }
        assert react.detector._g == deque()  # the dead sensor's F_G never reaches the detector
    finally:
        orient.destroy_node()
        react.destroy_node()


def test_topic_source_takes_the_drivers_frames_and_tare_through_subscribe(
    context: Context,
) -> None:
    """source = topic: the driver's raw frames come through the shared subscribe() on
    ``raw_topic`` (the contract's frame decoder and stamp checks: a repeated or older stamp is
    ``source.stamp_not_increasing``, a frame off the contract its reason), each accepted one
    published as grip/frame; the driver's tare on grip/tare_sum is adopted, a bad one
    counted as ``driver_tare.<reason>``."""
    node = GripPublisher(
        context=context,
        parameter_overrides=[
            Parameter("source", value="topic"),
            Parameter("raw_topic", value="/drv/grip_raw"),
            Parameter("adopt_tare", value=True),
            Parameter("auto_tare", value=False),
        ],
    )
    try:
        callbacks = {s.topic_name: s.callback for s in node.subscriptions}
        raw = callbacks["/drv/grip_raw"]
        tare = callbacks["/grip/tare_sum"]
        published: list[Image] = []
        node.pub_frame.publish = published.append  # type: ignore[method-assign]
        f = (np.arange(160, dtype=np.uint8) % 40).reshape(10, 16)
        hot = frame_to_image(25, f)
        hot.data = bytes([200] * 160)
        for m in (frame_to_image(10, f), frame_to_image(10, f), frame_to_image(5, f), hot):
            raw(m)
        raw(frame_to_image(30, f))
        assert [frame_from_image(m)[0] for m in published] == [10, 30]
        assert dict(node.health.rejected) == {
            "source.stamp_not_increasing": 2,
            "source.out_of_range": 1,
        }
        tare(tare_to_msg(Tare(40, 800.0, 50, "file")))
        assert (node.tare_how, node.tare_sum) == ("adopted", 800.0)
        bad = tare_to_msg(Tare(50, 900.0, 50, "file"))
        bad.name = ["not_tare_sum", *bad.name[1:]]
        tare(bad)
        assert node.health.rejected["driver_tare.missing_name"] == 1
        assert node.tare_sum == 800.0
    finally:
        node.destroy_node()
