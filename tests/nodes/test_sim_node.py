"""The cell simulator goes quiet when its scenario ends (the probe saw /clock at 500 Hz
forever after the end), and exits when asked to; its switch stream can be signed; what it
plays is, message for message, what its encoders build, in stamp order."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Joy

from pcrc_msgs_py.authority import SwitchVerifier
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.nodes.sim_node import SimNode, encoders, simulate
from tests.helpers.dds import claim_domain, ros_ctx, ros_domain_id, subprocess_env, wait_for
from tests.helpers.processes import PCRC, child

# solo: `make test` runs this file alone, not beside other live tests:
# it checks the simulator's /clock rate by arrival time
pytestmark = [pytest.mark.dds, pytest.mark.solo]

__all__ = ["ros_ctx", "ros_domain_id"]  # the fixtures


def _clock_listener(ctx: Context) -> tuple[Node, list[float]]:
    """A node noting the arrival time (monotonic) of every /clock message."""
    listener = Node("listener", context=ctx)
    clocks: list[float] = []
    listener.create_subscription(
        ClockMsg,
        "/clock",
        lambda m: clocks.append(time.monotonic()),
        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE),
    )
    return listener, clocks


def test_sim_stops_publishing_clock_when_the_scenario_ends(ros_ctx: Context) -> None:
    """After 'scenario finished' no /clock message arrives for a second (was 500 Hz)."""
    sim = SimNode(
        context=ros_ctx,
        parameter_overrides=[
            Parameter("cell", value="maze"),
            Parameter("scenario", value="expert"),
            Parameter("rate", value=200.0),
            Parameter("start_delay", value=0.0),
            Parameter("tail", value=0.2),
        ],
    )
    listener, clocks = _clock_listener(ros_ctx)
    ex = SingleThreadedExecutor(context=ros_ctx)
    ex.add_node(sim)
    ex.add_node(listener)
    try:
        assert wait_for(lambda: sim.done, 60.0, ex), "scenario never finished"
        done_at = time.monotonic()
        wait_for(lambda: False, 1.0, ex)  # a second of listening after the end
        after = [t for t in clocks if t > done_at + 0.1]  # in flight at the end: allowed
        print(f"/clock messages before the end {len(clocks) - len(after)}, in the 1 s after: 0")
        assert after == [], f"{len(after)} /clock messages after the scenario ended"
    finally:
        ex.shutdown()
        sim.destroy_node()
        listener.destroy_node()


def test_pcrc_sim_exit_when_done_exits_zero() -> None:
    """`pcrc sim maze -s expert --rate 200 --exit-when-done` ends by itself with 0."""
    with claim_domain() as domain:
        env = subprocess_env(domain)
        cmd = [*PCRC, "sim", "maze", "-s", "expert", "--rate", "200", "--exit-when-done"]
        with child([*cmd, "--ros-args", "-p", "start_delay:=0.0"], env=env) as c:
            assert c.wait(60.0) == 0, c.err[-2000:]
        assert "scenario finished" in c.err


def test_sim_signs_switches_with_the_key(ros_ctx: Context, tmp_path: Path) -> None:
    """sign_switches: every switches message verifies under the key file's key."""
    key_file = tmp_path / "k"
    key_file.write_bytes(b"cell-secret-0123456789abcdef")
    key_file.chmod(0o600)
    sim = SimNode(
        context=ros_ctx,
        parameter_overrides=[
            Parameter("cell", value="anbot"),
            Parameter("scenario", value="exp1"),
            Parameter("rate", value=20.0),
            Parameter("start_delay", value=0.0),
            Parameter("sign_switches", value=True),
            Parameter("authority_key_file", value=str(key_file)),
        ],
    )
    listener = Node("listener", context=ros_ctx)
    v = SwitchVerifier(b"cell-secret-0123456789abcdef")
    got: list[Joy] = []
    listener.create_subscription(
        Joy, topic("switches").name, got.append, qos_profile(topic("switches").qos)
    )
    ex = SingleThreadedExecutor(context=ros_ctx)
    ex.add_node(sim)
    ex.add_node(listener)
    try:
        assert wait_for(lambda: len(got) >= 20, 60.0, ex)
    finally:
        ex.shutdown()
        sim.destroy_node()
        listener.destroy_node()
    for m in got:
        v.check(m)  # raises on any unsigned or wrongly signed message


def test_sim_plays_the_encoders_messages_in_stamp_order(ros_ctx: Context) -> None:
    """exp2: the prebuilt wire bytes are, event by event, the message the encoder builds for
    that track and sample (what the per-sample emit published), sorted by (stamp, track)."""
    sim = SimNode(
        context=ros_ctx,
        parameter_overrides=[Parameter("cell", value="anbot"), Parameter("scenario", value="exp2")],
    )
    try:
        scen = simulate("anbot", "exp2", 0)
        enc = encoders(scen)
        off = round(sim.time_offset * 1e9)
        old = []
        for order, (name, track) in enumerate(scen.tracks.items()):
            stamps = np.round(track.times * 1e9).astype(np.int64) + off
            old += [(int(s), order, name, j) for j, s in enumerate(stamps)]
        old.sort()
        assert sim._pacer is not None and list(sim._pacer.stamps) == [e[0] for e in old]
        assert len(sim.wire) == len(old) == 22_625
        for i, (stamp, _, name, j) in enumerate(old):
            sample = {k: v[j] for k, v in scen.tracks[name].values.items()}
            # as messages: the serializer leaves padding bytes unset, so bytes may differ there
            msg = enc[name][2](stamp, sample)
            assert deserialize_message(sim.wire[i], type(msg)) == msg, (i, name)
            assert sim.wire_pubs[i] is sim.pubs[name]
    finally:
        sim.destroy_node()


def test_destroying_a_playing_sim_stops_its_player_thread(ros_ctx: Context) -> None:
    """Mid-scenario, destroy_node stops and joins the player thread at once (it sleeps
    between wakes, it does not finish the scenario first), and nothing is published after."""
    sim = SimNode(
        context=ros_ctx,
        parameter_overrides=[
            Parameter("cell", value="anbot"),
            Parameter("scenario", value="exp2"),
            Parameter("start_delay", value=0.0),
        ],
    )
    listener, clocks = _clock_listener(ros_ctx)
    ex = SingleThreadedExecutor(context=ros_ctx)
    ex.add_node(listener)
    destroyed = False
    try:
        assert wait_for(lambda: len(clocks) >= 10, 30.0, ex), "the sim never played"
        thread = sim._thread
        assert thread is not None and thread.is_alive()
        t0 = time.monotonic()
        sim.destroy_node()
        destroyed = True
        took = time.monotonic() - t0
        assert not thread.is_alive() and took < 1.0, took
        assert not sim.done  # stopped, not finished: exp2 runs 77 s
        gone = time.monotonic()
        wait_for(lambda: False, 0.5, ex)
        assert [t for t in clocks if t > gone + 0.1] == []
    finally:
        ex.shutdown()
        if not destroyed:
            sim.destroy_node()
        listener.destroy_node()
