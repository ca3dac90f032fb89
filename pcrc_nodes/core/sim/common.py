"""Shared pieces of the simulators: tracks, scenarios, operator dynamics and noise."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FloatArray",
    "Scenario",
    "Track",
    "ou_noise",
    "rate_times",
    "sample",
    "second_order_follow",
    "smooth_noise",
    "smooth_step",
    "tick_times",
]

FloatArray = NDArray[np.float64]

#: Tick period (s) of the model (SPEC §5: t_step = 0.1 s).
T_STEP = 0.1


@dataclass(frozen=True, slots=True, eq=False)
class Track:
    """One driver-level stream: sample stamps (s, increasing) and named value arrays whose
    first axis runs over the samples."""

    times: FloatArray
    values: Mapping[str, NDArray[np.generic]]

    def __post_init__(self) -> None:
        n = len(self.times)
        if self.times.ndim != 1 or (n > 1 and not np.all(np.diff(self.times) > 0)):
            raise ValueError("track stamps must be a 1-D increasing array")
        for name, v in self.values.items():
            if len(v) != n:
                raise ValueError(f"track field {name!r} has {len(v)} samples, stamps {n}")

    def __len__(self) -> int:
        return len(self.times)

    @property
    def rate(self) -> float:
        """Mean sample rate (Hz)."""
        n = len(self.times)
        return (n - 1) / float(self.times[-1] - self.times[0]) if n > 1 else 0.0

    def held(self, t: ArrayLike) -> NDArray[np.intp]:
        """Index of the latest sample at or before each time in ``t`` (0 before the first)."""
        idx = np.searchsorted(self.times, np.asarray(t, dtype=float) + 1e-9, side="right") - 1
        return np.asarray(np.clip(idx, 0, len(self.times) - 1), dtype=np.intp)


@dataclass(frozen=True, slots=True, eq=False)
class Scenario:
    """A simulated run of one cell: its streams plus what the scenario was about."""

    cell: str
    name: str
    seed: int
    duration: float
    tracks: Mapping[str, Track]
    metadata: Mapping[str, object] = field(default_factory=dict)


def rate_times(duration: float, rate: float) -> FloatArray:
    """Stamps ``k / rate`` from 0 to ``duration`` inclusive."""
    n = math.floor(duration * rate + 1e-9) + 1
    return np.arange(n, dtype=float) / rate


def tick_times(duration: float, t_step: float = T_STEP) -> FloatArray:
    """The model's tick grid from 0 to ``duration``."""
    return rate_times(duration, 1.0 / t_step)


def sample(times: FloatArray, base_t: FloatArray, base: NDArray[np.float64]) -> FloatArray:
    """Linear interpolation of a base-rate signal (N or N x k) at ``times``."""
    if base.ndim == 1:
        return np.interp(times, base_t, base)
    return np.column_stack([np.interp(times, base_t, base[:, j]) for j in range(base.shape[1])])


def smooth_step(t: FloatArray, t0: float, duration: float) -> FloatArray:
    """0 before ``t0``, 1 after ``t0 + duration``, a smooth (cosine) ramp in between."""
    x = np.clip((t - t0) / max(duration, 1e-9), 0.0, 1.0)
    return np.asarray(0.5 - 0.5 * np.cos(math.pi * x))


def ou_noise(
    rng: np.random.Generator, n: int, dt: float, sd: float, tau: float, dim: int = 1
) -> FloatArray:
    """Ornstein-Uhlenbeck noise (stationary sd ``sd``, correlation time ``tau``), n x dim."""
    a = math.exp(-dt / tau)
    b = sd * math.sqrt(1.0 - a * a)
    out = np.empty((n, dim))
    x = rng.normal(0.0, sd, dim)
    eps = rng.normal(0.0, 1.0, (n, dim))
    for i in range(n):
        out[i] = x
        x = a * x + b * eps[i]
    return out


def smooth_noise(
    rng: np.random.Generator, n: int, dt: float, sd: float, tau: float, dim: int = 1
) -> FloatArray:
    """Differentiable coloured noise: OU noise low-passed once more (time constant ``tau``)
    and rescaled to sd ``sd``. Unlike raw OU noise it has a finite rate of change, so a
    pose driven by it does not jitter at the sample rate."""
    raw = ou_noise(rng, n, dt, 1.0, tau, dim)
    out = np.empty_like(raw)
    k = dt / tau
    acc = raw[0].copy()
    for i in range(n):
        acc += k * (raw[i] - acc)
        out[i] = acc
    # the stationary sd of a first-order low-pass of unit OU noise (same tau) is 1/sqrt(2)
    return np.asarray(out * (sd * math.sqrt(2.0)))


def second_order_follow(
    reference: Callable[[float], FloatArray],
    t: FloatArray,
    x0: ArrayLike,
    *,
    delay: float,
    wn: float,
    zeta: float,
    disturbance: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """An operator's hand following a reference: a delayed, damped second-order tracker.

    The hand accelerates by ``wn^2 (ref(t - delay) - x) - 2 zeta wn v`` plus an optional
    per-sample acceleration ``disturbance`` (tremor, pushes); the delay is the operator's
    reaction time, so the hand lags, overshoots at corners and corrects. Returns positions
    and velocities at ``t`` (uniform steps).
    """
    dt = float(t[1] - t[0])
    x = np.array(x0, dtype=float)
    v = np.zeros_like(x)
    xs = np.empty((len(t), x.size))
    vs = np.empty_like(xs)
    for i, ti in enumerate(t):
        xs[i], vs[i] = x, v
        acc = wn * wn * (reference(float(ti) - delay) - x) - 2.0 * zeta * wn * v
        if disturbance is not None:
            acc = acc + disturbance[i]
        v = v + acc * dt
        x = x + v * dt
    return xs, vs
