"""role_change_arbiter: the control value Omega, the safety gate, and control authority.

Subscribes ``pcrc/confidence`` (and ``switches`` where the cell has an enabling switch);
publishes ``pcrc/control_value`` every tick and ``pcrc/authority`` + ``pcrc/robot_in_control``
(reliable, transient-local) every tick and at once on any change. A steady-clock watchdog drives
robot-in-control as an input exceeds its staleness budget: its one-shot timer is set, after
every call, for the core's next deadline (:meth:`ArbiterCore.watchdog_due_ns`), so it wakes
only when a verdict can change, not on a fixed period.
The rules are :class:`pcrc_nodes.core.chain.arbiter.ArbiterCore`'s; this node keeps only the
subscriptions, the steady-clock timer that calls the core, and the publishers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Unpack

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from pcrc_msgs_py.authority import (
    BOOL_CDR,
    AuthorityMsg,
    KeyFileError,
    SwitchVerifier,
    authority_cdr,
    load_key_from,
)
from pcrc_msgs_py.cdr.joint_state import CdrNamedValuesEncoder
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.share import ShareMsg, share_to_diagnostic_array
from pcrc_msgs_py.values import NamedValues
from pcrc_nodes.core.chain.arbiter import CONTROL_NAMES, ArbiterCore, Decision
from pcrc_nodes.core.chain.share import ShareArbiter
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import Authority, ControlValue
from pcrc_nodes.core.safety.gate import AuthorityGate
from pcrc_nodes.errors import ConfigError, PcrcError
from pcrc_nodes.nodes.common import (
    Health,
    NodeOptions,
    declare,
    declare_future_tolerance,
    run_node,
    steady_ns,
    subscribe,
)

__all__ = ["ArbiterConfig", "ArbiterNode", "main"]

_NS = 1_000_000_000
#: control_value effort: 1 on Omega (the last value) while the model gives the human control
_FLAGS = {True: (0.0,) * 7 + (1.0,), False: (0.0,) * 8}
#: an authority's name (its value, without the enum's Python-level property per message)
_NAME = {a: a.value for a in Authority}
#: the watchdog's shortest and longest sleep (steady ns): deadlines come sooner than 10 s
_MIN_SLEEP_NS, _MAX_SLEEP_NS = 1_000_000, 10 * _NS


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
    future_tolerance: float
    authority_key_file: str
    authenticate_switches: bool
    min_release: float


class ArbiterNode(Node):
    """Omega from the confidence horizon, gated for safety, published as authority."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("role_change_arbiter", **kwargs)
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
                "s (steady clock): the watchdog re-publishes the authority at most this long"
                " after a tick period without a message (staleness restricts at its deadline)",
                low=0.001,
                high=1.0,
            ),
            future_tolerance=declare_future_tolerance(self),
            authority_key_file=declare(
                self,
                "authority_key_file",
                "",
                "file with the HMAC key that signs pcrc/authority (chmod 600);"
                " empty: $PCRC_AUTHORITY_KEY_FILE, else unsigned",
            ),
            authenticate_switches=declare(
                self,
                "authenticate_switches",
                False,
                "accept only switch messages signed with the key",
            ),
            min_release=declare(
                self,
                "min_release",
                0.1,
                "s a release must last (two messages at least) to re-arm: one forged 'released'"
                " message cannot",
                low=0.0,
                high=5.0,
            ),
        )
        key_file = self.cfg.authority_key_file
        signed_switches = self.cfg.authenticate_switches
        min_release = self.cfg.min_release
        try:
            case = load_case_study(self.cfg.case_study)
            self.key = load_key_from(key_file)
        except (PcrcError, KeyFileError) as e:
            raise ConfigError(str(e)) from None
        if signed_switches and self.key is None:
            raise ConfigError("authenticate_switches needs authority_key_file (or the env)")
        self.switch_auth = SwitchVerifier(self.key) if signed_switches and self.key else None
        budgets = {"confidence": round(self.cfg.confidence_budget * _NS)}
        if self.cfg.require_switch:
            budgets["switch"] = round(self.cfg.switch_budget * _NS)
        self.health = Health(self)
        self.core = ArbiterCore(
            ControlValue(case.role_change.params()),
            AuthorityGate(budgets, self.cfg.require_switch, round(min_release * _NS)),
            round(case.role_change.t_step * _NS),
            enable_button=self.cfg.enable_button,
            panic_button=self.cfg.panic_button,
            republish_grace_ns=round(self.cfg.watchdog_period * _NS),
            health=self.health.counts,
        )
        self.share = ShareArbiter(self.core, case.shared_control.params())
        self.source = self.get_fully_qualified_name()
        # a restart is a new epoch: consumers then accept the sequence starting again at 1
        self.epoch = int(Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds)
        latched = qos_profile(topic("pcrc/authority").qos)
        self.pub_auth = self.health.publisher(DiagnosticArray, "pcrc/authority")
        self.pub_lock = self.create_publisher(Bool, topic("pcrc/robot_in_control").name, latched)
        self.pub_cv = self.health.publisher(JointState, "pcrc/control_value")
        self.pub_share = self.create_publisher(
            DiagnosticArray, topic("pcrc/robot_share").name, latched
        )
        self.pub_shared = self.health.publisher(JointState, "pcrc/shared_control")
        self._shared = CdrNamedValuesEncoder(("alpha", "scale", "damping_gain"))
        self._cv = CdrNamedValuesEncoder(CONTROL_NAMES)
        self._on_confidence = subscribe(
            self,
            "pcrc/confidence",
            self._confidence,
            self.health,
            future_tolerance=self.cfg.future_tolerance,
        ).callback
        if self.cfg.require_switch:
            self._on_switches = subscribe(
                self,
                "switches",
                self._switches,
                self.health,
                future_tolerance=self.cfg.future_tolerance,
                check=self.switch_auth.check if self.switch_auth is not None else None,
            ).callback
        self.create_service(Trigger, "~/rearm", self._on_rearm)
        self._publish(self.core.start(steady_ns()))
        self._wd_period = self._sleep_ns()
        self._wd = self.create_timer(
            self._wd_period / _NS, self._watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    @property
    def gate(self) -> AuthorityGate:
        """The safety gate (staleness, enabling switch, latch)."""
        return self.core.gate

    @property
    def published(self) -> Authority | None:
        """The authority last published."""
        return self.core.published

    def _publish(self, d: Decision) -> None:
        # serialized here (what to_diagnostic_array's message serializes to): the authority
        # follows control_value in the same callback, so its build is on the hop too
        self.pub_auth.publish(
            authority_cdr(
                AuthorityMsg(
                    stamp_ns=d.stamp_ns,
                    seq=d.seq,
                    source=self.source,
                    authority=_NAME[d.authority],
                    Omega=d.Omega,
                    model=_NAME[d.model],
                    reason=d.reason,
                    epoch=self.epoch,
                ),
                self.key,
            )
        )
        self.pub_lock.publish(BOOL_CDR[d.authority is not Authority.HUMAN])
        self._publish_share(d)
        if d.changed:
            self.get_logger().info(
                f"role change -> {d.authority.value} at t = {d.stamp_ns / _NS:.2f} s ({d.reason})"
            )
            if d.authority is not Authority.HUMAN:
                self._log_stale(steady_ns())

    def _log_stale(self, now_ns: int) -> None:
        """For a restriction: each input past its staleness budget, and how long ago it was last
        taken (a figure well past the budget says this process ran late, not its input)."""
        gate = self.core.gate
        for name, budget in gate.budgets_ns.items():
            rx = gate.last_arrival_ns(name)
            if rx is not None and now_ns - rx > budget:
                self.get_logger().info(
                    f"stale {name}: last taken {(now_ns - rx) / _NS:.3f} s ago"
                    f" (budget {budget / _NS:.3f} s)"
                )

    def _publish_share(self, d: Decision) -> None:
        """alpha and g beside the authority (same seq, epoch and key), after it: the authority's
        hop is not lengthened; and alpha, g and the admittance damping gain 1 / g as numbers
        (``pcrc/shared_control``)."""
        v = self.share.value(d, steady_ns())
        self.pub_share.publish(
            share_to_diagnostic_array(
                ShareMsg(
                    stamp_ns=d.stamp_ns,
                    seq=d.seq,
                    source=self.source,
                    alpha=v.alpha,
                    scale=v.scale,
                    authority=_NAME[d.authority],
                    epoch=self.epoch,
                ),
                self.key,
            )
        )
        self.pub_shared.publish(self._shared.encode(d.stamp_ns, (v.alpha, v.scale, v.damping_gain)))

    def _confidence(self, stamp_ns: int, nv: NamedValues, now_ns: int) -> None:
        now = steady_ns()
        names = nv.names
        state = self.core.confidence(
            stamp_ns, nv.values[names.index("C")] if "C" in names else None, now
        )
        if state is None:
            return
        self.pub_cv.publish(
            self._cv.encode(
                stamp_ns,
                (
                    state.C,
                    state.C_bar,
                    state.C_dot_bar,
                    state.C_ddot_bar,
                    state.omega1,
                    state.omega2,
                    state.omega3,
                    state.Omega,
                ),
                flags=_FLAGS[state.authority is Authority.HUMAN],
            )
        )
        d = self.core.tick(now)
        if d is not None:
            self._publish(d)
            self._rearm_watchdog()

    def _switches(self, stamp_ns: int, buttons: tuple[int, ...], now_ns: int) -> None:
        d = self.core.switches(buttons, steady_ns())
        if d is not None:
            self._publish(d)
        self._rearm_watchdog()

    def _on_rearm(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = self.core.rearm()
        response.message = (
            "re-armed: control returns with fresh inputs"
            if response.success
            else "this cell re-arms by release-and-press of the enabling switch"
        )
        return response

    def _watchdog(self) -> None:
        d = self.core.watchdog(steady_ns())
        if d is not None:
            self._publish(d)
        self._rearm_watchdog()

    def _sleep_ns(self) -> int:
        """Steady ns until the core's next watchdog deadline (1 ms to 10 s)."""
        return min(max(self.core.watchdog_due_ns() - steady_ns(), _MIN_SLEEP_NS), _MAX_SLEEP_NS)

    def _rearm_watchdog(self) -> None:
        """Set the watchdog's timer for the core's next deadline: after each of its calls, and
        after each input (an input moves deadlines later; a timer left as it was would wake
        early, check, and sleep again)."""
        period = self._sleep_ns()
        timer = self._wd
        if period != self._wd_period:
            timer.timer_period_ns = period
            self._wd_period = period
        timer.reset()


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-arbiter``."""
    return run_node(ArbiterNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
