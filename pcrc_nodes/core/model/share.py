"""The robot share alpha and the confidence speed scale g: shared control beyond the switch.

An extension beyond the thesis (its future work, 6.3.4 sliding autonomy and chapter 4's
"reducing the speed of the interaction"), computed from the same control state as the authority:

* **alpha** in [0, 1], the robot's weight in a blended command ``(1 - alpha) u_H + alpha u_R``::

      alpha_model = clip(-Omega / band, 0, 1)          band > 0 (Omega units)
      alpha_model = 1 if the model gives the robot control else 0      band = 0

  Omega >= 0 gives alpha = 0 (the human alone, as 5.1 gives the human control) and Omega <= -band
  gives alpha = 1; in between the share grows linearly as Omega falls. As band -> 0 the ramp
  tends, pointwise, to the step ``alpha = [Omega < 0]``: exactly the thesis's switch (5.1),
  the tie at Omega = 0 included (the human has control). At band = 0 alpha is the model's own
  decision (the minimum dwell included), so alpha is the published authority bit.
* **rate limit**: between two ticks alpha moves by at most ``max_rate`` times the model time
  between them (infinite: no limit). A restriction by the safety gate is exempt: a stale input,
  a released or squeezed switch or a latch sets alpha = 1 at once (the robot, as the authority
  says ROBOT then), as the arbiter restricts authority at once; from there alpha ramps down
  again at the rate once the gate opens.
* **g**, the speed scale of the human's commands, from the mean confidence Cbar (5.3)::

      g(Cbar) = g_min + (1 - g_min) * clip((Cbar - c_low) / (c_high - c_low), 0, 1)

  full speed from c_high up, g_min at c_low and below, linear in between; the gate's doubt gives
  g_min. g_min = 1 (the default) is no scaling: today's behaviour. A damping gain 1 / g is what
  an admittance driver multiplies its damping by, so the operator feels more resistance as the
  robot's confidence falls.

The defaults (band 0, no rate limit, g_min 1) give alpha equal to the authority bit and g = 1,
so nothing changes for a cell that does not ask for shared control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from pcrc_nodes.core.model.control import Authority, ControlState

__all__ = ["RobotShare", "ShareParams", "ShareValue", "alpha_of", "speed_scale"]


@dataclass(frozen=True, slots=True)
class ShareParams:
    """Parameters of alpha and g (see the module docstring)."""

    band: float = 0.0  # Omega units over which alpha ramps from 0 to 1; 0: the switch
    max_rate: float = math.inf  # 1/s of model time: the largest |d alpha / dt|
    c_low: float = 0.3  # Cbar at and below which g = g_min
    c_high: float = 0.7  # Cbar from which g = 1
    g_min: float = 1.0  # the slowest speed scale; 1: no scaling

    def __post_init__(self) -> None:
        if not (math.isfinite(self.band) and self.band >= 0.0):
            raise ValueError(f"band = {self.band}, expected a finite value >= 0")
        if not (self.max_rate > 0.0):  # inf allowed, NaN refused
            raise ValueError(f"max_rate = {self.max_rate}, expected > 0 (inf: no limit)")
        if not (0.0 < self.g_min <= 1.0):
            raise ValueError(f"g_min = {self.g_min}, expected 0 < g_min <= 1")
        if not (0.0 <= self.c_low < self.c_high <= 1.0):
            raise ValueError(
                f"c_low = {self.c_low}, c_high = {self.c_high}: expected 0 <= c_low < c_high <= 1"
            )

    @property
    def is_switch(self) -> bool:
        """True when alpha is the authority bit (band 0, no rate limit)."""
        return self.band == 0.0 and math.isinf(self.max_rate)


class ShareValue(NamedTuple):
    """What the arbiter publishes beside the authority."""

    alpha: float  # the robot's share, [0, 1]
    scale: float  # g, the speed scale of the human's commands, [g_min, 1]

    @property
    def damping_gain(self) -> float:
        """1 / g: the factor an admittance driver multiplies its damping by."""
        return 1.0 / self.scale


def alpha_of(state: ControlState, p: ShareParams) -> float:
    """The model's robot share for control state ``state`` (before rate limit and gate)."""
    if p.band == 0.0:
        return 1.0 if state.authority is Authority.ROBOT else 0.0
    return min(max(-state.Omega / p.band, 0.0), 1.0)


def speed_scale(c_bar: float, p: ShareParams) -> float:
    """g(Cbar) in [g_min, 1]."""
    if p.g_min == 1.0:
        return 1.0
    f = min(max((c_bar - p.c_low) / (p.c_high - p.c_low), 0.0), 1.0)
    return p.g_min + (1.0 - p.g_min) * f


class RobotShare:
    """alpha and g after each authority decision: the model's map, rate-limited in model time,
    overridden by the safety gate. Starts at alpha = 1, g = g_min (a start is a fail-safe)."""

    def __init__(self, params: ShareParams) -> None:
        self.params = params
        self.alpha = 1.0
        self.scale = params.g_min
        self._t: float | None = None  # model time of the last rate-limited step

    def update(self, state: ControlState | None, gate_open: bool) -> ShareValue:
        """The share to publish with a decision: ``state`` is the newest control state (None
        before the first), ``gate_open`` whether the safety gate lets the model decide now
        (False: stale input, switch released or squeezed, latched). Without a new state since
        the last call (a watchdog re-publish) alpha only moves by the gate."""
        p = self.params
        if not gate_open or state is None:
            self.alpha, self.scale = 1.0, p.g_min
            if state is not None:
                self._t = state.t
            return ShareValue(self.alpha, self.scale)
        target = alpha_of(state, p)
        if math.isinf(p.max_rate):
            self.alpha = target
        elif self._t is None or state.t > self._t:
            step = p.max_rate * (state.t - self._t) if self._t is not None else 0.0
            self.alpha = min(max(target, self.alpha - step), self.alpha + step)
        self._t = state.t if self._t is None else max(self._t, state.t)
        self.scale = speed_scale(state.C_bar, p)
        return ShareValue(self.alpha, self.scale)
