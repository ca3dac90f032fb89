"""signal_player: publishes a table of model signals (the `pcrc evaluate` CSV format) on
``pcrc/signals``, driving ``/clock`` from the samples' times, paced at ``rate`` x real time.

The scripted input stream for cells without a simulator, and the live half of the
live-versus-offline check: the same samples go to `pcrc evaluate` and over DDS to the suite.
"""

from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import NamedValues, ns_to_stamp, to_named_values
from pcrc_nodes.core.evaluate import read_signals_csv
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.errors import PcrcError
from pcrc_nodes.nodes.common import declare, run_node, steady_ns

__all__ = ["SignalPlayerNode", "main"]

_NS = 1_000_000_000


class SignalPlayerNode(Node):
    """Replays CSV signal samples with their own clock."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("signal_player", **kwargs)  # type: ignore[arg-type]
        path = declare(self, "csv", "", "signals CSV (column t plus one column per signal)")
        case_path = declare(self, "case_study", "", "case study whose signals to publish")
        self.rate = declare(
            self, "rate", 1.0, "playback speed (x real time)", low=0.01, high=1000.0
        )
        offset = declare(
            self, "time_offset", 10.0, "s added to the CSV's t for stamps/clock", low=0.0, high=1e9
        )
        self.tail = declare(
            self, "tail", 1.0, "s of clock published after the last sample", low=0.0, high=60.0
        )
        self.start_delay = declare(
            self,
            "start_delay",
            1.0,
            "s (wall) to wait after the subscribers matched",
            low=0.0,
            high=60.0,
        )
        self.min_subscribers = declare(
            self,
            "min_subscribers",
            1,
            "subscriptions on pcrc/signals to wait for",
            low=0,
            high=1000,
        )
        self.matched_at: int | None = None
        try:
            case = load_case_study(case_path)
            names = sorted(Pipeline(case).signals)
            samples = read_signals_csv(path, names)
        except PcrcError as e:
            raise ValueError(str(e)) from None
        off_ns = round(offset * _NS)
        self.stamps = [round(t * _NS) + off_ns for t in samples.times]
        self.rows = [tuple(r[n] for n in names) for r in samples.rows]
        self.names = tuple(names)
        self.clock_pub = self.create_publisher(
            ClockMsg, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        self.pub = self.create_publisher(
            JointState, topic("pcrc/signals").name, qos_profile(topic("pcrc/signals").qos)
        )
        self.i = 0
        self.t_begin_steady: int | None = None
        self.done = False
        self.create_timer(0.002, self._step, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _send_clock(self, ns: int) -> None:
        self.clock_pub.publish(ClockMsg(clock=ns_to_stamp(ns)))

    def _step(self) -> None:
        now = steady_ns()
        if self.t_begin_steady is None:
            self._send_clock(self.stamps[0] - 1)  # sim time starts just before the first sample
            if self.matched_at is None:
                if self.pub.get_subscription_count() < self.min_subscribers:
                    return
                self.matched_at = now
            if now - self.matched_at < round(self.start_delay * _NS):
                return
            self.t_begin_steady = now
        sim = self.stamps[0] + round((now - self.t_begin_steady) * self.rate)
        while self.i < len(self.stamps) and self.stamps[self.i] <= sim:
            self.pub.publish(
                to_named_values(
                    NamedValues(
                        stamp_ns=self.stamps[self.i], names=self.names, values=self.rows[self.i]
                    )
                )
            )
            self.i += 1
        end = self.stamps[-1] + round(self.tail * _NS)
        self._send_clock(min(sim, end))
        if sim >= end and not self.done:
            self.done = True
            self.get_logger().info(f"played {len(self.stamps)} samples")


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-signal-player``."""
    return run_node(SignalPlayerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
