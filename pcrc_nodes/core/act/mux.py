"""The authority-gated command mux: which command source may reach the robot, and when to stop.

ROS-free: the node tells the core what arrived and when (local steady-clock ns), the core says
whether to forward a command or publish a stop. The rules:

* Authority is the consumer's *verdict* (``AuthorityConsumer.state``, read through
  :class:`AuthorityJudge` at every event), never a single accepted message: ``HUMAN`` or
  ``ROBOT`` while a fresh accepted message says so and nothing contradicted the stream within
  ``authority_timeout``; anything else (``none``, ``timeout``, ``conflict``: a second
  publisher under the arbiter's name) is no valid authority, so the operator's source is never
  forwarded and the output is a stop until the timeout passes clean. The rule and its timeout
  exist once, in the consumer.
* A command is forwarded only from the source whose role holds valid authority, at its arrival
  and at most once (nothing is ever re-sent, so a stale command is never forwarded again).
  Several sources of one role: the first listed that is fresh wins (twist_mux-style priority).
* On a change of the authorised role (including loss of authority) the mux publishes a stop at
  once and forwards the new role's source only from ``switch_hold`` after the change, and only
  commands that arrive from then on.
* Freshness counts from arrival: the node hands the judge each authority message with the
  middleware's receive time, and each command with its own, so a message that waited behind a
  flood is not made fresh by being read late (a stale command is ``STALE``).
* Whenever nothing may be forwarded (no valid authority, in the hold, no fresh source of the
  authorised role) the output timer publishes a stop every output period: silence or loss of
  authority gives a stop within ``authority_timeout`` + one output period, a stale active source
  within ``command_timeout`` + one output period.

Timeouts are judged by arrival on the steady clock, as the arbiter's watchdog does, so a paused
or jumping ``/clock`` cannot keep a command or an authority alive.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

from pcrc_nodes.core.model.control import Authority

__all__ = ["AuthorityJudge", "CommandMux", "MuxSource", "MuxStatus", "MuxTiming", "Verdict"]


#: the judge's clean verdicts; every other state is no valid authority
_CLEAN = {a.value: a for a in Authority}


class AuthorityJudge(Protocol):
    """Whose verdict on authority the mux obeys: ``pcrc_msgs_py.authority.AuthorityConsumer``
    (built with ``MuxTiming.authority_timeout_ns``), fed by the node with each message."""

    def state(self, now_ns: int) -> str:
        """``HUMAN`` or ``ROBOT`` (clean), else why not: ``none``, ``timeout``, ``conflict``."""
        ...


@dataclass(frozen=True, slots=True)
class MuxSource:
    """A command source: its name and the role whose authority lets it through."""

    name: str
    role: Authority


@dataclass(frozen=True, slots=True)
class MuxTiming:
    """The mux's time rules, in steady-clock nanoseconds."""

    command_timeout_ns: int = 100_000_000
    authority_timeout_ns: int = 500_000_000
    switch_hold_ns: int = 200_000_000
    output_period_ns: int = 8_000_000

    def __post_init__(self) -> None:
        for name in ("command_timeout_ns", "authority_timeout_ns", "output_period_ns"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} = {getattr(self, name)}, expected > 0")
        if self.switch_hold_ns < 0:
            raise ValueError(f"switch_hold_ns = {self.switch_hold_ns}, expected >= 0")


class Verdict(StrEnum):
    """What happened to one command."""

    FORWARDED = "forwarded"
    NO_AUTHORITY = "no_authority"  # no clean verdict: none, timed out or in conflict
    NOT_AUTHORISED = "not_authorised"  # its role does not hold authority
    SWITCH_HOLD = "switch_hold"  # its role just got authority: still in the hold
    LOWER_PRIORITY = "lower_priority"  # a higher-priority source of the same role is fresh
    STALE = "stale"  # it arrived more than command_timeout before it could be judged


@dataclass(slots=True)
class MuxStatus:
    """Counters for ``/diagnostics``."""

    forwarded: list[int]
    blocked: list[int]
    stops: int = 0
    switches: int = 0
    blocked_by: dict[str, int] = field(default_factory=dict)


class CommandMux:
    """The mux's state machine; every method takes the local steady time of its event."""

    def __init__(
        self, sources: Sequence[MuxSource], timing: MuxTiming, judge: AuthorityJudge
    ) -> None:
        if not sources:
            raise ValueError("a mux needs at least one source")
        names = [s.name for s in sources]
        if len(set(names)) != len(names):
            raise ValueError(f"source names must be unique, got {names}")
        self.sources = tuple(sources)
        self.timing = timing
        self.judge = judge
        self._role: Authority | None = None  # the role the mux currently lets through
        self._hold_until = 0
        self._stop_due = False  # a switch happened: one stop goes out at once
        self._rx: list[int | None] = [None] * len(sources)  # newest command arrival per source
        self.status = MuxStatus(forwarded=[0] * len(sources), blocked=[0] * len(sources))

    # -- inputs ------------------------------------------------------------------------------

    def refresh(self, now_ns: int) -> None:
        """Apply the judge's verdict at ``now_ns``; a change is a switch (then
        :meth:`take_stop` says True). The node calls it before handing an authority message to
        the judge (a lapse before the message is a switch too) and after it."""
        self._update_role(now_ns)

    def command(self, index: int, now_ns: int, rx_ns: int | None = None) -> Verdict:
        """A valid command from source ``index``, received at ``rx_ns`` (default ``now_ns``),
        is judged at ``now_ns``: forward it now, or why not. Its freshness counts from its
        arrival, so a command that waited in a queue is not made fresh by being read late.

        Afterwards :meth:`take_stop` says whether the authority lapsed meanwhile (stop now)."""
        self._update_role(now_ns)
        rx = now_ns if rx_ns is None else min(rx_ns, now_ns)
        prev = self._rx[index]
        self._rx[index] = rx if prev is None else max(prev, rx)
        verdict = self._judge(index, now_ns, rx)
        if verdict is Verdict.FORWARDED:
            self.status.forwarded[index] += 1
        else:
            self.status.blocked[index] += 1
            self.status.blocked_by[verdict.value] = self.status.blocked_by.get(verdict.value, 0) + 1
        return verdict

    def tick(self, now_ns: int) -> bool:
        """The output timer fired; True: publish a stop now (and it is counted)."""
        self._update_role(now_ns)
        due, self._stop_due = self._stop_due, False
        if due or self.active(now_ns) is None:
            self.status.stops += 1
            return True
        return False

    def switching(self, now_ns: int) -> bool:
        """True if the authorised role at ``now_ns`` differs from the one last applied (the
        next event there will be a switch); changes nothing."""
        return self.valid_authority(now_ns) is not self._role

    def take_stop(self) -> bool:
        """True once after a switch of the authorised role: publish a stop now (counted)."""
        if not self._stop_due:
            return False
        self._stop_due = False
        self.status.stops += 1
        return True

    # -- state -------------------------------------------------------------------------------

    def valid_authority(self, now_ns: int) -> Authority | None:
        """The authority to obey now: the judge's clean verdict, or None (none, timed out, or
        in conflict)."""
        return _CLEAN.get(self.judge.state(now_ns))

    def active(self, now_ns: int) -> int | None:
        """The source whose commands are forwarded now, or None (then the output is a stop)."""
        role = self._role
        if role is None or now_ns < self._hold_until:
            return None
        for i, s in enumerate(self.sources):
            rx = self._rx[i]
            if (
                s.role is role
                and rx is not None
                and rx >= self._hold_until
                and now_ns - rx <= self.timing.command_timeout_ns
            ):
                return i
        return None

    def reason(self, now_ns: int) -> str:
        """Why the output is what it is now (for ``/diagnostics``)."""
        role = self.valid_authority(now_ns)
        if role is None:
            state = self.judge.state(now_ns)
            if state == "conflict":
                return "stop: authority conflict (a second publisher under the arbiter's name)"
            return f"stop: no valid authority ({state})"
        if self._role is not None and now_ns < self._hold_until:
            return f"stop: switch hold to {role.value}"
        i = self.active(now_ns)
        if i is None:
            return f"stop: no fresh {role.value} source"
        return f"forwarding {self.sources[i].name} ({role.value})"

    # -- rules -------------------------------------------------------------------------------

    def _update_role(self, now_ns: int) -> None:
        role = self.valid_authority(now_ns)
        if role is self._role:
            return
        self._role = role
        self._hold_until = now_ns + self.timing.switch_hold_ns
        self._stop_due = True
        self.status.switches += 1

    def _judge(self, index: int, now_ns: int, rx: int) -> Verdict:
        role = self._role
        if role is None:
            return Verdict.NO_AUTHORITY
        if self.sources[index].role is not role:
            return Verdict.NOT_AUTHORISED
        if now_ns < self._hold_until or rx < self._hold_until:
            return Verdict.SWITCH_HOLD
        if now_ns - rx > self.timing.command_timeout_ns:
            return Verdict.STALE
        if self.active(now_ns) != index:
            return Verdict.LOWER_PRIORITY
        return Verdict.FORWARDED
