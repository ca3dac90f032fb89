"""The Jexo exoskeleton's frames: its joint states through Pinocchio and the shipped URDF.

``config/urdf/jexo.urdf`` is the simulator's pointing model (`pcrc_nodes.core.jexo.pointing`)
written as a URDF: the shoulder faces the wall's aim point a stand-off s away, pan and tilt
turn the laser beam, and the two-link arm (upper arm U, forearm F) reaches s along it. A
JointState names only ``jexo_shoulder_pan``, ``jexo_shoulder_tilt`` and ``jexo_elbow``; the two
joints the URDF adds are filled as the simulator couples them: the stand-off is the arm's reach,
s = sqrt(U² + F² + 2 U F cos(elbow)) (the inverse of `joint_positions`), and the upper arm's
offset follows the URDF's ``<mimic>`` of the elbow (Pinocchio's own mimic support wants the
primary joint first in the tree, which this chain cannot have, so the relation is applied
here, read from the file).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pcrc_nodes.core.jexo.pointing import FOREARM, JOINT_NAMES, UPPER_ARM
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.view.frames import WORLD_FRAME, LinkFrames, named_positions

__all__ = [
    "BASE_FRAME",
    "HAND_FRAME",
    "JEXO_URDF",
    "LASER_FRAME",
    "STANDOFF_JOINT",
    "JexoFrames",
    "standoff_from_elbow",
]

FloatArray = NDArray[np.float64]

JEXO_URDF = ROOT / "config" / "urdf" / "jexo.urdf"
#: The link the Jexo's links are given in: the point of the wall its shoulder faces.
BASE_FRAME = "jexo_aim"
#: The forearm's tip (the end effector): on the beam, the stand-off from the shoulder.
HAND_FRAME = "jexo_hand"
#: The laser beam: origin at the shoulder, z along the beam.
LASER_FRAME = "jexo_laser"
STANDOFF_JOINT = "jexo_standoff"


def standoff_from_elbow(elbow: float) -> float:
    """The stand-off (m) the simulator's elbow angle encodes: the two-link arm's reach."""
    c = math.cos(elbow)
    return math.sqrt(UPPER_ARM**2 + FOREARM**2 + 2.0 * UPPER_ARM * FOREARM * c)


def _mimics(urdf: Path) -> dict[str, tuple[str, float, float]]:
    """joint -> (primary joint, multiplier, offset) of every ``<mimic>`` in the URDF."""
    out = {}
    for j in ET.parse(urdf).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            out[j.attrib["name"]] = (
                m.attrib["joint"],
                float(m.attrib.get("multiplier", 1.0)),
                float(m.attrib.get("offset", 0.0)),
            )
    return out


class JexoFrames(LinkFrames):
    """Forward kinematics of every Jexo link; the base (``jexo_aim``) placed in the wall frame
    where the URDF's fixed mount puts it (``base`` overrides it)."""

    def __init__(self, base: ArrayLike | None = None, urdf: Path = JEXO_URDF) -> None:
        model = pin.buildModelFromUrdf(str(urdf))
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        wall = data.oMf[model.getFrameId(WORLD_FRAME)]
        mount = (wall.inverse() * data.oMf[model.getFrameId(BASE_FRAME)]).homogeneous
        super().__init__(model, BASE_FRAME, mount if base is None else base, skip=(WORLD_FRAME,))
        self._mimic = _mimics(urdf)
        self._idx = {name: model.joints[model.getJointId(name)].idx_q for name in model.names[1:]}

    def joint_vector(self, names: Sequence[str], positions: Sequence[float]) -> FloatArray:
        """The model's configuration from a Jexo JointState (any order): pan, tilt and elbow
        as given, the stand-off from the elbow, the mimic joints from their primaries; raises
        ValueError naming a missing joint or a non-finite position."""
        given = named_positions(names, positions, JOINT_NAMES)
        q = np.zeros(self.model.nq)
        for j, v in zip(JOINT_NAMES, given, strict=True):
            q[self._idx[j]] = v
        q[self._idx[STANDOFF_JOINT]] = standoff_from_elbow(float(given[2]))
        for j, (primary, mult, off) in self._mimic.items():
            q[self._idx[j]] = mult * q[self._idx[primary]] + off
        return q
