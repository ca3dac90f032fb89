"""The Jexo's constants: admittance and guidance (thesis 3.3), and the injected timings and
sizes of the simulated human, with their named presets."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["PRESETS", "JexoParams", "preset"]


class JexoParams(NamedTuple):
    """Admittance and guidance constants, and the human model's timings (s) and sizes."""

    mass: float = 4.0  # kg
    damping: float = 40.0  # N s / m
    k_n: float = 120.0  # N / m, pull back onto the path
    k_t: float = 5.0  # N, along the path: |F_R| = 5 N on it
    k_p: float = 50.0  # N / m, stand-off from the wall
    standoff: float = 0.5  # m
    dt: float = 0.01  # s, control and load-cell rate 100 Hz
    grip_base: float = 0.15  # light grip while following, relative to a comfortable grasp
    reflex_s: tuple[float, float] = (0.13, 0.02)  # disturbance -> grip (mean, sd)
    voluntary_s: tuple[float, float] = (0.35, 0.03)  # disturbance -> corrective push
    follow_s: tuple[float, float] = (0.30, 0.04)  # push -> grip when switching paths
    unexpected_pct: tuple[float, float, float, float] = (737.63, 399.56, 294.10, 1411.31)
    human_pct: tuple[float, float, float, float] = (443.02, 335.77, 126.80, 1119.24)
    disturbance_n: tuple[float, float] = (25.0, 40.0)  # N, uniform range
    disturbance_s: tuple[float, float] = (0.25, 0.5)


#: Named sets of injected human timings and grip increases. ``thesis``: reflex 130 ms after the
#: disturbance and the corrective push 350 ms after it (grip leads F_H by ~220 ms, thesis ~200);
#: the grip follows a path-switching push by 300 ms (thesis ~300); increases drawn from Table 3.7's
#: mean, sd, min and max.
PRESETS: dict[str, JexoParams] = {"thesis": JexoParams()}


def preset(name: str) -> JexoParams:
    """The named injected parameters; ValueError lists the names."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"preset {name!r}: known presets {sorted(PRESETS)}") from None
