"""Reward and penalty shapes (thesis 4.6, 4.7): constant, logistic, bell and one-shot.

Each shape maps an observation to an amount per update step of t_ref (100 ms). Logistic and
bell shapes can be built from their printed coefficients or from the conditions the thesis
states ("no penalty at o0, maximum at o1"), derived as SPEC.md section 2 says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

__all__ = [
    "LOW_FRACTION",
    "Bell",
    "Constant",
    "Logistic",
    "OneShot",
    "Shape",
]

#: "No penalty" means 5 % of tau; "maximum" means 95 % of tau (SPEC.md section 2).
LOW_FRACTION = 0.05


class Shape(Protocol):
    """A reward or penalty function: amount per t_ref step, at most ``tau``."""

    @property
    def tau(self) -> float: ...

    def __call__(self, o: float) -> float: ...


@dataclass(frozen=True, slots=True)
class Constant:
    """A constant amount ``tau`` per step, independent of the observation."""

    tau: float

    def __call__(self, o: float) -> float:
        return self.tau


@dataclass(frozen=True, slots=True)
class Logistic:
    """``tau / (1 + exp(-s (o - c)))`` (4.6); s < 0 penalises low observations."""

    tau: float
    c: float
    s: float

    @classmethod
    def from_conditions(cls, tau: float, zero_at: float, max_at: float) -> Logistic:
        """Derive c and s from "no penalty at ``zero_at`` (5 %), maximum at ``max_at`` (95 %)"."""
        if zero_at == max_at or not (math.isfinite(zero_at) and math.isfinite(max_at)):
            raise ValueError(
                f"logistic conditions need two distinct finite points, got {zero_at}, {max_at}"
            )
        c = (zero_at + max_at) / 2.0
        s = math.log((1.0 - LOW_FRACTION) / LOW_FRACTION) / (max_at - c)
        return cls(tau=tau, c=c, s=s)

    def __call__(self, o: float) -> float:
        z = -self.s * (o - self.c)
        if z > 700.0:  # exp overflow: the function is 0 to double precision
            return 0.0
        return self.tau / (1.0 + math.exp(z))


@dataclass(frozen=True, slots=True)
class Bell:
    """``tau (1 - exp(-|o - d|^g / h))`` (4.7): zero near ``d``, ``tau`` far from it."""

    tau: float
    d: float
    g: float
    h: float

    @classmethod
    def from_conditions(cls, tau: float, d: float, g: float, width: float) -> Bell:
        """Derive h from "no penalty within +-``width`` of ``d``" (5 % of tau at d +- width)."""
        if width <= 0 or g <= 0:
            raise ValueError(f"bell needs width > 0 and g > 0, got width={width}, g={g}")
        h = width**g / -math.log(1.0 - LOW_FRACTION)
        return cls(tau=tau, d=d, g=g, h=h)

    def __call__(self, o: float) -> float:
        return self.tau * (1.0 - math.exp(-(abs(o - self.d) ** self.g) / self.h))


@dataclass(frozen=True, slots=True)
class OneShot:
    """A reward of ``tau`` paid once, the first step its enabling condition holds.

    The shape itself is stateless; the fluid place remembers whether it has paid.
    """

    tau: float

    def __call__(self, o: float) -> float:
        return self.tau
