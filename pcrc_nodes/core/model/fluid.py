"""One fluid place per task component (thesis 4.1-4.3): the robot's view of the human's
performance in that component, filled by rewards and drained by penalties.

    dphi = sum_j G_Rj R_j(o) - sum_k G_Pk P_k(o)          (4.2)
    phi  = clamp(phi + dphi dt / t_ref, 0, 1)             (4.3)

Each reward or penalty term has an enabling function G, the product of Boolean conditions on
the signals (4.1): a term contributes only while every condition holds.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from pcrc_nodes.core.model.shapes import OneShot, Shape
from pcrc_nodes.core.model.windows import Feature, Window

__all__ = ["Condition", "FluidPlace", "Observation", "Term", "TermKind"]

_OPS: dict[str, Callable[[float, float], bool]] = {
    ">=": operator.ge,
    "<=": operator.le,
    "==": operator.eq,
    "!=": operator.ne,
    ">": operator.gt,
    "<": operator.lt,
}
_CONDITION = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:(>=|<=|==|!=|>|<)\s*(\S+))?\s*$")


@dataclass(frozen=True, slots=True)
class Condition:
    """A Boolean enabling condition ``signal op value`` (a bare signal means ``signal >= 0.5``)."""

    signal: str
    op: str = ">="
    value: float = 0.5

    @classmethod
    def parse(cls, text: str) -> Condition:
        """Parse ``"bm"`` or ``"handle_force > 1.0"``; raises ValueError naming the text."""
        m = _CONDITION.match(text)
        if m is None:
            raise ValueError(f"condition {text!r} is not 'signal' or 'signal OP number'")
        name, op, raw = m.groups()
        if op is None:
            return cls(signal=name)
        try:
            value = float(raw)
        except ValueError:
            raise ValueError(f"condition {text!r}: {raw!r} is not a number") from None
        return cls(signal=name, op=op, value=value)

    def holds(self, signals: Mapping[str, float]) -> bool:
        """True when the condition holds for the current signal values."""
        return _OPS[self.op](signals[self.signal], self.value)

    def __str__(self) -> str:
        return f"{self.signal} {self.op} {self.value:g}"


class TermKind(StrEnum):
    """Whether a term fills (reward) or drains (penalty) the fluid place."""

    REWARD = "reward"
    PENALTY = "penalty"


@dataclass(frozen=True, slots=True)
class Observation:
    """Which signal a term looks at: optionally its magnitude, optionally a windowed feature."""

    signal: str | None = None
    absolute: bool = False
    feature: Feature | None = None
    horizon: float = 2.0

    def raw(self, signals: Mapping[str, float]) -> float:
        """The instantaneous value (before any windowed feature)."""
        if self.signal is None:
            return 0.0
        v = signals[self.signal]
        return abs(v) if self.absolute else v

    @property
    def key(self) -> tuple[str | None, bool, float]:
        """Observations with the same key share one window."""
        return (self.signal, self.absolute, self.horizon)


@dataclass(frozen=True, slots=True)
class Term:
    """One reward or penalty of a component, with its shape, observation and enabling function."""

    kind: TermKind
    shape: Shape
    observation: Observation = field(default_factory=Observation)
    enable: tuple[Condition, ...] = ()
    name: str = ""

    def enabled(self, signals: Mapping[str, float]) -> bool:
        """G (4.1): the product of the term's Boolean conditions."""
        return all(c.holds(signals) for c in self.enable)


class FluidPlace:
    """The performance level phi of one task component, stepped on the tick clock."""

    def __init__(
        self,
        name: str,
        terms: Sequence[Term],
        initial: float = 1.0,
        t_ref: float = 0.1,
    ) -> None:
        if not 0.0 <= initial <= 1.0:
            raise ValueError(f"component {name!r}: initial level {initial} is outside [0, 1]")
        if not t_ref > 0:
            raise ValueError(f"component {name!r}: t_ref must be > 0, got {t_ref}")
        self.name = name
        self.terms = tuple(terms)
        self.initial = initial
        self.t_ref = t_ref
        self.signals = frozenset(
            s
            for t in self.terms
            for s in (t.observation.signal, *(c.signal for c in t.enable))
            if s is not None
        )
        self._windows: dict[tuple[str | None, bool, float], Window] = {
            t.observation.key: Window(t.observation.horizon, t_ref)
            for t in self.terms
            if t.observation.feature is not None
        }
        # what step() reads per term and window, looked up once (terms are frozen); the
        # signals in the order a set of them iterates (the first non-finite one is named)
        self._signal_order = tuple(self.signals)
        self._window_keys = tuple(self._windows)
        self._plan = tuple(
            (
                t.name or f"term{i}",
                t.observation.signal,
                t.observation.absolute,
                t.observation.feature,
                t.observation.key,
                tuple((_OPS[c.op], c.signal, c.value) for c in t.enable),
                1.0 if t.kind is TermKind.REWARD else -1.0,
                isinstance(t.shape, OneShot),
                t.shape,
            )
            for i, t in enumerate(self.terms)
        )
        self.reset()

    def reset(self) -> None:
        """Back to the initial level, with empty windows and unpaid one-shot rewards."""
        self.phi = self.initial
        self.t_last: float | None = None
        self.last_flow = 0.0
        self.last_enabled = False
        self.last_observations: dict[str, float] = {}
        self._paid = [False] * len(self.terms)
        for key, w in self._windows.items():
            self._windows[key] = Window(w.horizon, self.t_ref)

    def step(self, t: float, signals: Mapping[str, float]) -> float:
        """Advance to time ``t`` (s) with the signal values held at ``t``; returns phi.

        At the first step phi is the initial level and nothing flows; every later step applies
        one update scaled by dt / t_ref. Raises KeyError for a missing signal, ValueError for a
        stamp that does not increase or a non-finite signal.
        """
        if not all(map(math.isfinite, map(signals.__getitem__, self._signal_order))):
            for s in self._signal_order:  # (which one, as the check one by one names it)
                if not math.isfinite(signals[s]):
                    raise ValueError(f"component {self.name!r}: signal {s!r} is {signals[s]}")
        if self.t_last is not None and t <= self.t_last:
            raise ValueError(f"component {self.name!r}: tick {t} does not follow {self.t_last}")
        windows = self._windows
        for key in self._window_keys:  # Observation.raw inlined: (signal, absolute, horizon)
            signal = key[0]
            if signal is None:
                windows[key].push(t, 0.0)
            else:
                v = signals[signal]
                windows[key].push(t, abs(v) if key[1] else v)
        rate = 0.0  # continuous terms, per t_ref step
        once = 0.0  # one-shot rewards paid this step, not scaled by dt
        any_enabled = False
        observations: dict[str, float] = {}
        # Observation.raw, Term.enabled and Condition.holds inlined over the plan built in
        # __init__ (the same calls in the same order: per tick this is the tracker's main cost)
        for i, plan in enumerate(self._plan):
            label, signal, absolute, feature, window, conditions, sign, one_shot, shape = plan
            if feature is not None:
                o = windows[window].feature(feature)
            elif signal is None:
                o = 0.0
            else:
                o = signals[signal]
                if absolute:
                    o = abs(o)
            observations[label] = o
            enabled = True
            for op, name, value in conditions:
                if not op(signals[name], value):
                    enabled = False
                    break
            if not enabled:
                continue
            any_enabled = True
            if one_shot:
                if not self._paid[i]:
                    self._paid[i] = True
                    once += sign * shape.tau
                continue
            rate += sign * shape(o)
        if self.t_last is None:
            flow = 0.0  # t = 0: phi = phi_0; a one-shot condition already true counts as paid
        else:
            scale = (t - self.t_last) / self.t_ref
            if abs(scale - round(scale)) < 1e-9:  # ticks on a grid: 0.0999999... is one step
                scale = float(round(scale))
            flow = rate * scale + once
            self.phi = min(1.0, max(0.0, self.phi + flow))
        self.t_last = t
        self.last_flow = flow
        self.last_enabled = any_enabled
        self.last_observations = observations
        return self.phi
