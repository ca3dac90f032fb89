"""role_change_arbiter: the control value Omega, the safety gate, and control authority.

Subscribes ``pcrc/confidence`` (and ``switches`` where the cell has an enabling switch);
publishes ``pcrc/control_value`` every tick and ``pcrc/authority`` + ``pcrc/robot_in_control``
(reliable, transient-local) every tick and at once on any change. A steady-clock watchdog drives
robot-in-control within one watchdog period of an input exceeding its staleness budget.
"""

from __future__ import annotations

from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from pcrc_msgs_py.authority import AuthorityMsg, to_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import NamedValues, from_named_values, joy_buttons, to_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import Authority, ControlState, ControlValue
from pcrc_nodes.core.safety import AuthorityGate, SwitchPosition, switch_position
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import Health, declare, run_node, steady_ns

__all__ = ["ArbiterConfig", "ArbiterNode", "main"]

_NS = 1_000_000_000


@dataclass(frozen=True, slots=True)
class ArbiterConfig:
    """The arbiter's parameters, converted once."""

    case_study: str
    confidence_budget: float
    require_switch: bool
    switch_budget: float
    enable_button: int
    panic_button: int
    watchdog_period: float


class ArbiterNode(Node):
    """Omega from the confidence horizon, gated for safety, published as authority."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("role_change_arbiter", **kwargs)  # type: ignore[arg-type]
        self.cfg = ArbiterConfig(
            case_study=declare(self, "case_study", "", "case-study YAML (config/*.yaml)"),
            confidence_budget=declare(
                self,
                "confidence_budget",
                0.5,
                "s (steady clock) without a confidence sample before robot-in-control"
                " (5 missed 10 Hz ticks)",
                low=0.01,
                high=60.0,
            ),
            require_switch=declare(
                self, "require_switch", True, "the cell has a 3-position enabling switch (Bm)"
            ),
            switch_budget=declare(
                self,
                "switch_budget",
                0.25,
                "s without a switch message before robot-in-control",
                low=0.01,
                high=60.0,
            ),
            enable_button=declare(
                self,
                "enable_button",
                0,
                "Joy button: enabling contact (middle position)",
                low=0,
                high=63,
            ),
            panic_button=declare(
                self,
                "panic_button",
                1,
                "Joy button: panic contact (fully squeezed), -1: none",
                low=-1,
                high=63,
            ),
            watchdog_period=declare(
                self,
                "watchdog_period",
                0.02,
                "s (steady clock) between watchdog checks",
                low=0.001,
                high=1.0,
            ),
        )
        try:
            case = load_case_study(self.cfg.case_study)
        except PcrcError as e:
            raise ConfigError(str(e)) from None
        self.control = ControlValue(case.role_change.params())
        budgets = {"confidence": round(self.cfg.confidence_budget * _NS)}
        if self.cfg.require_switch:
            budgets["switch"] = round(self.cfg.switch_budget * _NS)
        self.gate = AuthorityGate(budgets, self.cfg.require_switch)
        self.t_step_ns = round(case.role_change.t_step * _NS)
        self.source = self.get_fully_qualified_name()
        # a restart is a new epoch: consumers then accept the sequence starting again at 1
        self.epoch = int(Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds)
        self.seq = 0
        self.model = Authority.ROBOT
        self.last_state: ControlState | None = None
        self.last_stamp = 0
        self.published: Authority | None = None
        self.last_pub_steady = 0
        self.health = Health(self)
        latched = qos_profile(topic("pcrc/authority").qos)
        self.pub_auth = self.health.publisher(DiagnosticArray, "pcrc/authority")
        self.pub_lock = self.create_publisher(Bool, topic("pcrc/robot_in_control").name, latched)
        self.pub_cv = self.health.publisher(JointState, "pcrc/control_value")
        self.create_subscription(
            JointState,
            topic("pcrc/confidence").name,
            self._on_confidence,
            qos_profile(topic("pcrc/confidence").qos),
        )
        if self.cfg.require_switch:
            self.create_subscription(
                Joy, topic("switches").name, self._on_switches, qos_profile(topic("switches").qos)
            )
        self.create_service(Trigger, "~/rearm", self._on_rearm)
        self.create_timer(
            self.cfg.watchdog_period, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self._publish(
            self.gate.decide(self.model, steady_ns()).authority, "start-up: robot in control"
        )

    def _msg(self, authority: Authority, reason: str) -> AuthorityMsg:
        omega = self.last_state.Omega if self.last_state is not None else 0.0
        return AuthorityMsg(
            stamp_ns=self.last_stamp,
            seq=self.seq,
            source=getattr(self, "source", ""),
            authority=authority.value,
            Omega=omega,
            model=self.model.value,
            reason=reason,
            epoch=getattr(self, "epoch", 0),
        )

    def _publish(self, authority: Authority, reason: str) -> None:
        # The stamp is the time of the newest data the decision reflects (the tick), so it never
        # goes backwards, also for watchdog decisions between ticks.
        self.seq += 1
        self.pub_auth.publish(to_diagnostic_array(self._msg(authority, reason)))
        self.pub_lock.publish(Bool(data=authority is not Authority.HUMAN))
        if authority is not self.published:
            if self.published is not None:
                self.get_logger().info(
                    f"role change -> {authority.value} at t = {self.last_stamp / _NS:.2f} s ({reason})"
                )
            self.published = authority
        self.last_pub_steady = steady_ns()
        self.health.state["authority"] = authority.value
        self.health.state["reason"] = reason

    def _on_confidence(self, msg: JointState) -> None:
        try:
            nv = from_named_values(msg)
        except MessageError as e:
            self.health.reject("confidence", e.reason, e.detail)
            return
        values = nv.as_dict()
        C = values.get("C")
        if C is None or not 0.0 <= C <= 1.0:
            self.health.reject("confidence", "bad_value", str(C))
            return
        if self.last_state is not None and nv.stamp_ns <= round(self.last_state.t * _NS):
            self.health.reject("confidence", "stamp_not_increasing", str(nv.stamp_ns))
            return
        state = self.control.update(nv.stamp_ns / _NS, C)
        self.last_state = state
        self.model = state.authority
        self.health.accept("confidence")
        self.gate.arrived("confidence", steady_ns())
        names = ("C", "C_bar", "C_dot_bar", "C_ddot_bar", "omega1", "omega2", "omega3", "Omega")
        self.pub_cv.publish(
            to_named_values(
                NamedValues(
                    stamp_ns=nv.stamp_ns,
                    names=names,
                    values=tuple(getattr(state, n) for n in names),
                    flags=(0.0,) * 7 + (1.0 if self.model is Authority.HUMAN else 0.0,),
                )
            )
        )
        self.last_stamp = max(self.last_stamp, nv.stamp_ns)
        d = self.gate.decide(self.model, steady_ns())
        self._publish(d.authority, d.reason)

    def _on_switches(self, msg: Joy) -> None:
        try:
            _, buttons, _ = joy_buttons(msg)
        except MessageError as e:
            self.health.reject("switches", e.reason, e.detail)
            return
        try:
            pos = switch_position(buttons, self.cfg.enable_button, self.cfg.panic_button)
        except ValueError as e:
            self.health.reject("switches", "too_few_buttons", str(e))
            return
        self.health.accept("switches")
        self.gate.switch_position(pos, steady_ns())
        if pos is SwitchPosition.PANIC and self.published is Authority.HUMAN:
            self._publish(Authority.ROBOT, "panic (switch squeezed)")

    def _on_rearm(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.gate.rearm()
        response.success = not self.cfg.require_switch
        response.message = (
            "re-armed: control returns with fresh inputs"
            if response.success
            else "this cell re-arms by release-and-press of the enabling switch"
        )
        return response

    def _watchdog(self) -> None:
        now = steady_ns()
        d = self.gate.decide(self.model, now)
        changed = d.authority is not self.published
        quiet = now - self.last_pub_steady > self.t_step_ns
        if changed and d.authority is Authority.ROBOT:
            self._publish(Authority.ROBOT, d.reason)  # restrict at once; grant only on a tick
        elif quiet and self.published is not None:
            self._publish(self.published, d.reason)


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-arbiter``."""
    return run_node(ArbiterNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
