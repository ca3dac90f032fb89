"""The Jexo's frames through Pinocchio and config/urdf/jexo.urdf equal the simulator's pointing
model: for joint states the simulator computes from a known laser point and stand-off, the
laser_point transform sent lands on that point to 1e-9, the hand (end effector) on the beam the
stand-off from the shoulder; the URDF's numbers are the simulator's."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

from pcrc_nodes.core.jexo.plant import JexoSim
from pcrc_nodes.core.jexo.pointing import AIM0, FOREARM, JOINT_NAMES, UPPER_ARM, joint_positions
from pcrc_nodes.core.observe.blasting import matrix_from_quat_xyzw
from pcrc_nodes.view.derive import CellKind, Deriver
from pcrc_nodes.view.jexo import JEXO_URDF, JexoFrames, standoff_from_elbow


def _matrix(t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quat_xyzw(t.rotation)
    T[:3, 3] = t.translation
    return T


def _joint_state(q: np.ndarray, names=JOINT_NAMES) -> SimpleNamespace:
    return SimpleNamespace(name=list(names), position=[float(x) for x in q])


def _cases() -> list[tuple[np.ndarray, float]]:
    rng = np.random.default_rng(7)
    out = [(np.array([0.5, -0.36]), 0.5), (np.array([0.0, 0.0]), 0.5)]
    out += [
        (rng.uniform([-0.1, -0.8], [1.1, 0.1]), float(rng.uniform(0.45, 0.55))) for _ in range(8)
    ]
    return out


@pytest.mark.parametrize(("point", "standoff"), _cases())
def test_laser_point_and_hand_equal_the_simulators_kinematics(
    point: np.ndarray, standoff: float
) -> None:
    """wall -> laser_point is the laser point the simulator aimed at (1e-9), on the wall; the
    hand (jexo_aim -> jexo_hand) is the shoulder plus the stand-off along the beam."""
    q = joint_positions(point, standoff)
    deriver = Deriver(kind=CellKind.jexo())
    by_child = {t.child: t for t in deriver.frames(_joint_state(q[::-1], JOINT_NAMES[::-1]))}
    assert by_child["jexo_aim"].parent == "wall"
    assert by_child["jexo_hand"].parent == "jexo_aim"
    laser = _matrix(by_child["laser_point"])
    assert by_child["laser_point"].parent == "wall"
    assert np.abs(laser[:3, 3] - [point[0], point[1], 0.0]).max() <= 1e-9
    # the simulator's pointing model, written out: the shoulder `standoff` in front of the aim
    # point, the beam turned by pan (about -y) then tilt, the hand `standoff` along it
    pan, tilt, _ = q
    beam = np.array(
        [math.sin(pan) * math.cos(tilt), math.sin(tilt), -math.cos(pan) * math.cos(tilt)]
    )
    shoulder = np.array([AIM0[0], AIM0[1], standoff])
    placed_hand = _matrix(by_child["jexo_aim"]) @ _matrix(by_child["jexo_hand"])
    assert np.abs(placed_hand[:3, 3] - (shoulder + standoff * beam)).max() <= 1e-9
    assert np.abs(laser[:3, 2] - beam).max() <= 1e-9
    assert standoff_from_elbow(q[2]) == pytest.approx(standoff, abs=1e-12)


def test_frames_of_a_simulated_session_land_on_its_laser_points() -> None:
    """Joint states of JexoSim steps (noisy stand-off) give the step's laser point to 1e-9."""
    sim = JexoSim("mixed", seed=3, duration=7.0)
    deriver = Deriver(kind=CellKind.jexo())
    worst = 0.0
    for _ in range(300):
        st = sim.step(None)
        frames = {t.child: t for t in deriver.frames(_joint_state(st.joints))}
        p = np.array(frames["laser_point"].translation)
        worst = max(worst, float(np.abs(p - [st.point[0], st.point[1], 0.0]).max()))
    assert worst <= 1e-9


def test_urdf_numbers_are_the_simulators() -> None:
    """The URDF's mount is the simulator's aim point, its upper arm and forearm its lengths,
    and the mimic half-angle puts the hand on the beam only because U = F."""
    root = ET.parse(JEXO_URDF).getroot()
    joints = {j.attrib["name"]: j for j in root.iter("joint")}
    mount = [float(x) for x in joints["jexo_mount"].find("origin").attrib["xyz"].split()]
    assert mount == [float(AIM0[0]), float(AIM0[1]), 0.0]
    elbow = [float(x) for x in joints["jexo_elbow"].find("origin").attrib["xyz"].split()]
    wrist = [float(x) for x in joints["jexo_wrist"].find("origin").attrib["xyz"].split()]
    assert (-elbow[2], -wrist[2]) == (UPPER_ARM, FOREARM)
    assert UPPER_ARM == FOREARM
    mimic = joints["jexo_upper_arm_offset"].find("mimic").attrib
    assert (mimic["joint"], float(mimic["multiplier"])) == ("jexo_elbow", -0.5)
    assert np.array_equal(JexoFrames().base[:2, 3], AIM0)


def test_jexo_joint_state_refusals() -> None:
    """A joint state without a Jexo joint, or with NaN, is refused by name and counted."""
    frames = JexoFrames()
    with pytest.raises(ValueError, match="jexo_elbow"):
        frames.joint_vector(JOINT_NAMES[:2], [0.0, 0.0])
    with pytest.raises(ValueError, match="not finite"):
        frames.joint_vector(JOINT_NAMES, [0.0, float("nan"), 1.0])
    deriver = Deriver(kind=CellKind.jexo())
    assert deriver.frames(_joint_state(np.zeros(6), [f"j{i}" for i in range(6)])) is None
    assert deriver.rejected == {"bad_joint_state": 1}
