"""performance_tracker: one task component's fluid place, ticking on the ROS clock.

Subscribes ``pcrc/signals``, publishes ``pcrc/performance`` (name = component, position = phi,
velocity = flow this tick, effort = 1 when any term was enabled) stamped with the tick time.
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import NamedValues, from_named_values, to_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.ticks import HeldSignals, TickGrid
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import Health, declare, run_node

__all__ = ["TrackerConfig", "TrackerNode", "main"]

_NS = 1_000_000_000


@dataclass(frozen=True, slots=True)
class TrackerConfig:
    """The tracker's parameters, converted once."""

    case_study: str
    component: str
    tick_delay: float
    stale_after: float
    future_tolerance: float


class TrackerNode(Node):
    """Steps one FluidPlace at every tick with the signals held at the tick."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("performance_tracker", **kwargs)  # type: ignore[arg-type]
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
            future_tolerance=declare(
                self,
                "future_tolerance",
                1.0,
                "s: samples stamped further ahead are rejected",
                low=0.0,
                high=60.0,
            ),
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
        self.place = case.fluid_place(self.cfg.component)
        step_ns = round(case.role_change.t_step * _NS)
        self.grid = TickGrid(step_ns, round(self.cfg.tick_delay * _NS))
        self.t_step = case.role_change.t_step
        self.held = HeldSignals(self.place.signals, keep_ns=round(self.cfg.stale_after * _NS))
        self.last_tick: int | None = None
        self.health = Health(self)
        self.health.state["component"] = self.cfg.component
        self.pub = self.health.publisher(JointState, "pcrc/performance")
        self.create_subscription(
            JointState,
            topic("pcrc/signals").name,
            self._on_signals,
            qos_profile(topic("pcrc/signals").qos),
        )
        self.create_timer(self.t_step / 2.0, self._on_timer)

    def _on_signals(self, msg: JointState) -> None:
        try:
            nv = from_named_values(msg)
        except MessageError as e:
            self.health.reject("signals", e.reason, e.detail)
            return
        now = self.get_clock().now().nanoseconds
        if nv.stamp_ns > now + round(self.cfg.future_tolerance * _NS) and now > 0:
            self.health.reject("signals", "future_stamp", f"{nv.stamp_ns} > now {now}")
            return
        for name, value in zip(nv.names, nv.values, strict=True):
            if name not in self.held.names:
                continue
            if self.held.add(name, nv.stamp_ns, value):
                self.health.accept(name)
            else:
                self.health.reject(name, "stamp_not_increasing", str(nv.stamp_ns))
        self._tick(now)  # ticks complete as soon as every input has data up to them

    def _on_timer(self) -> None:
        self._tick(self.get_clock().now().nanoseconds)

    def _tick(self, now: int) -> None:
        first = self.held.first_common_ns()
        if first is None:
            self.health.state["state"] = "waiting for " + ", ".join(sorted(self.place.signals))
            return
        ticks, skipped = self.grid.due(now, self.last_tick, first, self.held.watermark_ns())
        if skipped:
            self.health.reject("clock", "ticks_skipped", str(skipped))
        for t_ns in ticks:
            self._step(t_ns)
            self.last_tick = t_ns
        if ticks:
            self.held.prune(ticks[-1])

    def _step(self, t_ns: int) -> None:
        held = self.held.held(t_ns)
        if held is None:
            return
        stale = [n for n, (s, _) in held.items() if t_ns - s > round(self.cfg.stale_after * _NS)]
        if stale:
            self.health.reject("tick", "stale_input", ", ".join(sorted(stale)))
            self.health.state["state"] = "stale: " + ", ".join(sorted(stale))
            return
        phi = self.place.step(t_ns / _NS, {n: v for n, (_, v) in held.items()})
        self.health.state["state"] = "tracking"
        self.health.state["phi"] = f"{phi:.6f}"
        self.pub.publish(
            to_named_values(
                NamedValues(
                    stamp_ns=t_ns,
                    names=(self.cfg.component,),
                    values=(phi,),
                    rates=(self.place.last_flow,),
                    flags=(1.0 if self.place.last_enabled else 0.0,),
                )
            )
        )


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-tracker``."""
    return run_node(TrackerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
