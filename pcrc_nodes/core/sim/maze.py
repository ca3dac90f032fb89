"""Teleoperated maze (C3): a Phantom Omni operator steering a tool through two sections.

A teleoperation rig's driver does not publish the model's inputs, so this simulator publishes
them directly as one ``signals`` track at 50 Hz: ``control_error`` (distance between the
commanded and the actual tool position, in maze units), ``feedback_force`` (N, the virtual
walls' reaction), ``section`` (1 or 2), ``section_time`` (s in the current section) and
``in_environment`` (0/1). The operator pushes along each section's corridor at their own pace,
weaving sideways (slow noise) and correcting; where the commanded tool passes a wall the
tool stays at the wall, the wall pushes back (stiffness) and the control error grows.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pcrc_nodes.core.sim.common import FloatArray, Scenario, Track, ou_noise, rate_times, tick_times

__all__ = ["EXPERT_TIMES", "SCENARIOS", "maze_signals", "simulate"]

SCENARIOS = ("expert", "novice")
#: The expert's time in each section (s), thesis ch. 4.3.3.
EXPERT_TIMES = (8.0, 16.5)
_LENGTHS = (0.8, 1.65)  # corridor length of each section, maze units
_HALF_WIDTH = 0.08  # free half-width of the corridor for the tool
_STIFFNESS = 60.0  # N per maze unit of penetration
_RATE = 50.0


def simulate(name: str = "expert", seed: int = 0) -> Scenario:
    """Simulate maze scenario ``name`` (one of :data:`SCENARIOS`), seeded."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown maze scenario {name!r}; expected one of {SCENARIOS}")
    rng = np.random.default_rng([seed, 300 + SCENARIOS.index(name)])
    expert = name == "expert"
    # pace relative to the expert's: the expert finishes just inside the expert times
    pace = float(rng.uniform(1.03, 1.08)) if expert else float(rng.uniform(0.55, 0.65))
    weave_sd = 0.03 if expert else 0.09
    lead_in, tail = 1.0, 1.5
    sec_dur = [EXPERT_TIMES[i] / pace for i in range(2)]
    duration = lead_in + sum(sec_dur) + tail
    t = rate_times(duration, _RATE)
    dt = 1.0 / _RATE
    weave = ou_noise(rng, len(t), dt, weave_sd, 1.2)[:, 0]
    jitter = ou_noise(rng, len(t), dt, 0.01 if expert else 0.03, 0.15)[:, 0]
    t1 = lead_in + sec_dur[0]
    t2 = t1 + sec_dur[1]
    inside = (t >= lead_in) & (t < t2)
    section = np.where(t < t1, 1, 2)
    section_time = np.where(t < t1, np.maximum(t - lead_in, 0.0), np.minimum(t, t2) - t1)
    # the commanded lateral position weaves; the tool is stopped by the corridor's walls
    command = weave + jitter
    tool = np.clip(command, -_HALF_WIDTH, _HALF_WIDTH)
    penetration = np.abs(command - tool)
    lag = np.abs(np.gradient(command, t)) * 0.05  # the slave trails the master
    error = np.where(inside, np.hypot(penetration, lag), 0.0)
    force = np.where(inside, _STIFFNESS * penetration + np.abs(rng.normal(0.0, 0.2, len(t))), 0.0)
    signals = {
        "control_error": error,
        "feedback_force": force,
        "section": section.astype(float),
        "section_time": section_time,
        "in_environment": inside.astype(float),
    }
    meta: dict[str, object] = {
        "expert_times": EXPERT_TIMES,
        "section_durations": tuple(sec_dur),
        "lengths": _LENGTHS,
    }
    return Scenario("maze", name, seed, float(duration), {"signals": Track(t, signals)}, meta)


def maze_signals(scenario: Scenario) -> tuple[FloatArray, list[Mapping[str, float]]]:
    """C3 model signals on the 10 Hz tick grid, held from the 50 Hz ``signals`` track."""
    times = tick_times(scenario.duration)
    tr = scenario.tracks["signals"]
    idx = tr.held(times)
    names = list(tr.values)
    rows: list[Mapping[str, float]] = [{n: float(tr.values[n][i]) for n in names} for i in idx]
    return times, rows
