"""The robot-share message (``pcrc/robot_share``) and its consumer: alpha and g beside the authority.

The arbiter publishes one share message with every authority message, as a
``diagnostic_msgs/DiagnosticArray`` (reliable, transient-local): ``status[0].message`` is alpha
(``repr``), ``hardware_id`` the source node, and ``values`` carry ``seq`` (the authority
message's own), ``alpha``, ``scale`` (g), ``authority`` (the decision it accompanies) and
``epoch`` (the arbiter's). Signed with the authority's key (``sig``: HMAC-SHA256 over source,
epoch, seq, stamp, alpha, g and the decision, under its own domain tag, so an authority
signature is never a share signature).

:class:`ShareConsumer` applies the authority's rules to it unchanged (source, key, epoch,
sequence, timeout, conflict): each verified share message is offered to an
:class:`~pcrc_msgs_py.authority.AuthorityConsumer` as the authority record it stands for (alpha
and g in its ``reason``, so another alpha under the same sequence is a conflict). Its verdict is
what a blending mux obeys: ``none``/``timeout`` (stop), ``conflict`` (alpha = 1) or the alpha.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from pcrc_msgs_py.authority import (
    AuthorityConsumer,
    AuthorityMsg,
    signature,
    to_diagnostic_array,
)
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import ns_to_stamp, stamp_to_ns

__all__ = [
    "SHARE_STATUS_NAME",
    "ShareConsumer",
    "ShareMsg",
    "ShareVerdict",
    "share_from_diagnostic_array",
    "share_signature",
    "share_to_diagnostic_array",
    "verify_share",
]

SHARE_STATUS_NAME = "pcrc/robot_share"
_SIG_KEY = "sig"


@dataclass(frozen=True, slots=True)
class ShareMsg:
    """One robot-share value, published with the authority decision of the same ``seq``."""

    stamp_ns: int
    seq: int
    source: str
    alpha: float  # the robot's share in a blended command, [0, 1]
    scale: float  # g: the speed scale of the human's commands, (0, 1]
    authority: str  # "HUMAN" | "ROBOT": the decision it accompanies
    epoch: int = 0
    sig: str = field(default="", compare=False)


def _signed_bytes(m: ShareMsg) -> bytes:
    fields = [
        "pcrc-robot-share-v1",
        m.source,
        m.epoch,
        m.seq,
        m.stamp_ns,
        repr(float(m.alpha)),
        repr(float(m.scale)),
        m.authority,
    ]
    return json.dumps(fields, separators=(",", ":")).encode()


def share_signature(m: ShareMsg, key: bytes) -> str:
    """HMAC-SHA256 of ``m``'s fields, hex."""
    return hmac.new(key, _signed_bytes(m), hashlib.sha256).hexdigest()


def verify_share(m: ShareMsg, key: bytes) -> bool:
    """True if ``m`` carries a valid signature under ``key`` (constant-time compare)."""
    return bool(m.sig) and hmac.compare_digest(m.sig, share_signature(m, key))


def share_to_diagnostic_array(m: ShareMsg, key: bytes | None = None) -> DiagnosticArray:
    """Encode a share value; with ``key``, signed."""
    st = DiagnosticStatus()
    st.level = DiagnosticStatus.OK
    st.name = SHARE_STATUS_NAME
    st.message = repr(float(m.alpha))
    st.hardware_id = m.source
    st.values = [
        KeyValue(key="seq", value=str(m.seq)),
        KeyValue(key="alpha", value=repr(float(m.alpha))),
        KeyValue(key="scale", value=repr(float(m.scale))),
        KeyValue(key="authority", value=m.authority),
        KeyValue(key="epoch", value=str(m.epoch)),
    ]
    sig = share_signature(m, key) if key is not None else m.sig
    if sig:
        st.values.append(KeyValue(key=_SIG_KEY, value=sig))
    arr = DiagnosticArray()
    arr.header.stamp = ns_to_stamp(m.stamp_ns)
    arr.status = [st]
    return arr


def share_from_diagnostic_array(arr: DiagnosticArray) -> ShareMsg:
    """Decode and validate a share value; MessageError names the reason."""
    if len(arr.status) != 1 or arr.status[0].name != SHARE_STATUS_NAME:
        raise MessageError("not_share", f"{len(arr.status)} statuses")
    st = arr.status[0]
    kv = {v.key: v.value for v in st.values}
    try:
        seq = int(kv["seq"])
        alpha = float(kv["alpha"])
        scale = float(kv["scale"])
        epoch = int(kv.get("epoch", "0"))
        authority = kv["authority"]
    except (KeyError, ValueError) as e:
        raise MessageError("bad_fields", str(e)) from None
    if not (math.isfinite(alpha) and 0.0 <= alpha <= 1.0):
        raise MessageError("bad_alpha", repr(alpha))
    if not (math.isfinite(scale) and 0.0 < scale <= 1.0):
        raise MessageError("bad_scale", repr(scale))
    if authority not in ("HUMAN", "ROBOT"):
        raise MessageError("bad_authority", repr(authority))
    return ShareMsg(
        stamp_ns=stamp_to_ns(arr.header.stamp),
        seq=seq,
        source=str(st.hardware_id),
        alpha=alpha,
        scale=scale,
        authority=authority,
        epoch=epoch,
        sig=kv.get(_SIG_KEY, ""),
    )


class ShareVerdict(NamedTuple):
    """What a consumer obeys now: ``state`` is ``none``, ``timeout``, ``conflict`` or ``ok``;
    ``alpha`` and ``scale`` are the ones to apply (1 and the last g under doubt)."""

    state: str
    alpha: float
    scale: float

    @property
    def valid(self) -> bool:
        """True when a fresh, uncontested share is in force (else: stop or alpha = 1)."""
        return self.state == "ok"


class ShareConsumer:
    """The authority's consumer rules applied to share messages (see the module docstring)."""

    def __init__(
        self, source: str | None = None, timeout_ns: int = 500_000_000, key: bytes | None = None
    ) -> None:
        self.key = key
        self.rejected: dict[str, int] = {}
        self._inner = AuthorityConsumer(source=source, timeout_ns=timeout_ns, key=key)
        self.last: ShareMsg | None = None

    @property
    def accepted(self) -> int:
        """Share messages accepted so far."""
        return self._inner.accepted

    def offer(self, arr: DiagnosticArray, now_ns: int) -> ShareMsg | None:
        """Check a received share message at local steady time ``now_ns``; returns it if accepted."""
        try:
            m = share_from_diagnostic_array(arr)
        except MessageError as e:
            self._reject(e.reason)
            return None
        if self.key is not None:
            if not m.sig:
                self._reject("unsigned")
                return None
            if not verify_share(m, self.key):
                self._reject("bad_signature")
                return None
        record = AuthorityMsg(
            stamp_ns=m.stamp_ns,
            seq=m.seq,
            source=m.source,
            authority=m.authority,
            Omega=m.alpha,
            model=m.authority,
            reason=f"{m.alpha!r} {m.scale!r}",
            epoch=m.epoch,
        )
        if self.key is not None:  # verified above: the record carries the same proof
            record = replace(record, sig=signature(record, self.key))
        before = dict(self._inner.rejected)
        accepted = self._inner.offer(to_diagnostic_array(record), now_ns)
        for why, n in self._inner.rejected.items():
            if n != before.get(why, 0):
                self._reject(why)
        if accepted is None:
            return None
        self.last = m
        return m

    def verdict(self, now_ns: int) -> ShareVerdict:
        """The share to apply now: fresh and uncontested (``ok``), or the doubt."""
        state = self._inner.state(now_ns)
        last = self.last
        scale = last.scale if last is not None else 1.0
        if state in ("HUMAN", "ROBOT") and last is not None:
            return ShareVerdict("ok", last.alpha, last.scale)
        if state == "conflict":
            return ShareVerdict("conflict", 1.0, scale)
        return ShareVerdict(state, 1.0, scale)

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
