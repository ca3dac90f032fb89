"""Observation extractors: driver-level samples in, model signals out (pure, no ROS).

Each extractor is fed one decoded driver sample at a time (stamps in integer ns, increasing)
and returns the signal samples it produces as ``(stamp_ns, name, value)``. Pointwise signals
(manipulability, |F|, blasting angle, path error) carry the driver sample's stamp. The path
variation p is stateful, so it is computed on the model's tick grid from the sample held at
each tick (the latest at or before it) and stamped with the tick, exactly as the offline
evaluation does; it is emitted as soon as a later sample shows the tick is complete.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from pcrc_nodes.core.observe.blasting import (
    ExpectedPath,
    PathVariation,
    PoseFrames,
    WallPlane,
    blasting_angle_deg,
    blasting_uv,
    pose_geometry,
    quat_axis_z,
)
from pcrc_nodes.core.observe.kinematics import UR10
from pcrc_nodes.core.observe.norms import row_norms
from pcrc_nodes.core.safety.gate import SwitchPosition, switch_position

__all__ = [
    "BlastingExtractor",
    "ForceExtractor",
    "HoistExtractor",
    "ManipulabilityExtractor",
    "SignalSample",
    "SwitchExtractor",
    "TickHold",
]

#: (stamp ns, signal name, value)
SignalSample = tuple[int, str, float]

_NS = 1_000_000_000
#: Path error reported while the nozzle axis misses the wall (no blasting point), m.
NO_POINT_ERROR = 1.0


class TickHold:
    """Finds, for each tick ``k * step_ns``, the last sample at or before it, as samples
    arrive in stamp order. Across a gap of more than ``max_catch_up`` ticks only the newest
    ``max_catch_up`` are given (the tick engine's rule,
    `~pcrc_nodes.core.stream.ticks.TickGrid`): a stamp that jumps days ahead costs bounded
    work, not a tick per step of the gap; ``skipped`` counts the rest."""

    def __init__(self, step_ns: int, max_catch_up: int = 100) -> None:
        if step_ns <= 0:
            raise ValueError(f"tick step must be > 0 ns, got {step_ns}")
        if max_catch_up < 1:
            raise ValueError(f"max_catch_up must be >= 1, got {max_catch_up}")
        self.step_ns = step_ns
        self.max_catch_up = max_catch_up
        self.skipped = 0
        self._prev: tuple[int, object] | None = None

    def feed(self, stamp_ns: int, value: object) -> list[tuple[int, object]]:
        """Add a sample; returns ``(tick, held value)`` for every tick it completes."""
        out: list[tuple[int, object]] = []
        if self._prev is not None:
            p_stamp, p_value = self._prev
            step = self.step_ns
            first = -(-p_stamp // step) * step  # first tick >= previous stamp
            n = (stamp_ns - 1 - first) // step + 1  # ticks in [first, stamp_ns)
            if n > self.max_catch_up:
                first += (n - self.max_catch_up) * step
                self.skipped += n - self.max_catch_up
            tick = first
            while tick < stamp_ns:
                out.append((tick, p_value))
                tick += step
        if stamp_ns % self.step_ns == 0:
            out.append((stamp_ns, value))  # this sample is itself the held one of its tick
            self._prev = (stamp_ns + 1, value)  # do not emit its tick again
        else:
            self._prev = (stamp_ns, value)
        return out


@dataclass
class ManipulabilityExtractor:
    """w = sqrt(det(J J^T)) of the UR-10 from joint positions (4.11)."""

    robot: UR10 = field(default_factory=UR10)
    name: str = "manipulability"

    def feed(self, stamp_ns: int, q: ArrayLike) -> list[SignalSample]:
        """One joint-state sample (positions in JOINT_NAMES order)."""
        return [(stamp_ns, self.name, self.robot.manipulability(q))]

    def feed_many(self, stamps: Sequence[int], qs: ArrayLike) -> list[SignalSample]:
        """:meth:`feed` of each of many joint-state samples (one row of positions each),
        the same values (``UR10.manipulability_many``)."""
        name = self.name
        w = self.robot.manipulability_many(qs)
        return [(s, name, v) for s, v in zip(stamps, w, strict=True)]


@dataclass
class ForceExtractor:
    """Magnitude of a force vector (N)."""

    name: str = "force"

    def feed(self, stamp_ns: int, force: ArrayLike) -> list[SignalSample]:
        """One wrench sample."""
        return [(stamp_ns, self.name, float(np.linalg.norm(np.asarray(force, dtype=float))))]

    def feed_many(self, stamps: Sequence[int], forces: ArrayLike) -> list[SignalSample]:
        """:meth:`feed` of each of many wrench samples (rows F_x, F_y, F_z), the norms at once
        (:func:`~pcrc_nodes.core.observe.norms.row_norms`: the same bits)."""
        name = self.name
        return [(s, name, f) for s, f in zip(stamps, row_norms(forces).tolist(), strict=True)]


class BlastingExtractor:
    """Blasting angle, path error and section from each nozzle pose; path variation p on the
    tick grid."""

    def __init__(
        self,
        wall: WallPlane,
        path: ExpectedPath,
        step_ns: int,
        min_speed: float = 0.02,
        frames: PoseFrames | None = None,
    ) -> None:
        self.wall = wall
        self.path = path
        self.hold = TickHold(step_ns)
        self.pv = PathVariation(min_speed)
        #: how incoming poses map to the nozzle in the wall frame (None: they already are)
        self.frames = frames if frames is not None and not frames.identity else None

    def point(
        self, position: ArrayLike, orientation_xyzw: ArrayLike
    ) -> tuple[np.ndarray | None, float]:
        """(blasting point on the wall or None, blasting angle in degrees) of one incoming
        pose, through :attr:`frames` if set."""
        uv, angle = self._point(position, orientation_xyzw)
        return (None if uv is None else np.array(uv)), angle

    def _point(
        self, position: ArrayLike, orientation_xyzw: ArrayLike
    ) -> tuple[tuple[float, float] | None, float]:
        axis: ArrayLike
        if self.frames is not None:
            position, R = self.frames.nozzle_in_wall(position, orientation_xyzw)
            axis = R[:, 2]
        else:
            axis = quat_axis_z(orientation_xyzw)
        return blasting_uv(position, axis, self.wall), blasting_angle_deg(axis, self.wall)

    def feed(
        self, stamp_ns: int, position: ArrayLike, orientation_xyzw: ArrayLike
    ) -> list[SignalSample]:
        """One nozzle-pose sample."""
        b, angle = self._point(position, orientation_xyzw)
        out: list[SignalSample] = []
        for tick, held in self.hold.feed(stamp_ns, b):
            out.append((tick, "path_variation", self.pv.update(tick / _NS, held)))  # type: ignore[arg-type]
        if b is None:
            err, section = NO_POINT_ERROR, 0
        else:
            near = self.path.nearest(b)
            err, section = near.distance, near.section
        out += [
            (stamp_ns, "blasting_angle", angle),
            (stamp_ns, "path_error", err),
            (stamp_ns, "section", float(section)),
        ]
        return out

    def feed_many(
        self, stamps: Sequence[int], positions: ArrayLike, orientations: ArrayLike
    ) -> list[SignalSample]:
        """:meth:`feed` of each of many nozzle-pose samples in turn (rows x, y, z and x, y, z,
        w), the same samples in the same order: the pointwise geometry computed for all at
        once (:func:`~pcrc_nodes.core.observe.blasting.pose_geometry`,
        :meth:`~pcrc_nodes.core.observe.blasting.ExpectedPath.nearest_many`), the tick hold
        and the path variation sample by sample. Poses through :attr:`frames`, or ones the
        one-pose code refuses, are fed one at a time."""
        pos = np.asarray(positions, dtype=np.float64)
        ori = np.asarray(orientations, dtype=np.float64)
        geo = None if self.frames is not None else pose_geometry(pos, ori, self.wall)
        if geo is not None and not (
            np.isfinite(geo.u[geo.hits]).all() and np.isfinite(geo.v[geo.hits]).all()
        ):
            geo = None  # (a point nearest() would refuse)
        if geo is None:
            out: list[SignalSample] = []
            for k, stamp in enumerate(stamps):
                out += self.feed(int(stamp), pos[k], ori[k])
            return out
        hits = geo.hits.tolist()
        us, vs = geo.u.tolist(), geo.v.tolist()
        dist, section = self.path.nearest_many(
            np.where(geo.hits, geo.u, 0.0), np.where(geo.hits, geo.v, 0.0)
        )
        hold, pv = self.hold.feed, self.pv.update
        out = []
        for k, stamp in enumerate(stamps):
            b = (us[k], vs[k]) if hits[k] else None
            for tick, held in hold(stamp, b):
                out.append((tick, "path_variation", pv(tick / _NS, held)))  # type: ignore[arg-type]
            if b is None:
                err, sec = NO_POINT_ERROR, 0
            else:
                err, sec = dist[k], section[k]
            out += [
                (stamp, "blasting_angle", geo.angle[k]),
                (stamp, "path_error", err),
                (stamp, "section", float(sec)),
            ]
        return out


@dataclass
class SwitchExtractor:
    """Enable signals (1 only in the middle position) from Joy buttons, per switch."""

    #: signal name -> (enable button, panic button or -1)
    mapping: dict[str, tuple[int, int]]

    def feed(self, stamp_ns: int, buttons: Sequence[int]) -> list[SignalSample]:
        """One Joy sample."""
        return [
            (
                stamp_ns,
                name,
                1.0 if switch_position(buttons, e, p) is SwitchPosition.ENABLE else 0.0,
            )
            for name, (e, p) in self.mapping.items()
        ]

    def feed_many(self, stamps: Sequence[int], buttons: ArrayLike) -> list[SignalSample]:
        """:meth:`feed` of each of many Joy samples (one row of buttons each), the same
        samples in the same order, each switch's position for all rows at once; rows too
        short for a switch are fed one at a time (which raises as before)."""
        b = np.asarray(buttons)
        if b.ndim != 2 or any(b.shape[1] <= max(e, p) for e, p in self.mapping.values()):
            out: list[SignalSample] = []
            for k, stamp in enumerate(stamps):
                out += self.feed(stamp, [int(x) for x in b[k]])
            return out
        columns = []
        for name, (e, p) in self.mapping.items():
            on = b[:, e] != 0
            if p >= 0:
                on &= b[:, p] == 0  # the panic contact wins
            columns.append((name, np.where(on, 1.0, 0.0).tolist()))
        return [
            (stamp, name, values[k]) for k, stamp in enumerate(stamps) for name, values in columns
        ]


class HoistExtractor:
    """Hoist signals: speed and acceleration magnitude from odometry, leg ranges, impact and
    handlebar force."""

    def __init__(self) -> None:
        self._last: tuple[int, float] | None = None

    def odometry(self, stamp_ns: int, vx: float, vy: float) -> list[SignalSample]:
        """Speed (m/s) and acceleration (m/s^2, finite difference of speed)."""
        v = math.hypot(vx, vy)
        a = 0.0
        if self._last is not None and stamp_ns > self._last[0]:
            a = (v - self._last[1]) / ((stamp_ns - self._last[0]) / _NS)
        self._last = (stamp_ns, v)
        return [(stamp_ns, "velocity", v), (stamp_ns, "acceleration", a)]

    def odometry_many(
        self, stamps: Sequence[int], vx: Sequence[float], vy: Sequence[float]
    ) -> list[SignalSample]:
        """:meth:`odometry` of each of many samples in turn, the same samples."""
        out: list[SignalSample] = []
        for stamp, v in zip(stamps, map(math.hypot, vx, vy), strict=True):
            a = 0.0
            last = self._last
            if last is not None and stamp > last[0]:
                a = (v - last[1]) / ((stamp - last[0]) / _NS)
            self._last = (stamp, v)
            out += ((stamp, "velocity", v), (stamp, "acceleration", a))
        return out

    @staticmethod
    def range(stamp_ns: int, side: str, metres: float) -> list[SignalSample]:
        """A leg range (side = 'left' or 'right')."""
        return [(stamp_ns, f"distance_{side}", metres)]

    @staticmethod
    def impact(stamp_ns: int, triggered: bool) -> list[SignalSample]:
        """The impact input."""
        return [(stamp_ns, "impact", 1.0 if triggered else 0.0)]

    @staticmethod
    def handle(stamp_ns: int, force: ArrayLike) -> list[SignalSample]:
        """Handlebar force magnitude."""
        return [(stamp_ns, "handle_force", float(np.linalg.norm(np.asarray(force, dtype=float))))]

    @staticmethod
    def handle_many(stamps: Sequence[int], forces: ArrayLike) -> list[SignalSample]:
        """:meth:`handle` of each of many samples (rows F_x, F_y, F_z), the norms at once."""
        norms = row_norms(forces).tolist()
        return [(s, "handle_force", f) for s, f in zip(stamps, norms, strict=True)]
