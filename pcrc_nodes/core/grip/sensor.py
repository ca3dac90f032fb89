"""TMMAS sensor model (thesis 3.1): a 10 x 16 pressure array wrapped around a handlebar.

Rows run along the bar (10, 5.08 mm pitch), columns around it (16). Seventeen marked positions
sit around the circumference at one pitch each: positions 1..16 on the columns, position 17 on
the uncovered slit between column 16 and column 1. Orientations are given in *position units*
``u`` in [0, 17): ``u = k - 1`` is mark ``k``; the angle around the bar is ``u * 360 / 17``.

A hand print is a sum of Gaussian pads (palm, three phalanx pads per finger, thumb) placed in
arc millimetres from the hand's marker (the thumb-index web), scaled by the subject's hand
length and width. Frames add the wrapping bias, per-cell gain, noise, quantisation to 0..127
and saturation; the grasp force follows an onset-and-relax profile sampled at 50 Hz.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "COLS",
    "GRASP_LEVEL",
    "N_POSITIONS",
    "PITCH_MM",
    "RATE_HZ",
    "ROWS",
    "Grasp",
    "Hand",
    "Sensor",
    "force_profile",
    "grasp_cells",
    "nearest_mark",
    "position_to_deg",
]

ROWS = 10
COLS = 16
N_POSITIONS = 17
#: Arc length between marks on the sensing surface (mm): 17 x 5.54 = pi x (27 + 3) mm.
PITCH_MM = float(np.pi * 30.0 / N_POSITIONS)
ROW_MM = 5.08
CIRC_MM = PITCH_MM * N_POSITIONS
RATE_HZ = 50.0
#: A cell above this value counts as "pressed" (thesis 3.2.1: fewer than 17 while grasping).
GRASP_LEVEL = 25
P_MAX = 127
#: Variation between subjects (pad placement) and between regrasps of one subject.
SUBJECT_SHIFT_MM = 2.5
GRASP_JITTER_MM = 2.0
GRASP_AXIAL_MM = 4.0
GRASP_GAIN_SD = 0.2
GRASP_TILT = 0.08
#: Share of grasps that are hook grips rather than power grips.
HOOK_P = 0.3
#: Pad gains of a hook grip, relative to a power grip: palm, proximal, middle, distal, thumb.
_HOOK = (0.2, 0.45, 0.9, 1.35, 0.35)

#: The reference hand (mm) that pad offsets below are written for.
_REF_LENGTH = 184.5
_REF_WIDTH = 85.5
#: Pads in the reference hand: (arc offset from the marker mm, relative pressure).
_PALM = (20.0, 0.22)
_PADS = ((40.0, 0.55), (59.0, 0.75), (76.0, 1.0))  # proximal, middle, distal phalanx
_THUMB = (-13.0, 0.85)
_FINGER_LEN = np.array([0.93, 1.0, 0.96, 0.82])  # index, middle, ring, little


def position_to_deg(u: float) -> float:
    """Angle around the bar (deg, 0 at mark 1) of orientation ``u`` in position units."""
    return u * 360.0 / N_POSITIONS


def nearest_mark(u: float | NDArray[np.float64]) -> NDArray[np.int64]:
    """The nearest marked position (1..17) of orientation ``u`` (circular)."""
    marks: NDArray[np.int64] = (np.rint(np.asarray(u, dtype=float)).astype(np.int64) % 17) + 1
    return marks


def grasp_cells(frames: NDArray[np.integer] | NDArray[np.floating]) -> NDArray[np.int64]:
    """Number of cells above GRASP_LEVEL per frame (frames shaped (..., 10, 16) or (..., 160))."""
    a = np.asarray(frames)
    flat = a.reshape(*a.shape[: -2 if a.shape[-2:] == (ROWS, COLS) else -1], -1)
    return np.asarray((flat > GRASP_LEVEL).sum(axis=-1), dtype=np.int64)


@dataclass(frozen=True, slots=True)
class Hand:
    """A subject's right hand: size (mm), grip strength and per-finger traits."""

    length_mm: float
    width_mm: float
    strength: float = 1.0
    finger_gain: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    finger_len: tuple[float, float, float, float] = (0.93, 1.0, 0.96, 0.82)
    palm_gain: float = 1.0
    thumb_gain: float = 1.0
    #: The subject's own pad placement (mm of arc): palm, proximal, middle, distal, thumb.
    pad_shift_mm: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    @classmethod
    def random(cls, rng: np.random.Generator) -> Hand:
        """A hand drawn inside the thesis's subjects' range (167-202 mm by 77-94 mm)."""
        length = float(rng.uniform(167.0, 202.0))
        width = float(np.clip(77.0 + (length - 167.0) / 35.0 * 17.0 + rng.normal(0, 2.5), 77, 94))
        gains = np.clip(rng.normal(1.0, 0.12, 4), 0.75, 1.25)
        lens = _FINGER_LEN * np.clip(rng.normal(1.0, 0.03, 4), 0.92, 1.08)
        return cls(
            length_mm=length,
            width_mm=width,
            strength=float(np.clip(rng.normal(1.0, 0.08), 0.85, 1.15)),
            finger_gain=(float(gains[0]), float(gains[1]), float(gains[2]), float(gains[3])),
            finger_len=(float(lens[0]), float(lens[1]), float(lens[2]), float(lens[3])),
            palm_gain=float(np.clip(rng.normal(1.0, 0.2), 0.5, 1.5)),
            thumb_gain=float(np.clip(rng.normal(1.0, 0.2), 0.5, 1.5)),
            pad_shift_mm=_five(rng.normal(0.0, SUBJECT_SHIFT_MM, 5)),
        )


class Grasp(NamedTuple):
    """One grasp: where the hand sits and how it differs from the subject's average grasp."""

    orientation: float  # position units, [0, 17)
    force: float = 1.0  # grasp force relative to the subject's comfortable grip
    axial_mm: float = -8.0  # axial offset of the index finger's edge from row 1's edge
    pad_jitter_mm: tuple[float, ...] = ()  # arc jitter per pad (palm, 12 finger pads, thumb)
    pad_gain: tuple[float, ...] = ()  # relative pressure per pad, same order
    tilt: float = 0.0  # hand axis off square to the bar: arc shift (mm) per axial mm
    hook: bool = False  # a hook grip: fingertips carry the load, palm and thumb barely touch

    @classmethod
    def random(cls, rng: np.random.Generator, orientation: float, force_sd: float = 0.2) -> Grasp:
        """A regrasp at ``orientation``: new force, axial placement and finger placement."""
        return cls(
            orientation=float(orientation) % N_POSITIONS,
            force=float(np.exp(rng.normal(0.0, force_sd))),
            axial_mm=float(rng.normal(-8.0, GRASP_AXIAL_MM)),
            pad_jitter_mm=tuple(float(v) for v in rng.normal(0.0, GRASP_JITTER_MM, 14)),
            pad_gain=tuple(float(v) for v in np.clip(rng.normal(1.0, GRASP_GAIN_SD, 14), 0.5, 1.5)),
            tilt=float(rng.normal(0.0, GRASP_TILT)),
            hook=bool(rng.random() < HOOK_P),
        )


def force_profile(
    t: NDArray[np.float64],
    onset: float = 0.0,
    rise_s: float = 0.3,
    overshoot: float = 0.2,
    relax_s: float = 0.8,
    release: float | None = None,
    fall_s: float = 0.2,
) -> NDArray[np.float64]:
    """Grasp force over time (1 = comfortable grip): rise, overshoot, relax; 0 before onset."""
    t = np.asarray(t, dtype=float)
    x = np.clip((t - onset) / rise_s, 0.0, 1.0)
    ramp = x * x * (3.0 - 2.0 * x)
    after = np.maximum(t - onset - rise_s, 0.0)
    level = 1.0 + overshoot * np.exp(-after / relax_s)
    f = ramp * np.where(t - onset < rise_s, 1.0 + overshoot, level)
    if release is not None:
        y = np.clip((t - release) / fall_s, 0.0, 1.0)
        f = f * (1.0 - y * y * (3.0 - 2.0 * y))
    return np.asarray(f, dtype=float)


@dataclass(frozen=True)
class Sensor:
    """One wrapped TMMAS: bias and gain per cell are properties of this bar (seeded)."""

    seed: int = 0
    noise: float = 1.2
    #: Bias left over after a release (hysteresis, creep): per grasp, whole bar and per cell.
    settle_sd: float = 2.5
    settle_cell_sd: float = 1.0
    bias: NDArray[np.float64] = field(init=False, repr=False)
    gain: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rng = np.random.default_rng([self.seed, 0x7A3])
        bias = 1.8 + rng.gamma(2.0, 0.8, (ROWS, COLS))
        bias[:, [0, COLS - 1]] += rng.uniform(3.0, 9.0, (ROWS, 2))  # flexed at the slit
        bias[[0, ROWS - 1], :] += 1.0
        object.__setattr__(self, "bias", np.clip(bias, 0.0, 22.0))
        object.__setattr__(self, "gain", np.clip(rng.normal(1.0, 0.08, (ROWS, COLS)), 0.8, 1.2))

    # -- geometry -----------------------------------------------------------------------------
    @staticmethod
    def cell_arc_mm() -> NDArray[np.float64]:
        """Arc coordinate (mm) of each column's centre: column j sits on mark j + 1."""
        return np.arange(COLS, dtype=float) * PITCH_MM

    @staticmethod
    def cell_axial_mm() -> NDArray[np.float64]:
        """Axial coordinate (mm) of each row's centre."""
        return (np.arange(ROWS, dtype=float) + 0.5) * ROW_MM

    def pressure(self, hand: Hand, grasp: Grasp, scale: float = 24.0) -> NDArray[np.float64]:
        """The noiseless pressure (10 x 16) the hand adds at unit force, before bias."""
        s_len = hand.length_mm / _REF_LENGTH
        fw = hand.width_mm / 4.0  # finger width along the bar
        jit = grasp.pad_jitter_mm or (0.0,) * 14
        pg = grasp.pad_gain or (1.0,) * 14
        arc0 = grasp.orientation * PITCH_MM
        u = self.cell_arc_mm()[None, :]
        z = self.cell_axial_mm()[:, None]
        out = np.zeros((ROWS, COLS))

        def pad(arc: float, z_c: float, amp: float, su: float, sz: float) -> NDArray[np.float64]:
            du = (u - arc0 - arc - grasp.tilt * (z - z_mid) + CIRC_MM / 2) % CIRC_MM - CIRC_MM / 2
            return amp * np.exp(-0.5 * ((du / su) ** 2 + ((z - z_c) / sz) ** 2))

        za = grasp.axial_mm
        z_mid = za + 2 * fw
        # Palm: a broad, soft band along the whole hand width.
        sh = hand.pad_shift_mm
        hk = _HOOK if grasp.hook else (1.0,) * 5
        out += pad(
            _PALM[0] * s_len + sh[0] + jit[0],
            za + 2 * fw,
            _PALM[1] * hand.palm_gain * pg[0] * hk[0],
            7,
            30,
        )
        for f in range(4):
            zf = za + (f + 0.5) * fw
            for k, (arc, amp) in enumerate(_PADS):
                i = 1 + 3 * f + k
                a = arc * s_len * (hand.finger_len[f] if k else 1.0) + sh[1 + k] + jit[i]
                out += pad(a, zf, amp * hand.finger_gain[f] * pg[i] * hk[1 + k], 3.6, 0.3 * fw)
        out += pad(
            _THUMB[0] * s_len + sh[4] + jit[13],
            za + 0.3 * fw,
            _THUMB[1] * hand.thumb_gain * pg[13] * hk[4],
            4.2,
            6.0,
        )
        return out * (scale * hand.strength) * self.gain

    def frames(
        self,
        hand: Hand,
        grasp: Grasp,
        force: NDArray[np.float64],
        rng: np.random.Generator,
        tremor: float = 0.03,
        drift_mm: float = 0.35,
    ) -> NDArray[np.uint8]:
        """Quantised frames (n, 10, 16) for a grasp force profile ``force`` (one value a frame).

        The print varies slowly within the grasp (AR(1) force tremor and sub-millimetre hand
        drift around the bar); a per-grasp creep offset builds up with the load;
        the cells add Gaussian noise, then round and saturate.
        """
        force = np.asarray(force, dtype=float)
        n = force.shape[0]
        base = self.pressure(hand, grasp)
        shift = PITCH_MM / 4
        d_lo = self.pressure(hand, grasp._replace(orientation=grasp.orientation - 0.25))
        d_hi = self.pressure(hand, grasp._replace(orientation=grasp.orientation + 0.25))
        deriv = (d_hi - d_lo) / (2 * shift)  # per mm of arc
        a = _ar1(rng, n, 0.97, tremor)
        b = _ar1(rng, n, 0.98, drift_mm)
        p = (force * (1 + a))[:, None, None] * (base[None] + b[:, None, None] * deriv[None])
        residual = min(rng.exponential(self.settle_sd), 2 * self.settle_sd) + rng.normal(
            0.0, self.settle_cell_sd, (ROWS, COLS)
        )
        load = np.clip(force, 0.0, 1.0)[:, None, None]
        p += self.bias[None] + load * residual[None] + rng.normal(0.0, self.noise, (n, ROWS, COLS))
        return np.clip(np.rint(p), 0, P_MAX).astype(np.uint8)

    def unloaded(self, n: int, rng: np.random.Generator) -> NDArray[np.uint8]:
        """Frames of the bare bar: wrapping bias plus noise."""
        p = self.bias[None] + rng.normal(0.0, self.noise, (n, ROWS, COLS))
        return np.clip(np.rint(p), 0, P_MAX).astype(np.uint8)


def _ar1(rng: np.random.Generator, n: int, rho: float, sd: float) -> NDArray[np.float64]:
    """A stationary AR(1) series with standard deviation ``sd`` (vectorised via lfilter)."""
    from scipy.signal import lfilter

    e = rng.normal(0.0, sd * np.sqrt(1 - rho * rho), n)
    x0 = rng.normal(0.0, sd)
    out, _ = lfilter([1.0], [1.0, -rho], e, zi=[rho * x0])
    return np.asarray(out, dtype=float)


def _five(v: NDArray[np.float64]) -> tuple[float, float, float, float, float]:
    """The five values of ``v`` as floats (one per pad)."""
    a, b, c, d, e = (float(x) for x in v)
    return a, b, c, d, e
