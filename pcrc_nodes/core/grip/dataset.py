"""Synthetic subjects and the thesis's data-set protocol (3.2.1), seeded.

LF-Sx: the hand's marker aligned with each of the 17 marks, 3 regrasps x 200 stable frames.
LR-Sx: grasps at random orientations, each labelled with the mark nearest the hand's marker.
Every frame is a flattened 10 x 16 reading (row-major: rows along the bar, columns around).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import (
    COLS,
    N_POSITIONS,
    RATE_HZ,
    ROWS,
    Grasp,
    Hand,
    Sensor,
    force_profile,
    nearest_mark,
)

__all__ = [
    "OrientationSet",
    "Study",
    "Subject",
    "concat",
    "make_study",
    "make_subjects",
    "record_grasp",
    "record_lf",
    "record_lr",
    "sample_per_position",
]

#: Frames are recorded once the grasp is stable (thesis figure 3.7: after ~2.5 s).
STABLE_AFTER_S = 2.5
#: How far the hand's marker sits from where the subject believes it is (position units).
ALIGN_SD = 0.2
_LF, _LR = 1, 2


class Subject(NamedTuple):
    """A synthetic subject: number (1-based) and right hand."""

    number: int
    hand: Hand


class OrientationSet(NamedTuple):
    """Labelled frames: X (n, 160) uint8, y marks 1..17, true orientation, grasp and subject."""

    X: NDArray[np.uint8]
    y: NDArray[np.int64]
    position: NDArray[np.float64]
    grasp: NDArray[np.int64]
    subject: NDArray[np.int64]

    @property
    def n(self) -> int:
        """Number of frames."""
        return int(self.y.shape[0])

    def take(self, idx: NDArray[np.intp] | NDArray[np.bool_]) -> OrientationSet:
        """The rows ``idx``."""
        return OrientationSet(
            self.X[idx], self.y[idx], self.position[idx], self.grasp[idx], self.subject[idx]
        )


def make_subjects(n: int = 10, seed: int = 0) -> tuple[Subject, ...]:
    """``n`` seeded subjects with hands inside the thesis's range."""
    return tuple(
        Subject(i, Hand.random(np.random.default_rng([seed, 0x5B, i]))) for i in range(1, n + 1)
    )


def record_grasp(
    sensor: Sensor,
    subject: Subject,
    orientation: float,
    rng: np.random.Generator,
    frames: int = 200,
) -> NDArray[np.uint8]:
    """Frames (n, 10, 16) of one grasp at ``orientation``, recorded once it is stable."""
    grasp = Grasp.random(rng, orientation)
    t = STABLE_AFTER_S + np.arange(frames) / RATE_HZ
    force = grasp.force * force_profile(
        t, overshoot=float(rng.uniform(0.1, 0.3)), relax_s=float(rng.uniform(0.5, 1.2))
    )
    return sensor.frames(subject.hand, grasp, force, rng)


def _record(
    sensor: Sensor,
    subject: Subject,
    believed: Sequence[float],
    rng: np.random.Generator,
    frames: int,
    first_grasp: int,
) -> OrientationSet:
    xs, ys, ps, gs = [], [], [], []
    for g, b in enumerate(believed):
        true = (b + rng.normal(0.0, ALIGN_SD)) % N_POSITIONS
        xs.append(record_grasp(sensor, subject, true, rng, frames).reshape(frames, ROWS * COLS))
        ys.append(np.full(frames, int(nearest_mark(b))))
        ps.append(np.full(frames, true))
        gs.append(np.full(frames, first_grasp + g))
    n = frames * len(believed)
    return OrientationSet(
        np.concatenate(xs),
        np.concatenate(ys).astype(np.int64),
        np.concatenate(ps),
        np.concatenate(gs).astype(np.int64),
        np.full(n, subject.number, dtype=np.int64),
    )


def record_lf(
    sensor: Sensor, subject: Subject, seed: int = 0, regrasps: int = 3, frames: int = 200
) -> OrientationSet:
    """LF-Sx: ``regrasps`` grasps at each of the 17 marks, ``frames`` frames each."""
    rng = np.random.default_rng([seed, _LF, subject.number])
    believed = [float(k) for _ in range(regrasps) for k in range(N_POSITIONS)]
    return _record(sensor, subject, believed, rng, frames, subject.number * 10_000)


def record_lr(
    sensor: Sensor, subject: Subject, seed: int = 0, grasps: int = 17, frames: int = 200
) -> OrientationSet:
    """LR-Sx: ``grasps`` grasps at uniformly random orientations, labelled by the nearest mark."""
    rng = np.random.default_rng([seed, _LR, subject.number])
    believed = [float(v) for v in rng.uniform(0.0, N_POSITIONS, grasps)]
    return _record(sensor, subject, believed, rng, frames, subject.number * 10_000 + 5_000)


def concat(sets: Iterable[OrientationSet]) -> OrientationSet:
    """Rows of several sets, in order."""
    p = list(sets)
    return OrientationSet(
        np.concatenate([s.X for s in p]),
        np.concatenate([s.y for s in p]),
        np.concatenate([s.position for s in p]),
        np.concatenate([s.grasp for s in p]),
        np.concatenate([s.subject for s in p]),
    )


def sample_per_position(ds: OrientationSet, n: int, rng: np.random.Generator) -> OrientationSet:
    """``n`` frames drawn at random (without replacement) for each mark (thesis 3.2.2)."""
    idx = []
    for k in np.unique(ds.y):
        rows = np.flatnonzero(ds.y == k)
        idx.append(rng.choice(rows, size=min(n, rows.size), replace=False))
    return ds.take(np.sort(np.concatenate(idx)))


@dataclass(frozen=True)
class Study:
    """The LF and LR sets of every subject, recorded on one sensor."""

    sensor: Sensor
    subjects: tuple[Subject, ...]
    lf: dict[int, OrientationSet]
    lr: dict[int, OrientationSet]

    def lf_of(self, subjects: Iterable[int]) -> OrientationSet:
        """LF-S{subjects}: the LF sets of several subjects, stacked."""
        return concat(self.lf[s] for s in subjects)


def make_study(
    n_subjects: int = 10,
    seed: int = 0,
    frames: int = 200,
    regrasps: int = 3,
    lr_grasps: int = 17,
) -> Study:
    """The whole synthetic study of the thesis, seeded."""
    sensor = Sensor(seed)
    subjects = make_subjects(n_subjects, seed)
    lf = {s.number: record_lf(sensor, s, seed, regrasps, frames) for s in subjects}
    lr = {s.number: record_lr(sensor, s, seed, lr_grasps, frames) for s in subjects}
    return Study(sensor, subjects, lf, lr)
