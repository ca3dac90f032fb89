"""The control value Omega and the role-change rule (thesis ch. 5.1, 5.2-5.17).

omega1 = 2 w1max / (1 + exp(alpha Cddotbar)) - w1max      (5.17)
omega2 = 2 w2max / (1 + exp(beta  Cdotbar )) - w2max      (5.11)
omega3 = kA (exp(kB Cbar) - 1) - w3max                    (5.4)
Omega  = omega1 + omega2 + omega3;  Omega >= 0 -> HUMAN   (5.1, 5.2)

An optional minimum dwell (``role_change.min_dwell``, an extension beyond the thesis) lets the
model's decision change only once at least ``min_dwell`` seconds of model time have passed since
its last change; until then the previous decision holds. 0 (the default) is the printed model.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "Authority",
    "ControlParams",
    "ControlState",
    "ControlValue",
    "MinimumDwell",
    "gain_for",
    "solve_k",
]

#: "reaches 95 % of its maximum": the fraction used to derive alpha and beta.
_REACH = 0.95

#: Model-time slack (s) of the dwell comparison, so tick grids like 0.1 k compare exactly.
_DWELL_EPS = 1e-9


class Authority(StrEnum):
    """Who holds control of the interaction."""

    HUMAN = "HUMAN"
    ROBOT = "ROBOT"


def solve_k(c_thresh: float, w3max: float) -> tuple[float, float]:
    """kA, kB of omega3 from omega3(Cthresh) = 0 and omega3(1) = w3max.

    Equivalent to kA (e^kB - 1) = 2 w3max and kA (e^(kB Cthresh) - 1) = w3max. There is no
    solution for Cthresh in {0, 0.5, 1} or outside (0, 1); those raise ValueError.
    """
    if not (0.0 < c_thresh < 1.0) or abs(c_thresh - 0.5) < 1e-6:
        raise ValueError(
            f"c_thresh = {c_thresh}: omega3 has no solution; expected 0 < c_thresh < 1, not 0.5"
        )
    if not w3max > 0:
        raise ValueError(f"w3max = {w3max}, expected > 0")

    def g(x: float) -> float:
        return math.expm1(x) - 2.0 * math.expm1(x * c_thresh)

    # The non-zero root is positive for Cthresh > 0.5 and negative below.
    sign = 1.0 if c_thresh > 0.5 else -1.0
    lo, hi = sign * 1e-9, sign * 1.0
    while g(hi) < 0.0:  # g < 0 near 0 on the root's side, > 0 beyond the root
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    kB = 0.5 * (lo + hi)
    kA = 2.0 * w3max / math.expm1(kB)
    return kA, kB


def gain_for(range_max: float, at_fraction: float) -> float:
    """The (negative) gain at which a sigmoid term reaches 95 % of its maximum at
    ``at_fraction`` of the statistic's range (how the thesis derives beta = -7.33)."""
    if not (0.0 < at_fraction <= 1.0):
        raise ValueError(f"fraction of range {at_fraction} is outside (0, 1]")
    x = at_fraction * range_max
    # 2 / (1 + e^(g x)) - 1 = 0.95  =>  e^(g x) = (1 - 0.95) / (1 + 0.95)
    return math.log((1.0 - _REACH) / (1.0 + _REACH)) / x


@dataclass(frozen=True, slots=True)
class ControlParams:
    """Role-change parameters (5.23): maxima, threshold, gains, step and horizon."""

    c_thresh: float = 0.7
    w1max: float = 100.0
    w2max: float = 100.0
    w3max: float = 100.0
    alpha: float = -0.366
    beta: float = -7.33
    t_step: float = 0.1
    horizon: float = 2.0
    min_dwell: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_dwell) and self.min_dwell >= 0):
            raise ValueError(f"min_dwell = {self.min_dwell}, expected a finite value >= 0")
        for name in ("w1max", "w2max", "w3max", "t_step", "horizon"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}, expected a finite value > 0")
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v < 0):
                raise ValueError(f"{name} = {v}, expected a finite value < 0")
        if self.n_c < 3:
            raise ValueError(f"horizon / t_step = {self.n_c} samples, expected at least 3")
        solve_k(self.c_thresh, self.w3max)

    @property
    def n_c(self) -> int:
        """Samples in the horizon, n_C = t_H / t_step (20 in the thesis)."""
        return round(self.horizon / self.t_step)

    @property
    def k(self) -> tuple[float, float]:
        """(kA, kB) solved from c_thresh."""
        return solve_k(self.c_thresh, self.w3max)

    @property
    def cdot_range(self) -> float:
        """|Cdotbar| <= 1 / (t_step (n_C - 1))."""
        return 1.0 / (self.t_step * (self.n_c - 1))

    @property
    def cddot_range(self) -> float:
        """|Cddotbar| <= 2 / (t_step^2 (n_C - 2))."""
        return 2.0 / (self.t_step**2 * (self.n_c - 2))


@dataclass(frozen=True, slots=True)
class ControlState:
    """Everything the arbiter knows after one confidence sample."""

    t: float
    C: float
    C_bar: float
    C_dot_bar: float
    C_ddot_bar: float
    omega1: float
    omega2: float
    omega3: float
    Omega: float
    #: the previous decision, kept by the minimum dwell against Omega's sign; None: not held
    held: Authority | None = None

    @property
    def omega_authority(self) -> Authority:
        """Omega >= 0: the human has control; Omega < 0: the robot (5.1), before any dwell."""
        return Authority.HUMAN if self.Omega >= 0.0 else Authority.ROBOT

    @property
    def authority(self) -> Authority:
        """The model's decision: Omega's sign (5.1), unless the minimum dwell holds the last one."""
        return self.held if self.held is not None else self.omega_authority


class MinimumDwell:
    """The minimum dwell between changes of the model's decision (model time, seconds).

    The first decision is free; after that the decision may change only once at least
    ``min_dwell`` has passed since its last change, otherwise the previous one holds. A change
    held back is taken at the first sample after the dwell at which it is still wanted. With
    ``min_dwell`` = 0 nothing is ever held.
    """

    def __init__(self, min_dwell: float) -> None:
        if not (math.isfinite(min_dwell) and min_dwell >= 0):
            raise ValueError(f"min_dwell = {min_dwell}, expected a finite value >= 0")
        self.min_dwell = min_dwell
        self.decision: Authority | None = None
        self.changed_at: float | None = None

    def reset(self) -> None:
        """Forget the last decision (start-up)."""
        self.decision = None
        self.changed_at = None

    def hold(self, t: float, wanted: Authority) -> Authority | None:
        """Feed the undwelled decision at ``t``; the decision the dwell holds against it, or None."""
        prev = self.decision
        if prev is None or wanted is prev:
            self.decision = wanted
            return None
        since = self.changed_at
        if since is not None and t - since < self.min_dwell - _DWELL_EPS:
            return prev
        self.decision = wanted
        self.changed_at = t
        return None

    def decide(self, t: float, wanted: Authority) -> Authority:
        """Feed the undwelled decision at ``t``; the decision after the dwell."""
        held = self.hold(t, wanted)
        return wanted if held is None else held


def _sigmoid_term(wmax: float, gain: float, x: float) -> float:
    z = gain * x
    if z > 700.0:
        return -wmax
    return 2.0 * wmax / (1.0 + math.exp(z)) - wmax


class ControlValue:
    """Omega over the last n_C confidence samples, the current one included, and the model's
    decision under the minimum dwell."""

    def __init__(self, params: ControlParams) -> None:
        self.params = params
        self.kA, self.kB = params.k
        self._t: deque[float] = deque(maxlen=params.n_c)
        self._c: deque[float] = deque(maxlen=params.n_c)
        # the horizon's first and second differences, each computed once when its newest
        # sample arrives (the same values a recomputation over the horizon gives)
        self._cdot: deque[float] = deque(maxlen=max(params.n_c - 1, 0))
        self._cddot: deque[float] = deque(maxlen=max(params.n_c - 2, 0))
        self.dwell = MinimumDwell(params.min_dwell)

    def reset(self) -> None:
        """Forget the horizon and the last decision (start-up)."""
        self._t.clear()
        self._c.clear()
        self._cdot.clear()
        self._cddot.clear()
        self.dwell.reset()

    def update(self, t: float, C: float) -> ControlState:
        """Add confidence ``C`` sampled at ``t`` (s) and return the new control state."""
        if not (math.isfinite(C) and 0.0 <= C <= 1.0):
            raise ValueError(f"confidence {C} at t = {t} is outside [0, 1]")
        if self._t and t <= self._t[-1]:
            raise ValueError(f"confidence stamp {t} does not follow {self._t[-1]}")
        if self._t:
            dt = t - self._t[-1]
            d = (C - self._c[-1]) / dt
            if self._cdot and self._cddot.maxlen:
                self._cddot.append((d - self._cdot[-1]) / dt)
            if self._cdot.maxlen:
                self._cdot.append(d)
        self._t.append(t)
        self._c.append(C)
        c_bar = math.fsum(self._c) / len(self._c)
        cdot, cddot = self._cdot, self._cddot
        c_dot_bar = math.fsum(cdot) / len(cdot) if cdot else 0.0
        c_ddot_bar = math.fsum(cddot) / len(cddot) if cddot else 0.0
        p = self.params
        omega1 = _sigmoid_term(p.w1max, p.alpha, c_ddot_bar)
        omega2 = _sigmoid_term(p.w2max, p.beta, c_dot_bar)
        omega3 = self.kA * math.expm1(self.kB * c_bar) - p.w3max
        Omega = omega1 + omega2 + omega3
        held = self.dwell.hold(t, Authority.HUMAN if Omega >= 0.0 else Authority.ROBOT)
        return ControlState(
            t=t,
            C=C,
            C_bar=c_bar,
            C_dot_bar=c_dot_bar,
            C_ddot_bar=c_ddot_bar,
            omega1=omega1,
            omega2=omega2,
            omega3=omega3,
            Omega=Omega,
            held=held,
        )
