"""Record and replay throughput against a bare rclpy publish/subscribe hop, measured in one
run (ratios, since these machines are noisy): ``python -m pcrc_nodes.tools.throughput``.

Uses the ROS_DOMAIN_ID of the environment; pick a free one.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from rclpy.context import Context
from rclpy.qos import HistoryPolicy, QoSProfile
from sensor_msgs.msg import JointState

from pcrc_nodes.tools.bag_play import BagPlayer
from pcrc_nodes.tools.bag_record import BagRecorder, Storage
from pcrc_nodes.tools.graph import RosSession, ros_session

__all__ = ["Throughput", "measure"]

_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1)


class Throughput(NamedTuple):
    """Messages per second of each path, over ``messages`` 6-joint JointStates."""

    storage: str
    messages: int
    bare: float
    record: float
    play: float


def _wait(done: Callable[[], bool], timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    idle = threading.Event()
    while not done():
        if time.monotonic() > deadline:
            return False
        idle.wait(0.005)
    return True


def _spin(session: RosSession, halt: threading.Event) -> threading.Thread:
    def run() -> None:
        while not halt.is_set():
            session.executor.spin_once(timeout_sec=0.02)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def _counting_reader(session: RosSession, topic: str) -> list[int]:
    got = [0]

    def on(_raw: bytes) -> None:
        got[0] += 1

    session.node.create_subscription(JointState, topic, on, _QOS, raw=True)
    return got


def measure(messages: int, storage: Storage, context: Context, workdir: Path) -> Throughput:
    """Burst ``messages`` through a bare hop, into a recorder, and out of a player."""
    msgs = [
        JointState(name=list("abcdef"), position=[0.1 * k] * 6, velocity=[0.0] * 6)
        for k in range(messages)
    ]
    halt = threading.Event()
    with (
        ros_session("tp_pub", context=context) as pub_s,
        ros_session("tp_sub", context=context) as sub_s,
    ):
        pub = pub_s.node.create_publisher(JointState, "tp_bare", _QOS)
        got = _counting_reader(sub_s, "tp_bare")
        spinner = _spin(sub_s, halt)
        _wait(lambda: pub.get_subscription_count() >= 1, 10.0)
        t = time.perf_counter()
        for m in msgs:
            pub.publish(m)
        _wait(lambda: got[0] >= messages, 120.0)
        bare = messages / (time.perf_counter() - t)
        halt.set()
        spinner.join()

        pub = pub_s.node.create_publisher(JointState, "tp_rec", _QOS)
        rec = BagRecorder(workdir / "bag", ["/tp_rec"], storage=storage, context=context).start()
        _wait(lambda: pub.get_subscription_count() >= 1 and bool(rec.recording), 10.0)
        t = time.perf_counter()
        for m in msgs:
            pub.publish(m)
        _wait(lambda: rec.message_count >= messages, 120.0)
        record = rec.message_count / (time.perf_counter() - t)
        rec.stop()

    halt.clear()
    with ros_session("tp_listen", context=context) as ls:
        got = _counting_reader(ls, "/tp_rec")
        spinner = _spin(ls, halt)
        with BagPlayer(workdir / "bag", rate=1e6, start_paused=True, context=context) as player:
            player.wait_for_subscribers(1, 10.0)
            t = time.perf_counter()
            player.resume()
            _wait(lambda: got[0] >= messages, 120.0)
            play = got[0] / (time.perf_counter() - t)
        halt.set()
        spinner.join()
    return Throughput(storage.value, messages, bare, record, play)


def main() -> None:
    """Print one table row per storage."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--messages", type=int, default=5000)
    args = parser.parse_args()
    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    try:
        print("storage  messages  bare hop msg/s  record msg/s (ratio)  play msg/s (ratio)")
        for storage in Storage:
            with tempfile.TemporaryDirectory() as d:
                r = measure(args.messages, storage, ctx, Path(d))
            print(
                f"{r.storage:8} {r.messages:9d} {r.bare:15,.0f} {r.record:13,.0f} "
                f"({r.record / r.bare:4.2f}) {r.play:11,.0f} ({r.play / r.bare:4.2f})"
            )
    finally:
        rclpy.try_shutdown(context=ctx)


if __name__ == "__main__":
    main()
