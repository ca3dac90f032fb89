"""performance_tracker: one task component's fluid place, ticking on the ROS clock.

Subscribes ``pcrc/signals``, publishes ``pcrc/performance`` (name = component, position = phi,
velocity = flow this tick, effort = 1 when any term was enabled) stamped with the tick time.
The tick loop is :class:`pcrc_nodes.core.chain.tracker.TrackerCore`; this node only wires it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Unpack

from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.cdr.joint_state import CdrNamedValuesEncoder
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.chain.tracker import Performance, TrackerCore
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.stream.ticks import HeldSignals
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    declare,
    declare_future_tolerance,
    now_ns,
    run_node,
    subscribe,
)

__all__ = ["TrackerConfig", "TrackerNode", "main"]

_NS = 1_000_000_000
#: performance effort: 1 when any term was enabled
_ENABLED = {True: (1.0,), False: (0.0,)}


@dataclass(frozen=True, slots=True)
class TrackerConfig:
    """The tracker's parameters, converted once."""

    case_study: str
    component: str
    tick_delay: float
    stale_after: float
    future_tolerance: float


class TrackerNode(Node):
    """Feeds the signals and the ROS clock to a TrackerCore and publishes its ticks."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("performance_tracker", **kwargs)
        self.cfg = TrackerConfig(
            case_study=declare(self, "case_study", "", "case-study YAML (config/*.yaml)"),
            component=declare(self, "component", "", "task component this tracker holds"),
            tick_delay=declare(
                self,
                "tick_delay",
                2.0,
                "s of ROS time after a tick before it is computed even if an input has not yet"
                " delivered data up to it (normally a tick is computed as soon as every input has)",
                low=0.0,
                high=10.0,
            ),
            stale_after=declare(
                self,
                "stale_after",
                0.5,
                "s: a signal older than this at a tick is stale",
                low=0.01,
                high=60.0,
            ),
            future_tolerance=declare_future_tolerance(self),
        )
        try:
            case = load_case_study(self.cfg.case_study)
        except PcrcError as e:
            raise ConfigError(str(e)) from None
        if self.cfg.component not in case.components:
            raise ConfigError(
                f"parameter component = {self.cfg.component!r} is not in {self.cfg.case_study}"
                f" (components: {', '.join(case.components)})"
            )
        self.health = Health(self)
        self.core = TrackerCore(
            case.fluid_place(self.cfg.component),
            self.cfg.component,
            round(case.role_change.t_step * _NS),
            tick_delay_ns=round(self.cfg.tick_delay * _NS),
            stale_after_ns=round(self.cfg.stale_after * _NS),
            future_tolerance_ns=round(self.cfg.future_tolerance * _NS),
            health=self.health.counts,
        )
        self.pub = self.health.publisher(JointState, "pcrc/performance")
        self._encoder = CdrNamedValuesEncoder((self.cfg.component,))
        self._on_signals = subscribe(
            self,
            "pcrc/signals",
            self._signals,
            self.health,
            future_tolerance=self.cfg.future_tolerance,
            wants=self.core.engine.held.names,
        ).callback
        self.create_timer(case.role_change.t_step / 2.0, self._on_timer)

    @property
    def held(self) -> HeldSignals[float]:
        """The signals held for the coming ticks."""
        return self.core.engine.held

    def _signals(self, stamp_ns: int, nv: NamedValues, now_ns: int) -> None:
        self._publish(self.core.signals(stamp_ns, nv.names, nv.values, now_ns))

    def _on_timer(self) -> None:
        self._publish(self.core.clock(now_ns(self.get_clock())))

    def _publish(self, ticks: list[Performance]) -> None:
        for p in ticks:
            self.pub.publish(
                self._encoder.encode(p.stamp_ns, (p.phi,), (p.flow,), _ENABLED[p.enabled])
            )


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-tracker``."""
    return run_node(TrackerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
