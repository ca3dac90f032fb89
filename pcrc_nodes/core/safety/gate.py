"""The safety gate between the model's decision and the published authority.

pcrc may only *restrict* the human's authority when in doubt. The gate starts with the robot in
control, hands control to the human only once every required input is fresh and the enabling
switch has been released and pressed to its middle position, and drops to the robot at once on
a stale input, a released switch or panic. After any fail-safe (stale input, panic, restart)
it stays latched until fresh data *and* a full release-and-press.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import IntEnum

from pcrc_nodes.core.model.control import Authority

__all__ = [
    "AuthorityGate",
    "EnablingSwitch",
    "GateDecision",
    "SwitchPosition",
    "switch_position",
]


class SwitchPosition(IntEnum):
    """A three-position enabling switch (IEC 60204-1 / ISO 10218 style)."""

    RELEASED = 0
    ENABLE = 1  # middle position: the only one that enables
    PANIC = 2  # fully squeezed


def switch_position(buttons: Sequence[int], enable: int, panic: int) -> SwitchPosition:
    """Joy buttons -> 3-position state: the panic contact wins, then the enable contact."""
    need = max(enable, panic)
    if len(buttons) <= need:
        raise ValueError(f"{len(buttons)} buttons, need index {need}")
    if panic >= 0 and buttons[panic]:
        return SwitchPosition.PANIC
    return SwitchPosition.ENABLE if buttons[enable] else SwitchPosition.RELEASED


class EnablingSwitch:
    """Tracks a three-position switch; ``armed`` only after release then middle.

    Going from squeezed back to middle never enables without a release first. With
    ``min_release_ns`` > 0 a release counts only once it has been reported by at least two
    messages spanning that long with nothing else in between, so one forged (or glitched)
    "released" message cannot re-arm a latch while the operator holds the switch.
    """

    def __init__(self, min_release_ns: int = 0) -> None:
        if min_release_ns < 0:
            raise ValueError(f"min_release_ns must be >= 0, got {min_release_ns}")
        self.min_release_ns = min_release_ns
        self.position = SwitchPosition.RELEASED
        self._released_since_disable = False
        self._release_run: tuple[int, int] | None = None  # (first stamp, messages)
        self._release_ok = False
        self.armed = False

    def update(self, position: SwitchPosition, now_ns: int = 0) -> None:
        """Feed the switch's current position (reported at local time ``now_ns``)."""
        if position is SwitchPosition.RELEASED:
            start, n = self._release_run or (now_ns, 0)
            self._release_run = (start, n + 1)
            if self.min_release_ns == 0 or (n + 1 >= 2 and now_ns - start >= self.min_release_ns):
                self._release_ok = True
            if self._release_ok:
                self._released_since_disable = True
            self.armed = False
        else:
            self._release_run = None
            self._release_ok = False
            if position is SwitchPosition.PANIC:
                self._released_since_disable = False
                self.armed = False
            elif self._released_since_disable:
                self.armed = True
        self.position = position

    def disarm(self) -> None:
        """Require a fresh release-and-press (after a fail-safe)."""
        self.armed = False
        self._released_since_disable = self._release_ok


@dataclass(frozen=True, slots=True)
class GateDecision:
    """The published authority and why."""

    authority: Authority
    reason: str


class AuthorityGate:
    """Combines the model's authority with input freshness and the enabling switch.

    Times are local steady-clock nanoseconds: freshness is judged by when data *arrived*,
    so a paused or jumping ``/clock`` cannot keep stale data alive.
    """

    def __init__(
        self, budgets_ns: Mapping[str, int], require_switch: bool, min_release_ns: int = 0
    ) -> None:
        if any(b <= 0 for b in budgets_ns.values()):
            raise ValueError(f"staleness budgets must be > 0 ns, got {dict(budgets_ns)}")
        self.budgets_ns = dict(budgets_ns)
        self.require_switch = require_switch
        self.switch = EnablingSwitch(min_release_ns)
        self.latched = True  # a (re)start is a fail-safe
        self.latch_reason = "start-up"
        self._rx: dict[str, int] = {}

    def arrived(self, name: str, now_ns: int) -> None:
        """Valid data from input ``name`` arrived at ``now_ns``."""
        if name not in self.budgets_ns:
            raise KeyError(f"unknown gate input {name!r}; known {sorted(self.budgets_ns)}")
        self._rx[name] = now_ns

    def last_arrival_ns(self, name: str) -> int | None:
        """When valid data from input ``name`` last arrived (None: not yet)."""
        return self._rx.get(name)

    def switch_position(self, position: SwitchPosition, now_ns: int) -> None:
        """The enabling switch's position arrived at ``now_ns``."""
        self.switch.update(position, now_ns)
        if position is SwitchPosition.PANIC:
            self._latch("panic")
        if "switch" in self.budgets_ns:
            self._rx["switch"] = now_ns

    def _latch(self, reason: str) -> None:
        if not self.latched:
            self.latched = True
            self.latch_reason = reason
        self.switch.disarm()

    def rearm(self) -> None:
        """Operator acknowledgement for cells without an enabling switch (a service call)."""
        if self.latched and not self.require_switch and self.latch_reason != "start-up":
            self.latch_reason = "start-up"  # clears on the next decision with fresh inputs

    def stale_inputs(self, now_ns: int) -> list[str]:
        """Inputs with no valid data yet or none within their budget."""
        out = []
        for name, budget in self.budgets_ns.items():
            rx = self._rx.get(name)
            if rx is None or now_ns - rx > budget:
                out.append(name)
        return out

    def decide(self, model: Authority, now_ns: int) -> GateDecision:
        """The authority to publish now."""
        stale = self.stale_inputs(now_ns)
        if stale:
            ever = [n for n in stale if n in self._rx]
            if ever:
                self._latch(f"stale {', '.join(ever)}")
            return GateDecision(Authority.ROBOT, f"waiting for fresh {', '.join(stale)}")
        if self.require_switch:
            pos = self.switch.position
            if pos is SwitchPosition.PANIC:
                return GateDecision(Authority.ROBOT, "panic (switch squeezed)")
            if pos is SwitchPosition.RELEASED:
                return GateDecision(Authority.ROBOT, "enabling switch released")
            if not self.switch.armed:
                return GateDecision(
                    Authority.ROBOT, f"latched after {self.latch_reason}: release and press"
                )
        if self.latched:
            if not self.require_switch and self.latch_reason != "start-up":
                return GateDecision(
                    Authority.ROBOT, f"latched after {self.latch_reason}: call ~/rearm"
                )
            self.latched = False  # fresh data and (where required) a release-and-press
        if model is Authority.ROBOT:
            return GateDecision(Authority.ROBOT, "model: Omega < 0")
        return GateDecision(Authority.HUMAN, "model: Omega >= 0")
