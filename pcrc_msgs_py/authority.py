"""The control-authority message and the consumer-side integrity check.

Authority travels as ``diagnostic_msgs/DiagnosticArray`` on ``pcrc/authority`` (reliable,
transient-local): ``status[0].message`` is ``HUMAN`` or ``ROBOT``, ``hardware_id`` the source
node, and ``values`` carry ``seq`` (increasing per source), ``Omega``, ``model`` (the model's own
decision before the safety gate), ``reason`` and ``epoch`` (the source's start, system-clock ns:
a restarted arbiter has a newer epoch and starts its sequence again). A ``std_msgs/Bool`` lock
on ``pcrc/robot_in_control`` mirrors it for command muxes.

With a shared key (a file named by the ``authority_key_file`` parameter or
``$PCRC_AUTHORITY_KEY_FILE``, never a topic) one more value, ``sig``, carries an HMAC-SHA256 over
source, epoch, seq, stamp and the decision; a consumer holding the key rejects anything else.
The Bool lock cannot be signed: a keyed consumer reads the authority message.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
import os
import stat
import struct
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import Joy

from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import MAX_WIRE_INT, ns_to_stamp, stamp_to_ns

__all__ = [
    "BOOL_CDR",
    "EPOCH_TOLERANCE_NS",
    "KEY_FILE_ENV",
    "AuthorityConsumer",
    "AuthorityMsg",
    "KeyFileError",
    "SwitchVerifier",
    "authority_cdr",
    "authority_from_fields",
    "from_diagnostic_array",
    "key_file_from",
    "load_key",
    "load_key_from",
    "sign_joy",
    "signature",
    "to_diagnostic_array",
    "verify",
]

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
    sig: str = field(default="", compare=False)  # hex HMAC-SHA256 (see signature()); "": none

    @property
    def robot_in_control(self) -> bool:
        """True unless the human holds control."""
        return self.authority != "HUMAN"


def to_diagnostic_array(m: AuthorityMsg, key: bytes | None = None) -> DiagnosticArray:
    """Encode an authority decision; with ``key``, signed (one more ``values`` key, ``sig``)."""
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
    sig = signature(m, key) if key is not None else m.sig
    if sig:
        st.values.append(KeyValue(key=SIG_KEY, value=sig))
    arr = DiagnosticArray()
    arr.header.stamp = ns_to_stamp(m.stamp_ns)
    arr.status = [st]
    return arr


_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")  # header.stamp sec, nanosec
_NS = 1_000_000_000
_INT32_MAX = 2**31 - 1


def _cdr_string(text: str) -> bytes:
    """A CDR string without its alignment: the length with the NUL, the bytes, the NUL."""
    raw = text.encode("utf-8")
    return _U32.pack(len(raw) + 1) + raw + b"\x00"


_ZEROS = (b"", b"\x00", b"\x00\x00", b"\x00\x00\x00")  # padding by length
_VALUE_KEYS = tuple(_cdr_string(k) for k in ("seq", "Omega", "model", "reason", "epoch", "sig"))


@lru_cache(maxsize=64)
def _status_head(authority: str, source: str) -> bytes:
    """Bytes 12.. of an authority message up to its values: the empty frame_id, the status
    count, level, name, message and hardware_id (the same for every message of a source and
    decision). The bytes before them (12) are 4-aligned, so this never changes with the stamp."""
    out = bytearray(b"\x01\x00\x00\x00\x00\x00\x00\x00")  # frame_id "": length 1, NUL, pad
    out += _U32.pack(1)  # one status
    out += DiagnosticStatus.OK if authority == "HUMAN" else DiagnosticStatus.WARN  # a byte
    for text in (STATUS_NAME, authority, source):
        out += _ZEROS[-(len(out) + 8) % 4]  # this block starts at byte 12, payload at 4
        out += _cdr_string(text)
    out += _ZEROS[-(len(out) + 8) % 4]
    return bytes(out)


def authority_cdr(m: AuthorityMsg, key: bytes | None = None) -> bytes:
    """:func:`to_diagnostic_array` ``(m, key)`` as the CDR bytes its publisher would send
    (``Publisher.publish(bytes)``): no message objects built, no rclpy conversion. A test pins
    the bytes against rclpy's and rosbags' serializers."""
    if m.stamp_ns < 0:
        raise MessageError("negative_stamp", f"{m.stamp_ns} ns")
    sec, nsec = divmod(m.stamp_ns, _NS)
    if sec > _INT32_MAX:
        raise MessageError("stamp_out_of_range", f"{m.stamp_ns} ns")
    sig = signature(m, key) if key is not None else m.sig
    values = [str(m.seq), repr(float(m.Omega)), m.model, m.reason, str(m.epoch)]
    if sig:
        values.append(sig)
    out = bytearray(b"\x00\x01\x00\x00")
    out += _STAMP.pack(sec, nsec)
    out += _status_head(m.authority, m.source)
    out += _U32.pack(len(values))
    for k, v in zip(_VALUE_KEYS, values, strict=False):
        out += _ZEROS[-len(out) % 4]  # the payload starts at byte 4: the same alignment
        out += k
        out += _ZEROS[-len(out) % 4]
        raw = v.encode("utf-8")
        out += _U32.pack(len(raw) + 1)
        out += raw
        out.append(0)
    return bytes(out)


#: ``std_msgs/Bool`` as CDR bytes (the ``pcrc/robot_in_control`` lock, published raw)
BOOL_CDR = {True: b"\x00\x01\x00\x00\x01", False: b"\x00\x01\x00\x00\x00"}


def from_diagnostic_array(arr: DiagnosticArray) -> AuthorityMsg:
    """Decode and validate an authority decision."""
    if len(arr.status) != 1:
        return authority_from_fields(stamp_to_ns(arr.header.stamp), len(arr.status), "", "", "", {})
    st = arr.status[0]
    return authority_from_fields(
        stamp_to_ns(arr.header.stamp),
        1,
        st.name,
        st.message,
        st.hardware_id,
        {v.key: v.value for v in st.values},
    )


def authority_from_fields(
    stamp_ns: int,
    statuses: int,
    name: str,
    message: str,
    hardware_id: str,
    kv: Mapping[str, str],
) -> AuthorityMsg:
    """:func:`from_diagnostic_array` of a DiagnosticArray's fields (how many statuses, the
    first one's name, message, hardware_id and its values by key, the last of a repeated
    key), with its checks in their order: what a decoder reading the fields itself (the Jexo
    bag replay's) calls."""
    if statuses != 1 or name != STATUS_NAME:
        raise MessageError("not_authority", f"{statuses} statuses")
    if message not in _AUTHORITIES:
        raise MessageError("bad_authority", repr(message))
    try:
        seq = int(kv["seq"])
        omega = float(kv["Omega"])
        epoch = int(kv.get("epoch", "0"))
    except (KeyError, ValueError) as e:
        raise MessageError("bad_fields", str(e)) from None
    if not math.isfinite(omega):
        raise MessageError("non_finite", "Omega")
    for what, n in (("stamp", stamp_ns), ("seq", seq), ("epoch", epoch)):
        if not 0 <= n <= MAX_WIRE_INT:  # checked before any arithmetic on it
            raise MessageError("out_of_range", f"{what} = {n}")
    return AuthorityMsg(
        stamp_ns=stamp_ns,
        seq=seq,
        source=str(hardware_id),
        authority=str(message),
        Omega=omega,
        model=kv.get("model", ""),
        reason=kv.get("reason", ""),
        epoch=epoch,
        sig=kv.get(SIG_KEY, ""),
    )


#: how far (ns) an epoch may lie in the future of the consumer's system clock (clock skew
#: between hosts); anything later is a forgery or a broken clock and is rejected
EPOCH_TOLERANCE_NS = 10_000_000_000

#: the environment variable naming the key file when no parameter does
KEY_FILE_ENV = "PCRC_AUTHORITY_KEY_FILE"

#: the ``values`` key holding the signature (hex HMAC-SHA256)
SIG_KEY = "sig"

_MIN_KEY_BYTES = 16
_MAX_KEY_BYTES = 4096


class KeyFileError(ValueError):
    """The key file is missing, unreadable, too short or readable by others."""


def key_file_from(parameter: str = "") -> str:
    """The key file to use: the parameter if set, else ``$PCRC_AUTHORITY_KEY_FILE``, else ""."""
    return parameter or os.environ.get(KEY_FILE_ENV, "")


def load_key(path: str | os.PathLike[str]) -> bytes:
    """Read a shared HMAC key: the file's content without surrounding whitespace, at least 16
    bytes, and the file readable by its owner only (``chmod 600``), like an ssh key."""
    p = Path(path)
    try:
        st = p.stat()
        if not stat.S_ISREG(st.st_mode):
            raise KeyFileError(f"authority key file {p}: not a regular file")
        if st.st_size > _MAX_KEY_BYTES:
            raise KeyFileError(f"authority key file {p}: {st.st_size} bytes, at most 4096")
        if st.st_mode & 0o077:
            raise KeyFileError(
                f"authority key file {p}: mode {stat.S_IMODE(st.st_mode):o} lets others read"
                f" it; run chmod 600 {p}"
            )
        key = p.read_bytes().strip()
    except OSError as e:
        raise KeyFileError(f"authority key file {p}: cannot read: {e.strerror}") from None
    if len(key) < _MIN_KEY_BYTES:
        raise KeyFileError(
            f"authority key file {p}: {len(key)} bytes, need at least {_MIN_KEY_BYTES}"
            " (e.g. head -c 32 /dev/urandom | base64 > FILE)"
        )
    return key


def load_key_from(parameter: str = "") -> bytes | None:
    """The key named by ``parameter`` or the environment, or None when neither names one."""
    path = key_file_from(parameter)
    return load_key(path) if path else None


def signed_bytes(m: AuthorityMsg) -> bytes:
    """What the signature covers: source, epoch, seq, stamp and the decision, as a JSON array
    (unambiguous whatever the source name holds)."""
    fields = ["pcrc-authority-v1", m.source, m.epoch, m.seq, m.stamp_ns, m.authority]
    return json.dumps(fields, separators=(",", ":")).encode()


def signature(m: AuthorityMsg, key: bytes) -> str:
    """HMAC-SHA256 of ``m``'s signed fields, hex."""
    return hmac.new(key, signed_bytes(m), hashlib.sha256).hexdigest()


def verify(m: AuthorityMsg, key: bytes) -> bool:
    """True if ``m`` carries a valid signature under ``key`` (constant-time compare)."""
    return bool(m.sig) and hmac.compare_digest(m.sig, signature(m, key))


#: separates a switch message's frame_id from its signature
_JOY_SIG = "#hmac-sha256="


def _joy_bytes(frame: str, msg: Joy) -> bytes:
    fields = [
        "pcrc-switch-v1",
        frame,
        stamp_to_ns(msg.header.stamp),
        [int(b) for b in msg.buttons],
        [repr(float(a)) for a in msg.axes],
    ]
    return json.dumps(fields, separators=(",", ":")).encode()


def sign_joy(msg: Joy, key: bytes) -> Joy:
    """Sign an enabling-switch message in place (and return it): ``header.frame_id`` becomes
    ``<frame_id>#hmac-sha256=<hex>`` over frame, stamp, buttons and axes."""
    frame = str(msg.header.frame_id).split(_JOY_SIG, 1)[0]
    mac = hmac.new(key, _joy_bytes(frame, msg), hashlib.sha256).hexdigest()
    msg.header.frame_id = f"{frame}{_JOY_SIG}{mac}"
    return msg


@dataclass
class SwitchVerifier:
    """Checks signed enabling-switch messages: a valid HMAC and a stamp later than the last
    accepted one (a recorded "released" message replayed is refused)."""

    key: bytes = field(repr=False)
    last_stamp_ns: int = -1

    def check(self, msg: Joy) -> None:
        """Raise MessageError (``unsigned``, ``bad_signature``, ``replayed``) unless valid."""
        frame, sep, mac = str(msg.header.frame_id).partition(_JOY_SIG)
        if not sep:
            raise MessageError("unsigned", "switch message without a signature")
        want = hmac.new(self.key, _joy_bytes(frame, msg), hashlib.sha256).hexdigest()
        if not hmac.compare_digest(mac, want):
            raise MessageError("bad_signature", "switch message")
        stamp = stamp_to_ns(msg.header.stamp)
        if stamp <= self.last_stamp_ns:
            raise MessageError("replayed", f"stamp {stamp} <= {self.last_stamp_ns}")
        self.last_stamp_ns = stamp


@dataclass
class AuthorityConsumer:
    """What a robot driver or mux runs on each authority message: accepts only fresh, in-order
    messages from the expected source, and falls back to robot-in-control when none has been
    accepted for ``timeout_ns`` (a killed arbiter leaves the consumer safe).

    A newer ``epoch`` is the source restarted: its sequence and stamps start again. With a
    ``key``, only messages carrying a valid HMAC are considered (``unsigned``,
    ``bad_signature``), and the order is strict. Without one, nothing a forger sends can lock
    the genuine source out: an epoch further than ``epoch_tolerance_ns`` in the future of the
    system clock is rejected (``future_epoch``), and a rival stream that goes on in order for
    ``timeout_ns`` while the accepted one is silent is followed (a single forged message is
    silent after itself). Either way, a message that contradicts the accepted stream (an older
    epoch, a sequence going back, the same sequence with other content) is evidence of a
    second publisher under the same name: the consumer then holds robot-in-control until
    ``timeout_ns`` has passed without such a contradiction. Duplicates and late old messages
    are never followed, so a dead arbiter's last word does not come back."""

    source: str | None = None
    timeout_ns: int = 500_000_000
    accepted: int = 0
    rejected: dict[str, int] = field(default_factory=dict)
    last: AuthorityMsg | None = None
    _last_rx_ns: int | None = None
    key: bytes | None = field(default=None, kw_only=True, repr=False)
    epoch_tolerance_ns: int = field(default=EPOCH_TOLERANCE_NS, kw_only=True)
    wall_ns: Callable[[], int] = field(default=time.time_ns, kw_only=True, repr=False)
    conflicts: int = field(default=0, kw_only=True)
    _conflict_rx_ns: int | None = field(default=None, kw_only=True, repr=False)
    _rival: tuple[int, int, int, int, int] | None = field(default=None, kw_only=True, repr=False)

    def offer(self, arr: DiagnosticArray, now_ns: int) -> AuthorityMsg | None:
        """Check a message that arrived at local steady time ``now_ns``; returns it if
        accepted. ``now_ns`` is the arrival (the middleware's receive time where the node has
        it), not when the callback ran: freshness is counted from arrival."""
        try:
            m = from_diagnostic_array(arr)
        except MessageError as e:
            self._reject(e.reason)
            return None
        return self.offer_msg(m, now_ns)

    def offer_msg(self, m: AuthorityMsg, now_ns: int) -> AuthorityMsg | None:
        """:meth:`offer` of a decoded message (what a decoder reading the fields itself, or a
        model of the consumer, calls)."""
        if self.source is not None and m.source != self.source:
            self._reject("wrong_source")
            return None
        if self.key is not None:
            if not m.sig:
                self._reject("unsigned")
                return None
            if not verify(m, self.key):
                self._reject("bad_signature")
                return None
        if m.epoch > self.wall_ns() + self.epoch_tolerance_ns:
            self._reject("future_epoch")
            return None
        last = self.last
        if last is not None and m.epoch <= last.epoch:
            reason = ""
            if m.epoch < last.epoch:
                reason = "old_epoch"
            elif m.seq == last.seq:
                if _same_decision(m, last):
                    self._reject("repeated")  # a duplicate delivery: harmless
                    return None
                reason = "conflicting"
            elif m.seq < last.seq:
                reason = "out_of_order"
            elif m.stamp_ns < last.stamp_ns:
                reason = "old_stamp"
            if reason and not self._follow_rival(m, now_ns):
                self._reject(reason)
                self.conflicts += 1
                self._conflict_rx_ns = now_ns
                return None
        self.last = m
        self._last_rx_ns = now_ns
        self.accepted += 1
        return m

    def _follow_rival(self, m: AuthorityMsg, now_ns: int) -> bool:
        """Whether ``m``, contradicting the accepted stream, continues a rival stream that has
        gone on in order for a timeout while the accepted one fell silent (no key only): then
        the accepted stream was the odd one out (a forgery), and the rival is followed. A late
        or duplicated old message never qualifies: it does not keep going for a timeout, and a
        rival that falls silent for a timeout starts again (two stray messages a timeout apart
        are not a stream)."""
        r = self._rival
        continues = (
            r is not None
            and m.epoch == r[0]
            and m.seq > r[1]
            and m.stamp_ns >= r[2]
            and now_ns - r[4] <= self.timeout_ns
        )
        first = r[3] if continues and r is not None else now_ns
        self._rival = (m.epoch, m.seq, m.stamp_ns, first, now_ns)
        silent = self._last_rx_ns is None or now_ns - self._last_rx_ns > self.timeout_ns
        if self.key is None and continues and silent and now_ns - first >= self.timeout_ns:
            self._rival = None
            return True
        return False

    def _reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def reset_source(self) -> None:
        """Forget the sequence (a restarted arbiter starts again at 0)."""
        self.last = None

    def state(self, now_ns: int) -> str:
        """Why the consumer obeys what it does now: ``none``, ``timeout``, ``conflict``, or the
        accepted authority (``HUMAN``/``ROBOT``)."""
        if self.last is None or self._last_rx_ns is None:
            return "none"
        if now_ns - self._last_rx_ns > self.timeout_ns:
            return "timeout"
        if self._conflict_rx_ns is not None and now_ns - self._conflict_rx_ns <= self.timeout_ns:
            return "conflict"
        return self.last.authority

    def robot_in_control(self, now_ns: int) -> bool:
        """The authority to obey now: robot unless a fresh accepted message says HUMAN and no
        contradicting message arrived within the timeout."""
        return self.state(now_ns) != "HUMAN"


def _same_decision(a: AuthorityMsg, b: AuthorityMsg) -> bool:
    return (a.stamp_ns, a.authority, a.epoch, a.model, a.reason) == (
        b.stamp_ns,
        b.authority,
        b.epoch,
        b.model,
        b.reason,
    )
