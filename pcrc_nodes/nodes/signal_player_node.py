"""signal_player: publishes a table of model signals (the `pcrc evaluate` CSV format) on
``pcrc/signals``, driving ``/clock`` from the samples' times, paced at ``rate`` x real time.

The scripted input stream for cells without a simulator, and the live half of the
live-versus-offline check: the same samples go to `pcrc evaluate` and over DDS to the suite.
"""

from __future__ import annotations

from typing import Unpack

from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import NamedValues, to_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.stream.evaluate import read_signals_csv
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import NodeOptions, declare, run_node
from pcrc_nodes.nodes.paced import PacedPlayer

__all__ = ["SignalPlayerNode", "main"]

_NS = 1_000_000_000


class SignalPlayerNode(PacedPlayer):
    """Replays CSV signal samples with their own clock."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("signal_player", **kwargs)
        path = declare(self, "csv", "", "signals CSV (column t plus one column per signal)")
        case_path = declare(self, "case_study", "", "case study whose signals to publish")
        try:
            case = load_case_study(case_path)
            names = sorted(Pipeline(case).signals)
            samples = read_signals_csv(path, names)
        except PcrcError as e:
            raise ConfigError(str(e)) from None
        off_ns = round(self.time_offset * _NS)
        self.rows = [tuple(r[n] for n in names) for r in samples.rows]
        self.names = tuple(names)
        self.pub = self.create_publisher(
            JointState, topic("pcrc/signals").name, qos_profile(topic("pcrc/signals").qos)
        )
        self.start_playing([round(t * _NS) + off_ns for t in samples.times])

    def emit(self, i: int, stamp_ns: int) -> None:
        self.pub.publish(to_named_values(NamedValues(stamp_ns, self.names, self.rows[i])))

    def subscribers(self) -> int:
        return int(self.pub.get_subscription_count())

    def finished(self) -> None:
        self.get_logger().info(f"played {len(self.rows)} samples")


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-signal-player``."""
    return run_node(SignalPlayerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
