"""The role-change arbiter without ROS: the control value Omega, the safety gate, and the
watchdog rules that decide what authority to publish and when.

Inputs are the confidence samples (stamp, C), the enabling-switch buttons, the operator's
re-arm and the watchdog's calls, each with the local steady-clock time; outputs are the
control state to publish and the authority decisions to publish, in order. The rules:

* **restrict at once**: a decision that takes authority from the human is published in the
  call that makes it due: a released or squeezed switch in :meth:`ArbiterCore.switches`, a
  stale input in the watchdog call at its deadline (:meth:`ArbiterCore.watchdog_due_ns`: the
  node's steady timer runs then, not on a fixed period);
* **grant only on a tick**: authority goes to the human only with a confidence sample (a
  tick), never from the watchdog;
* **re-publish**: with nothing published for a tick period and ``republish_grace`` (a late
  tick is not raced), the watchdog publishes the current authority again (consumers time out
  without it);
* staleness, latching and re-arming are :class:`pcrc_nodes.core.safety.gate.AuthorityGate`'s.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from pcrc_nodes.core.model.control import Authority, ControlState, ControlValue
from pcrc_nodes.core.safety.gate import AuthorityGate, SwitchPosition, switch_position
from pcrc_nodes.core.safety.health import HealthCounts

__all__ = ["CONTROL_NAMES", "ArbiterCore", "Decision"]

_NS = 1_000_000_000

#: The names of ``pcrc/control_value``, in order (ControlState fields).
CONTROL_NAMES = ("C", "C_bar", "C_dot_bar", "C_ddot_bar", "omega1", "omega2", "omega3", "Omega")


class Decision(NamedTuple):
    """One authority message to publish."""

    stamp_ns: int  # the newest data the decision reflects (never goes backwards)
    seq: int  # 1, 2, ... per arbiter start
    authority: Authority
    Omega: float
    model: Authority  # the model's own decision, before the gate
    reason: str
    changed: bool  # a different authority from the previous message (False for the first)


class ArbiterCore:
    """Omega from the confidence horizon, gated for safety, as authority decisions."""

    def __init__(
        self,
        control: ControlValue,
        gate: AuthorityGate,
        t_step_ns: int,
        *,
        enable_button: int = 0,
        panic_button: int = 1,
        republish_grace_ns: int = 20_000_000,
        health: HealthCounts | None = None,
    ) -> None:
        if republish_grace_ns < 0:
            raise ValueError(f"republish_grace_ns must be >= 0, got {republish_grace_ns}")
        self.control = control
        self.gate = gate
        self.t_step_ns = t_step_ns
        self.enable_button = enable_button
        self.panic_button = panic_button
        self.republish_grace_ns = republish_grace_ns
        self.health = health if health is not None else HealthCounts()
        self.seq = 0
        self.model = Authority.ROBOT
        self.last_state: ControlState | None = None
        self.last_stamp = 0
        #: the authority last published (None before the start-up message)
        self.published: Authority | None = None
        self.last_pub_ns = 0
        self._tick_due = False
        #: when the gate last judged every input's staleness (a watchdog call or a tick)
        self._checked_ns: int | None = None

    def start(self, now_ns: int) -> Decision:
        """The start-up message: the robot in control (a start is a fail-safe)."""
        return self._decide(
            self.gate.decide(self.model, now_ns).authority, "start-up: robot in control", now_ns
        )

    def confidence(self, stamp_ns: int, C: float | None, now_ns: int) -> ControlState | None:
        """A confidence sample: the new control state to publish, or None when the sample is
        rejected (counted). The authority decision follows with :meth:`tick`."""
        health = self.health
        if C is None or not 0.0 <= C <= 1.0:
            health.reject("confidence", "bad_value", str(C))
            return None
        t = stamp_ns / _NS
        last = self.last_state
        if last is not None and t <= last.t:
            health.reject("confidence", "stamp_not_increasing", str(stamp_ns))
            return None
        state = self.control.update(t, C)
        self.last_state = state
        self.model = state.authority
        health.accept("confidence")
        self.gate.arrived("confidence", now_ns)
        if stamp_ns > self.last_stamp:
            self.last_stamp = stamp_ns
        self._tick_due = True
        return state

    def tick(self, now_ns: int) -> Decision | None:
        """The decision of the tick just given to :meth:`confidence` (the only moment control
        may go to the human); None without a new accepted sample."""
        if not self._tick_due:
            return None
        self._tick_due = False
        d = self.gate.decide(self.model, now_ns)
        self._checked_ns = now_ns
        return self._decide(d.authority, d.reason, now_ns)

    def switches(self, buttons: Sequence[int], now_ns: int) -> Decision | None:
        """Enabling-switch buttons: a panic or a release while the human holds control is
        published at once (as is any other restriction then due); otherwise the gate only
        notes the position (a press grants nothing until the next tick)."""
        try:
            pos = switch_position(buttons, self.enable_button, self.panic_button)
        except ValueError as e:
            self.health.reject("switches", "too_few_buttons", str(e))
            return None
        self.health.accept("switches")
        self.gate.switch_position(pos, now_ns)
        if self.published is not Authority.HUMAN:
            return None
        if pos is SwitchPosition.PANIC:
            return self._decide(Authority.ROBOT, "panic (switch squeezed)", now_ns)
        d = self.gate.decide(self.model, now_ns)
        if d.authority is Authority.ROBOT:
            return self._decide(Authority.ROBOT, d.reason, now_ns)  # released: at once
        return None

    def watchdog(self, now_ns: int) -> Decision | None:
        """The timed check: restrict at once, re-publish when quiet, never grant."""
        d = self.gate.decide(self.model, now_ns)
        self._checked_ns = now_ns
        if d.authority is not self.published and d.authority is Authority.ROBOT:
            return self._decide(Authority.ROBOT, d.reason, now_ns)  # restrict at once
        quiet = now_ns - self.last_pub_ns
        if quiet > self.t_step_ns + self.republish_grace_ns and self.published is not None:
            return self._decide(self.published, d.reason, now_ns)
        return None

    def watchdog_due_ns(self) -> int:
        """When :meth:`watchdog` must next run, absent new input (steady ns): the first
        input's staleness deadline not yet judged (1 ns past its budget after its last
        arrival: there the gate restricts and latches) or, if earlier, the re-publish time (a
        tick period, 1 ns and ``republish_grace_ns`` after the last message). A deadline is
        judged once a watchdog call or a tick at or after it has run; it is then never due
        again (a stale input stays stale until it arrives: no check can change that), so the
        time returned is never one already judged. Inputs and messages only move these later,
        and a switch restricts in its own call, so a node that runs the watchdog at this time
        (and again when it returns) restricts as early as a check every nanosecond would."""
        due = self.last_pub_ns + self.t_step_ns + 1 + self.republish_grace_ns
        checked = self._checked_ns
        for name, budget in self.gate.budgets_ns.items():
            rx = self.gate.last_arrival_ns(name)
            if rx is None:
                continue
            deadline = rx + budget + 1
            if deadline < due and (checked is None or deadline > checked):
                due = deadline
        return due

    def rearm(self) -> bool:
        """The operator's acknowledgement (``~/rearm``); False where the cell re-arms by the
        enabling switch instead."""
        self.gate.rearm()
        return not self.gate.require_switch

    def _decide(self, authority: Authority, reason: str, now_ns: int) -> Decision:
        self.seq += 1
        changed = self.published is not None and authority is not self.published
        self.published = authority
        self.last_pub_ns = now_ns
        omega = self.last_state.Omega if self.last_state is not None else 0.0
        state = self.health.state
        state["authority"] = authority.value
        state["reason"] = reason
        return Decision(self.last_stamp, self.seq, authority, omega, self.model, reason, changed)
