"""Grip cell with a lab's hardware: a plugin source in a live publisher process, a dead sensor
reported and never grasped, a synthetic model flagged, the tare followed live, a trained model
file run live."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image, JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import (
    Tare,
    frame_from_image,
    frame_to_image,
    orientation_from_msg,
    tare_to_msg,
)
from pcrc_msgs_py.values import from_named_values
from pcrc_nodes.cli.main import main
from pcrc_nodes.core.grip.sensor import Sensor
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.grip_publisher import GripPublisher
from pcrc_nodes.nodes.orientation_node import OrientationNode
from tests.helpers.grip_lab import record_session
from tests.helpers.processes import child
from tests.nodes.graph import collector, isolated_env, spin_until
from tests.nodes.grip_plugins import scripted_frames

pytestmark = pytest.mark.dds
ROOT = Path(__file__).resolve().parents[2]


def _values(arr: DiagnosticArray, name_end: str) -> dict[str, str] | None:
    """The key/values of node ``name_end``'s status, with its level under ``level``."""
    for st in arr.status:
        if st.name.endswith(name_end):
            return {kv.key: kv.value for kv in st.values} | {"level": str(st.level[0])}
    return None


def test_plugin_source_in_a_live_publisher_process() -> None:
    """`source:=plugin` runs a lab's reader unchanged: its frames arrive, its NaNs are counted."""
    env = isolated_env()
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    argv = [
        sys.executable,
        "-m",
        "pcrc_nodes.nodes.grip_publisher",
        "--ros-args",
        "-p",
        "source:=plugin",
        "-p",
        "plugin:=tests.nodes.grip_plugins:ScriptedSource",
        "-p",
        # rcl reads -p values as YAML: quote the JSON so it stays a string
        """plugin_args:='{"seed": 7, "bad_every": 4}'""",
        "-p",
        "rate_hz:=100.0",
    ]
    expected = {f.tobytes() for f in scripted_frames(7)}
    with collector(env) as col, child(argv, env=env) as proc:
        tf = topic("grip/frame")
        frames = col.listen(Image, tf.name, qos_profile(tf.qos))
        diags = col.listen(DiagnosticArray, "/diagnostics", qos_profile(topic("/diagnostics").qos))

        def counted() -> bool:
            vals = [_values(d, "grip_publisher") for d in diags]
            return any(v and int(v.get("rejected.source.non_finite", 0)) >= 3 for v in vals)

        ok = col.spin_until(
            lambda: (len(frames) >= 30 and counted()) or proc.proc.poll() is not None, 60.0
        )
        ok = ok and proc.proc.poll() is None
        assert ok, (len(frames), proc.err[-2000:])
        got = [frame_from_image(m)[1] for m in frames]
        assert all(f.tobytes() in expected for f in got)  # the reader's frames, unchanged
        last = [v for d in diags if (v := _values(d, "grip_publisher"))][-1]
        assert last["source"] == "plugin tests.nodes.grip_plugins:ScriptedSource"
        assert last["synthetic_source"] == "false"


def test_bad_plugin_is_a_clear_start_error(context: Context) -> None:
    """A missing module, class or method stops the node with a message naming it."""
    for spec, match in [
        ("nowhere_xyz:Reader", "cannot import 'nowhere_xyz'"),
        ("tests.nodes.grip_plugins:Nope", "has no class 'Nope'"),
        ("tests.nodes.grip_plugins", "expected 'module:Class'"),
        ("tests.nodes.grip_plugins:NotASource", "no next_frame"),
    ]:
        params = [Parameter("source", value="plugin"), Parameter("plugin", value=spec)]
        with pytest.raises(ConfigError, match=match):
            GripPublisher(context=context, parameter_overrides=params)


def test_dead_sensor_reported_and_never_grasped(context: Context) -> None:
    """A shorted sensor (all 127: a 'hard grasp' by the numbers) is reported dead, not grasped."""
    params = [
        Parameter("source", value="plugin"),
        Parameter("plugin", value="tests.nodes.grip_plugins:ShortedSource"),
        Parameter("rate_hz", value=200.0),
        Parameter("dead_after_s", value=0.1),
        Parameter("auto_tare", value=False),
    ]
    node = GripPublisher(context=context, parameter_overrides=params)
    probe = Node("probe_dead", context=context)
    ts = topic("grip/sum")
    sums: list[JointState] = []
    diags: list[DiagnosticArray] = []
    probe.create_subscription(JointState, ts.name, sums.append, qos_profile(ts.qos))
    probe.create_subscription(
        DiagnosticArray, "/diagnostics", diags.append, qos_profile(topic("/diagnostics").qos)
    )
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)

    def dead_reported() -> bool:
        return any(
            (v := _values(d, "grip_publisher")) and v["sensor"].startswith("dead: constant")
            for d in diags
        )

    try:
        assert spin_until(ex, lambda: len(sums) >= 40 and dead_reported(), 20.0)
        vals = [from_named_values(m).as_dict() for m in sums]
        assert all(v["grasped"] == 0.0 for v in vals)  # never grasped, before or after
        assert vals[-1]["sensor_ok"] == 0.0 and vals[-1]["cells_over_25"] == 160
        last = [v for d in diags if (v := _values(d, "grip_publisher"))][-1]
        assert last["level"] == str(DiagnosticStatus.ERROR[0])
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()


def test_lab_model_runs_live_following_the_tare(context: Context, tmp_path: Path) -> None:
    """extract -> train -> the orientation node on that model file: nothing before a tare,
    the tare taken live from grip/tare_sum, orientation while grasped, none on a dead sensor."""
    bag, labels, truth, _ = record_session(tmp_path, subjects=2, frames=10)
    data, model = tmp_path / "lab.npz", tmp_path / "model.npz"
    assert main(["orientation", "extract", str(bag), "--labels", str(labels), "-o", str(data)]) in (
        0,
        None,
    )
    assert main(["orientation", "train", "--data", str(data), "--no-tune", "-o", str(model)]) in (
        0,
        None,
    )
    node = OrientationNode(
        context=context, parameter_overrides=[Parameter("model", value=str(model))]
    )
    assert node.health.state["synthetic_model"] == "false" and node.tare_sum is None
    probe = Node("probe_lab", context=context)
    ti, to, tt = topic("grip/frame"), topic("grip/orientation"), topic("grip/tare_sum")
    pub = probe.create_publisher(Image, ti.name, qos_profile(ti.qos))
    tare_pub = probe.create_publisher(JointState, tt.name, qos_profile(tt.qos))
    got: list[JointState] = []
    probe.create_subscription(JointState, to.name, got.append, qos_profile(to.qos))
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    sensor = Sensor(3)  # the bar record_session's frames were made on
    rows = np.flatnonzero(truth.grasp == truth.grasp[0])
    grasp = [truth.X[r].reshape(10, 16) for r in rows]
    stamp = iter(range(10**9, 10**12, 10**7))
    sent: list[int] = []

    def send(frames: list[np.ndarray]) -> tuple[int, int]:
        """Publish frames; the first and last stamp, once the node has taken them all."""
        first = len(sent)
        for f in frames:  # one at a time: grip/frame is best-effort, keep-last 5
            sent.append(next(stamp))
            pub.publish(frame_to_image(sent[-1], f))
            assert spin_until(ex, lambda: node.last_stamp == sent[-1], 10.0)
        assert spin_until(ex, lambda: not node.inbox, 10.0)
        return sent[first], sent[-1]

    try:
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0, 10.0)
        _, before_tare = send(list(sensor.unloaded(5, np.random.default_rng(1))) + grasp)
        tare_pub.publish(tare_to_msg(Tare(5, float(sensor.bias.sum()), 25, "service")))
        assert spin_until(ex, lambda: "topic" in node.health.state["tare"], 10.0)
        send(list(sensor.unloaded(5, np.random.default_rng(2))) + grasp)
        assert spin_until(ex, lambda: len(got) >= len(grasp) // 2, 10.0)
        o = orientation_from_msg(got[-1])
        assert abs(o.position - int(truth.y[rows[0]])) % 17 in (0, 1, 16)
        # shorted: every cell 127, 'grasped' by the numbers
        shorted, _ = send([np.full((10, 16), 127, dtype=np.uint8)] * 60)
        assert node.health.state["sensor"].startswith("dead: constant")
        stamps = [orientation_from_msg(m).stamp_ns for m in got]
        assert all(before_tare < s < shorted for s in stamps)  # none before the tare, none dead
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()


def test_missing_model_is_flagged_synthetic(context: Context) -> None:
    """No model parameter: a synthetic model, flagged on /diagnostics with level WARN."""
    params = [Parameter("train_subjects", value=1), Parameter("tare_sum", value=700.0)]
    node = OrientationNode(context=context, parameter_overrides=params)
    probe = Node("probe_syn", context=context)
    diags: list[DiagnosticArray] = []
    probe.create_subscription(
        DiagnosticArray, "/diagnostics", diags.append, qos_profile(topic("/diagnostics").qos)
    )
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    try:
        assert spin_until(ex, lambda: any(_values(d, "orientation_node") for d in diags), 10.0)
        v = next(v for d in diags if (v := _values(d, "orientation_node")))
        assert v["synthetic_model"] == "true" and v["level"] == str(DiagnosticStatus.WARN[0])
        assert v["tare"] == "700.0 (parameter)"
    finally:
        ex.shutdown()
        node.destroy_node()
        probe.destroy_node()


def test_record_suggest_label_extract_train_evaluate(tmp_path: Path) -> None:
    """The README's path for a lab, live: a plugin reader in the publisher process, `pcrc bag
    record`, `extract --suggest` to find the grasps, the labels filled in, extract, scenarios
    1 and 2, train and test."""
    from click.testing import CliRunner

    from pcrc_nodes.cli.main import cli
    from tests.helpers.processes import PCRC
    from tests.nodes.grip_plugins import session_script

    env = isolated_env()
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    start, done, bag = tmp_path / "start", tmp_path / "done", tmp_path / "session1"
    args = f'{{"start_file": "{start}", "done_file": "{done}"}}'
    publisher = [
        sys.executable,
        "-m",
        "pcrc_nodes.nodes.grip_publisher",
        "--ros-args",
        "-p",
        "source:=plugin",
        "-p",
        "plugin:=tests.nodes.grip_plugins:SessionSource",
        "-p",
        f"plugin_args:='{args}'",
        "-p",
        "rate_hz:=100.0",
    ]
    recorder = [*PCRC, "bag", "record", "-o", str(bag), "--topics", "/grip/frame"]
    with collector(env) as col, child(publisher, env=env) as pub, child(recorder, env=env) as rec:
        diags = col.listen(DiagnosticArray, "/diagnostics", qos_profile(topic("/diagnostics").qos))

        def heard() -> bool:  # the publisher's frame writer has matched the recorder
            vals = [_values(d, "grip_publisher") for d in diags]
            return any(v and int(v.get("matched:/grip/frame", 0)) >= 1 for v in vals)

        assert col.spin_until(heard, 60.0), (pub.err[-1500:], rec.err[-1500:])
        start.write_text("go")
        assert col.spin_until(done.exists, 60.0), pub.err[-1500:]
        tf = topic("grip/frame")
        tail = col.listen(Image, tf.name, qos_profile(tf.qos))
        assert col.spin_until(lambda: len(tail) >= 30, 30.0)  # frames flow on past the end
        assert rec.stop() == 0, rec.err[-1500:]

    run = CliRunner(env={"COLUMNS": "200"})

    def pcrc(*a: str) -> str:
        r = run.invoke(cli, ["orientation", *a], catch_exceptions=False)
        assert r.exit_code == 0, r.output
        return r.output

    script = session_script()
    skeleton = [
        ln
        for ln in pcrc(
            "extract", str(bag), "--suggest", "--min-grasp-s", "0.05", "--trim-s", "0"
        ).splitlines()
        if ln and not ln.startswith("#")
    ]
    assert skeleton[0] == "start_s,end_s,position,grasp,subject,set"
    assert len(skeleton) - 1 == len(script)  # every grasp found, nothing else
    rows = [skeleton[0]]  # the skeleton filled in, its empty set column left as it is
    for line, (_, mark, _g, subject) in zip(skeleton[1:], script, strict=True):
        a, b, _, k, _, _ = line.split(",")
        rows.append(f"{a},{b},{mark},{k},{subject},")
    labels = tmp_path / "labels.csv"
    labels.write_text("\n".join(rows) + "\n")
    data, model = tmp_path / "lab.npz", tmp_path / "model.npz"
    out = pcrc("extract", str(bag), "--labels", str(labels), "-o", str(data))
    assert "17 marks, 34 grasps, 2 subjects" in out
    for sc in ("1", "2"):
        out = pcrc(
            "evaluate",
            "--data",
            str(data),
            "--scenario",
            sc,
            "--no-tune",
            "--variant",
            "svm",
            "--confusion",
            str(tmp_path / f"s{sc}.png"),
        )
        assert f"Scenario {sc} per subject" in out
    pcrc("train", "--data", str(data), "--no-tune", "-o", str(model))
    out = pcrc(
        "test", "--model", str(model), "--data", str(data), "--confusion", str(tmp_path / "t.png")
    )
    assert "within-1" in out and "Per subject" in out
