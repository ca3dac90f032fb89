"""The Jexo's pointing model: the joints that aim its laser at a point on the wall.

The laser is carried by the forearm and aims at the wall ``standoff`` away; pan and tilt turn
it, the elbow sets the stand-off (the two-link arm's reach). ``config/urdf/jexo.urdf`` is this
model written as a URDF (:mod:`pcrc_nodes.view.jexo` reads both).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["AIM0", "FOREARM", "JOINT_NAMES", "UPPER_ARM", "joint_positions"]

F64 = NDArray[np.float64]

#: The Jexo joints of this simplified pointing model.
JOINT_NAMES = ("jexo_shoulder_pan", "jexo_shoulder_tilt", "jexo_elbow")
#: Where the shoulder faces on the wall (m): the middle of both loops.
AIM0 = np.array([0.5, -0.36])
UPPER_ARM = 0.30  # m
FOREARM = 0.30  # m


def joint_positions(point: F64, standoff: float) -> F64:
    """Joint angles (rad) of the pointing model aiming the laser at ``point`` (2,)."""
    d = np.asarray(point, dtype=float) - AIM0
    pan = math.atan2(float(d[0]), standoff)
    tilt = math.atan2(float(d[1]), math.hypot(standoff, float(d[0])))
    reach = float(np.clip(standoff, 0.05, UPPER_ARM + FOREARM - 1e-6))
    c = (reach**2 - UPPER_ARM**2 - FOREARM**2) / (2 * UPPER_ARM * FOREARM)
    elbow = math.acos(float(np.clip(c, -1.0, 1.0)))
    return np.array([pan, tilt, elbow])
