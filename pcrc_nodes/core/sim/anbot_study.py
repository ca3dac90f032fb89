"""Many sessions of the ANBOT C4 cell (role-change experiments, ch. 5) at the signal level:
operators of different skill following the expected loop, for fitting studies.

A session is the C4 model's signals (``path_error`` m, ``bm``, ``bb``) sampled at ``rate`` Hz,
as an extractor would publish them. The operator is modelled: the distance to the expected
path is the magnitude of a lateral offset made of a skill-dependent bias, slow drift (smooth
coloured noise), hand tremor (OU noise) and deliberate excursions out of the 0.05 m boundary
(like experiment 2's sections), each ramping out and back; the switches are pressed after
reaction delays, released for short pauses and at the end. Lower skill: more drift, more
tremor, more and longer excursions. Everything is deterministic in the seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcrc_nodes.core.sim.common import FloatArray, ou_noise, rate_times, smooth_noise, smooth_step

__all__ = ["Operator", "SessionData", "operators", "simulate_session"]


@dataclass(frozen=True, slots=True)
class Operator:
    """A simulated operator: a name and a skill in (0, 1] (1 = expert)."""

    name: str
    skill: float


@dataclass(frozen=True, slots=True)
class SessionData:
    """One simulated session: sample times (s) and the C4 signals at them."""

    operator: Operator
    seed: int
    t: FloatArray
    path_error: FloatArray
    bm: FloatArray
    bb: FloatArray


def operators(n: int, seed: int = 0) -> list[Operator]:
    """``n`` operators with skills spread over 0.25 .. 1 (shuffled by ``seed``)."""
    rng = np.random.default_rng([seed, 7])
    skills = np.linspace(0.25, 1.0, n) if n > 1 else np.array([0.7])
    rng.shuffle(skills)
    return [Operator(f"op{i + 1:02d}", float(round(s, 3))) for i, s in enumerate(skills)]


def _switch(t: FloatArray, on: float, off: float, pauses: list[tuple[float, float]]) -> FloatArray:
    s = (t >= on) & (t < off)
    for a, b in pauses:
        s &= ~((t >= a) & (t < b))
    return s.astype(float)


def simulate_session(
    op: Operator, seed: int, duration: float = 90.0, rate: float = 20.0
) -> SessionData:
    """One session of ``op``, deterministic in ``seed``."""
    if not (duration >= 20.0 and rate > 0.0 and 0.0 < op.skill <= 1.0):
        raise ValueError(f"duration {duration} (>= 20 s), rate {rate}, skill {op.skill}")
    rng = np.random.default_rng([seed, 4])
    t = rate_times(duration, rate)
    dt = 1.0 / rate
    n = len(t)
    lack = 1.0 - op.skill
    bias = rng.uniform(0.0, 0.015) * lack
    drift = smooth_noise(rng, n, dt, 0.008 + 0.025 * lack, 3.0)[:, 0]
    tremor = ou_noise(rng, n, dt, 0.002 + 0.005 * lack, 0.15)[:, 0]
    offset = bias + drift + tremor

    def react() -> float:
        return float(rng.uniform(0.3, 0.9))  # a reaction delay, s

    bm_on = 1.0 + react()
    bb_on = bm_on + react()
    end = duration - 2.0 - react()
    # deliberate excursions out of the boundary, spread over the session
    count = rng.poisson(duration / 30.0 * (0.6 + 1.6 * lack))
    for _ in range(int(count)):
        length = rng.uniform(2.0, 6.0 + 8.0 * lack)
        start = rng.uniform(bb_on + 2.0, max(bb_on + 2.5, end - length - 1.0))
        amp = rng.uniform(0.05, 0.16) * rng.choice([-1.0, 1.0])
        ramp = rng.uniform(0.5, 1.5)
        bump = smooth_step(t, start, ramp) - smooth_step(t, start + length, ramp)
        offset = offset + amp * bump
    pauses: list[tuple[float, float]] = []
    for _ in range(int(rng.poisson(duration / 80.0))):
        a = rng.uniform(bb_on + 5.0, max(bb_on + 5.5, end - 6.0))
        pauses.append((a, a + rng.uniform(1.5, 4.0)))
    bm = _switch(t, bm_on, end + react(), pauses)
    bb = _switch(t, bb_on, end, [(a + 0.2, b - 0.2) for a, b in pauses])
    return SessionData(op, seed, t, np.abs(offset), bm, bb)


def session_seconds(sessions: int, duration: float) -> float:
    """Recorded time of a study, s."""
    return sessions * duration
