"""The control-authority message and the consumer-side integrity check.

Authority travels as ``diagnostic_msgs/DiagnosticArray`` on ``pcrc/authority`` (reliable,
transient-local): ``status[0].message`` is ``HUMAN`` or ``ROBOT``, ``hardware_id`` the source
node, and ``values`` carry ``seq`` (increasing per source), ``Omega``, ``model`` (the model's own
decision before the safety gate), ``reason`` and ``epoch`` (the source's start, system-clock ns:
a restarted arbiter has a newer epoch and starts its sequence again). A ``std_msgs/Bool`` lock
on ``pcrc/robot_in_control`` mirrors it for command muxes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import ns_to_stamp, stamp_to_ns

__all__ = ["AuthorityConsumer", "AuthorityMsg", "from_diagnostic_array", "to_diagnostic_array"]

STATUS_NAME = "pcrc/authority"
_AUTHORITIES = ("HUMAN", "ROBOT")


@dataclass(frozen=True, slots=True)
class AuthorityMsg:
    """One control-authority decision."""

    stamp_ns: int
    seq: int
    source: str
    authority: str  # "HUMAN" | "ROBOT"
    Omega: float
    model: str  # the model's decision, before the safety gate
    reason: str
    epoch: int = 0  # the source's start (system clock ns); 0: not sent

    @property
    def robot_in_control(self) -> bool:
        """True unless the human holds control."""
        return self.authority != "HUMAN"


def to_diagnostic_array(m: AuthorityMsg) -> DiagnosticArray:
    """Encode an authority decision."""
    st = DiagnosticStatus()
    st.level = DiagnosticStatus.OK if m.authority == "HUMAN" else DiagnosticStatus.WARN
    st.name = STATUS_NAME
    st.message = m.authority
    st.hardware_id = m.source
    st.values = [
        KeyValue(key="seq", value=str(m.seq)),
        KeyValue(key="Omega", value=repr(float(m.Omega))),
        KeyValue(key="model", value=m.model),
        KeyValue(key="reason", value=m.reason),
        KeyValue(key="epoch", value=str(m.epoch)),
    ]
    arr = DiagnosticArray()
    arr.header.stamp = ns_to_stamp(m.stamp_ns)
    arr.status = [st]
    return arr


def from_diagnostic_array(arr: DiagnosticArray) -> AuthorityMsg:
    """Decode and validate an authority decision."""
    if len(arr.status) != 1 or arr.status[0].name != STATUS_NAME:
        raise MessageError("not_authority", f"{len(arr.status)} statuses")
    st = arr.status[0]
    if st.message not in _AUTHORITIES:
        raise MessageError("bad_authority", repr(st.message))
    kv = {v.key: v.value for v in st.values}
    try:
        seq = int(kv["seq"])
        omega = float(kv["Omega"])
        epoch = int(kv.get("epoch", "0"))
    except (KeyError, ValueError) as e:
        raise MessageError("bad_fields", str(e)) from None
    if math.isnan(omega):
        raise MessageError("non_finite", "Omega")
    return AuthorityMsg(
        stamp_ns=stamp_to_ns(arr.header.stamp),
        seq=seq,
        source=str(st.hardware_id),
        authority=str(st.message),
        Omega=omega,
        model=kv.get("model", ""),
        reason=kv.get("reason", ""),
        epoch=epoch,
    )


@dataclass
class AuthorityConsumer:
    """What a robot driver or mux runs on each authority message: accepts only fresh, in-order
    messages from the expected source, and falls back to robot-in-control when none has been
    accepted for ``timeout_ns`` (a killed arbiter leaves the consumer safe). A newer ``epoch``
    is the source restarted: its sequence and stamps start again; older epochs are rejected."""

    source: str | None = None
    timeout_ns: int = 500_000_000
    accepted: int = 0
    rejected: dict[str, int] = field(default_factory=dict)
    last: AuthorityMsg | None = None
    _last_rx_ns: int | None = None

    def offer(self, arr: DiagnosticArray, now_ns: int) -> AuthorityMsg | None:
        """Check a received message at local steady time ``now_ns``; returns it if accepted."""
        try:
            m = from_diagnostic_array(arr)
        except MessageError as e:
            self._reject(e.reason)
            return None
        if self.source is not None and m.source != self.source:
            self._reject("wrong_source")
            return None
        if self.last is not None and m.epoch < self.last.epoch:
            self._reject("old_epoch")
            return None
        if self.last is not None and m.epoch == self.last.epoch:
            if m.seq == self.last.seq:
                self._reject("repeated")
                return None
            if m.seq < self.last.seq:
                self._reject("out_of_order")
                return None
            if m.stamp_ns < self.last.stamp_ns:
                self._reject("old_stamp")
                return None
        self.last = m
        self._last_rx_ns = now_ns
        self.accepted += 1
        return m

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def reset_source(self) -> None:
        """Forget the sequence (a restarted arbiter starts again at 0)."""
        self.last = None

    def robot_in_control(self, now_ns: int) -> bool:
        """The authority to obey now: robot unless a fresh accepted message says HUMAN."""
        if self.last is None or self._last_rx_ns is None:
            return True
        if now_ns - self._last_rx_ns > self.timeout_ns:
            return True
        return self.last.robot_in_control
