"""The blending and scaling mux: shared control of velocity commands, and when to stop.

ROS-free, like :mod:`pcrc_nodes.core.act.mux`: the node says what arrived and when (local
steady-clock ns) and gives, at every call, the *verdict* on the robot share alpha (``None``: no
valid share or authority in force; see :func:`effective_alpha`), never a single message.

**blend** (:class:`BlendMux`) publishes ``(1 - alpha) u_H + alpha u_R`` component-wise, with
u_H and u_R the newest commands of the HUMAN and ROBOT sources (the first listed fresh source
of each role, as in switch mode). The rules:

* an output goes out when a command arrives and every weighted source (weight > 0) then has a
  fresh command (arrived within ``command_timeout``) not used by an earlier output: each
  command is used at most once, nothing is repeated, and the output keeps the pace of the
  slower weighted source (both at the UR controller's 125 Hz: 125 Hz) with one hop of latency,
  as switch mode forwards on arrival;
* the output timer publishes a stop every output period whenever no valid alpha is in force
  (loss of the share or of the authority gives a stop within their timeout plus one output
  period) or a weighted source is stale: at 0 < alpha < 1 a stale source gives a stop (its
  term is never extrapolated); at alpha = 0 or 1 only the weighted source matters, and the
  output is its command exactly, on its arrival;
* a jump of alpha by more than ``jump`` (0 <-> 1 under a switching arbiter), and the first valid
  alpha, is a switch: a stop at once, then the hold of switch mode (``switch_hold``) during which
  only stops go out, and only commands that arrive after it are used. So at alpha in {0, 1}
  blend mode's output is switch mode's, message for message.

**scale** (:func:`scale_to`) is switch mode with the human's forwarded command scaled down
(direction kept) to ``|u| <= v_max * g``; the robot's to ``|u| <= v_max``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

from pcrc_nodes.core.act.mux import MuxSource, MuxTiming, fresh_source
from pcrc_nodes.core.model.control import Authority

__all__ = [
    "BlendMux",
    "BlendOutput",
    "BlendStatus",
    "OutputKind",
    "blend",
    "effective_alpha",
    "scale_to",
]

#: consumer states that mean "nothing valid in force": stop
_NOTHING = frozenset({"none", "timeout"})


def effective_alpha(share_state: str, alpha: float, authority_state: str) -> float | None:
    """The alpha a blending mux obeys, from its two consumers' verdicts: ``None`` (stop) when
    either has nothing fresh (``none``, ``timeout``), 1 (the robot alone) when either has seen a
    contradiction (``conflict``), else the share's alpha."""
    if share_state in _NOTHING or authority_state in _NOTHING:
        return None
    if share_state == "conflict" or authority_state == "conflict":
        return 1.0
    return alpha


def blend(u_h: Sequence[float], u_r: Sequence[float], alpha: float) -> tuple[float, ...]:
    """``(1 - alpha) u_h + alpha u_r`` component-wise, each component clamped between the two
    sources' (rounding never leaves their interval); alpha 0 or 1 gives a source exactly."""
    if alpha == 0.0:
        return tuple(u_h)
    if alpha == 1.0:
        return tuple(u_r)
    out = []
    for h, r in zip(u_h, u_r, strict=True):
        v = h + alpha * (r - h)
        out.append(min(max(v, min(h, r)), max(h, r)))
    return tuple(out)


def scale_to(u: Sequence[float], limit: float) -> tuple[float, ...]:
    """``u`` scaled down uniformly (direction kept) so its Euclidean norm is at most ``limit``."""
    norm = math.sqrt(math.fsum(x * x for x in u))
    if norm <= limit:
        return tuple(u)
    k = limit / norm
    return tuple(x * k for x in u)


class OutputKind(StrEnum):
    """What one output tick publishes."""

    STOP = "stop"
    BLEND = "blend"
    NONE = "none"  # nothing to publish


class BlendOutput(NamedTuple):
    """One tick's output: its kind and, for BLEND, the values."""

    kind: OutputKind
    values: tuple[float, ...] = ()
    alpha: float | None = None


@dataclass(slots=True)
class BlendStatus:
    """Counters for ``/diagnostics``."""

    outputs: int = 0
    stops: int = 0
    switches: int = 0
    used: list[int] = field(default_factory=list)  # commands used in an output, per source
    stopped_by: dict[str, int] = field(default_factory=dict)


class BlendMux:
    """The blend rules' state machine; every method takes the local steady time of its event."""

    def __init__(
        self, sources: Sequence[MuxSource], timing: MuxTiming, *, jump: float = 0.5
    ) -> None:
        if not sources:
            raise ValueError("a mux needs at least one source")
        names = [s.name for s in sources]
        if len(set(names)) != len(names):
            raise ValueError(f"source names must be unique, got {names}")
        if not 0.0 < jump < 1.0:
            raise ValueError(f"jump = {jump}, expected 0 < jump < 1")
        self.sources = tuple(sources)
        self.timing = timing
        self.jump = jump
        self._alpha: float | None = None  # the alpha last applied
        self._hold_until = 0
        self._stop_due = False
        self._rx: list[int | None] = [None] * len(sources)
        self._cmd: list[tuple[float, ...]] = [()] * len(sources)
        self._used: list[bool] = [True] * len(sources)
        self.status = BlendStatus(used=[0] * len(sources))

    # -- inputs ------------------------------------------------------------------------------

    def command(
        self,
        index: int,
        values: Sequence[float],
        alpha: float | None,
        now_ns: int,
        rx_ns: int | None = None,
    ) -> BlendOutput:
        """A valid command from source ``index``, received at ``rx_ns`` (default ``now_ns``;
        its freshness counts from the arrival, as switch mode's) and read at ``now_ns`` with
        verdict ``alpha`` in force: the blend to publish now, or NONE. Afterwards
        :meth:`take_stop` says whether the verdict changed into a switch meanwhile (publish a
        stop now)."""
        self._apply(alpha, now_ns)
        rx = now_ns if rx_ns is None else min(rx_ns, now_ns)
        prev = self._rx[index]
        self._rx[index] = rx if prev is None else max(prev, rx)
        self._cmd[index] = tuple(values)
        self._used[index] = False
        a = self._alpha
        if a is None or now_ns < self._hold_until:
            return BlendOutput(OutputKind.NONE, alpha=a)
        picked = self._picked(a, now_ns)
        if picked is None or index not in picked.values():
            return BlendOutput(OutputKind.NONE, alpha=a)
        if not all(not self._used[i] for i in picked.values()):
            return BlendOutput(OutputKind.NONE, alpha=a)  # waiting for the other's new one
        h, r = picked.get(Authority.HUMAN), picked.get(Authority.ROBOT)
        if h is not None and r is not None:
            if len(self._cmd[h]) != len(self._cmd[r]):
                self.status.stopped_by["size mismatch"] = (
                    self.status.stopped_by.get("size mismatch", 0) + 1
                )
                return BlendOutput(OutputKind.NONE, alpha=a)
            out = blend(self._cmd[h], self._cmd[r], a)
        else:
            out = self._cmd[index]
        for i in picked.values():
            self._used[i] = True
            self.status.used[i] += 1
        self.status.outputs += 1
        return BlendOutput(OutputKind.BLEND, out, a)

    def share(self, alpha: float | None, now_ns: int) -> bool:
        """The verdict changed (a share or authority message was judged): True, publish a stop
        now (a switch: the first valid alpha, a jump, or the loss of alpha)."""
        self._apply(alpha, now_ns)
        return self.take_stop()

    def tick(self, alpha: float | None, now_ns: int) -> BlendOutput:
        """The output timer fired with the verdict ``alpha`` in force: a stop, or NONE (the
        blends go out on arrival)."""
        self._apply(alpha, now_ns)
        if self.take_stop():
            return BlendOutput(OutputKind.STOP, alpha=self._alpha)
        a = self._alpha
        if a is None:
            return self._stop("no valid alpha")
        if now_ns < self._hold_until:
            return self._stop("switch hold")
        if self._picked(a, now_ns) is None:
            return self._stop("stale source")
        return BlendOutput(OutputKind.NONE, alpha=a)

    def take_stop(self) -> bool:
        """True once after a switch (the first valid alpha, a jump, the loss of alpha):
        publish a stop now (counted)."""
        if not self._stop_due:
            return False
        self._stop_due = False
        self.status.stops += 1
        self.status.stopped_by["switch"] = self.status.stopped_by.get("switch", 0) + 1
        return True

    # -- state -------------------------------------------------------------------------------

    @property
    def alpha(self) -> float | None:
        """The alpha last applied (None: none valid)."""
        return self._alpha

    def has_new(self, index: int) -> bool:
        """Whether source ``index``'s newest command has not been used by an output yet."""
        return self._rx[index] is not None and not self._used[index]

    def active(self, role: Authority, now_ns: int) -> int | None:
        """The first listed fresh source of ``role`` (used since the hold), or None."""
        return fresh_source(self.sources, self._rx, role, self._hold_until, self.timing, now_ns)

    def reason(self, now_ns: int) -> str:
        """Why the output is what it is (for ``/diagnostics``)."""
        a = self._alpha
        if a is None:
            return "stop: no valid alpha"
        if now_ns < self._hold_until:
            return "stop: switch hold"
        return f"blending at alpha {a:.3f}"

    # -- rules -------------------------------------------------------------------------------

    def _apply(self, alpha: float | None, now_ns: int) -> None:
        if alpha is not None and not (math.isfinite(alpha) and 0.0 <= alpha <= 1.0):
            alpha = None  # never trusted: a bad verdict is no verdict
        prev = self._alpha
        if alpha is None:
            if prev is not None:
                self._switch(now_ns)
        elif prev is None or abs(alpha - prev) > self.jump:
            self._switch(now_ns)
        self._alpha = alpha

    def _switch(self, now_ns: int) -> None:
        self._hold_until = now_ns + self.timing.switch_hold_ns
        self._stop_due = True
        self.status.switches += 1

    def _picked(self, a: float, now_ns: int) -> dict[Authority, int] | None:
        """The active source of each weighted role, or None when one has no fresh source."""
        picked: dict[Authority, int] = {}
        for role, w in ((Authority.HUMAN, 1.0 - a), (Authority.ROBOT, a)):
            if w > 0.0:
                i = self.active(role, now_ns)
                if i is None:
                    return None
                picked[role] = i
        return picked

    def _stop(self, why: str) -> BlendOutput:
        self.status.stops += 1
        self.status.stopped_by[why] = self.status.stopped_by.get(why, 0) + 1
        return BlendOutput(OutputKind.STOP, alpha=self._alpha)
