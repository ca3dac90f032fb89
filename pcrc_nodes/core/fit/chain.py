"""The model chain (phi -> C -> Omega -> authority) over a whole session at once.

Signals do not depend on the model's parameters, so a fitting trial reruns only this chain on
signals extracted once (:class:`Signals`). Everything that the equations allow is computed
over all ticks with numpy: observations, windowed features (4.14, 4.21, 4.27), enabling
functions (4.1), rewards and penalties (4.6, 4.7), confidence (4.5) and the control value
(5.2-5.17). Two recursions stay loops over plain floats: the clamped fluid level (4.3) and the
minimum dwell. The result equals :class:`pcrc_nodes.core.model.pipeline.Pipeline` stepped tick by
tick: bit for bit where the operations are the same (the fluid recursion), to about 1e-15
relative where numpy sums a window in another order than ``math.fsum`` or its ``exp`` differs
by an ulp (pinned in the tests at 1e-12).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.confidence import ConfidenceModel
from pcrc_nodes.core.model.control import ControlParams
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, TermKind
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot, Shape
from pcrc_nodes.core.model.windows import Feature

__all__ = ["ChainResult", "Model", "Signals", "run_chain"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Window edge slack (s), as :mod:`pcrc_nodes.core.model.windows`.
_EDGE = 1e-6
#: The dwell comparison's slack (s), as :mod:`pcrc_nodes.core.model.control`.
_DWELL_EPS = 1e-9
#: Most array cells one windowed sum may allocate at once (ticks x window length).
_CHUNK_CELLS = 4_000_000

_OPS = {
    ">=": np.greater_equal,
    "<=": np.less_equal,
    "==": np.equal,
    "!=": np.not_equal,
    ">": np.greater,
    "<": np.less,
}


@dataclass(frozen=True, slots=True)
class Signals:
    """One session's signals on the tick grid: ``times`` (s, increasing) and one array per
    signal, each value held at its tick."""

    times: FloatArray
    values: Mapping[str, FloatArray]

    def __post_init__(self) -> None:
        n = len(self.times)
        for name, v in self.values.items():
            if len(v) != n:
                raise ValueError(f"signal {name!r}: {len(v)} values for {n} ticks")

    def __len__(self) -> int:
        return len(self.times)


@dataclass(frozen=True, slots=True)
class ChainResult:
    """The model's state at every tick of a session."""

    t: FloatArray
    phi: Mapping[str, FloatArray]
    C: FloatArray
    C_bar: FloatArray
    C_dot_bar: FloatArray
    C_ddot_bar: FloatArray
    omega1: FloatArray
    omega2: FloatArray
    omega3: FloatArray
    Omega: FloatArray
    #: True where the robot holds control (after the minimum dwell)
    robot: BoolArray

    def __len__(self) -> int:
        return len(self.t)


def _shape(shape: Shape, o: FloatArray) -> FloatArray:
    """A reward or penalty shape over an array of observations (the scalar shapes' formulas)."""
    if isinstance(shape, (Constant, OneShot)):
        return np.full(o.shape, shape.tau)
    if isinstance(shape, Logistic):
        z = -shape.s * (o - shape.c)
        with np.errstate(over="ignore"):
            out = shape.tau / (1.0 + np.exp(z))
        return np.where(z > 700.0, 0.0, out)
    if isinstance(shape, Bell):
        return shape.tau * (1.0 - np.exp(-(np.abs(o - shape.d) ** shape.g) / shape.h))
    raise TypeError(f"no vectorised form of shape {shape!r}")


def _window_sum(x: FloatArray, start: NDArray[np.intp], stop: NDArray[np.intp]) -> FloatArray:
    """``sum(x[start[k]:stop[k]])`` for every k, each window summed on its own (no running
    sum, whose rounding would grow with the session's length)."""
    n = len(start)
    out = np.zeros(n)
    lengths = stop - start
    width = int(lengths.max(initial=0))
    if width == 0 or len(x) == 0:
        return out
    full = lengths == width
    if width <= len(x):
        sums = np.lib.stride_tricks.sliding_window_view(x, width).sum(axis=1)
        out[full] = sums[stop[full] - width]
    else:
        full[:] = False
    part = np.flatnonzero(~full & (lengths > 0))
    if len(part) == 0:
        return out
    padded = np.concatenate([np.zeros(width), x])
    step = max(1, _CHUNK_CELLS // width)
    offsets = np.arange(width)
    for lo in range(0, len(part), step):
        rows = part[lo : lo + step]
        # cells stop-width .. stop-1 of x, shifted by the padding; those before start are 0
        idx = (stop[rows] - width)[:, None] + offsets[None, :] + width
        vals = padded[idx]
        mask = offsets[None, :] >= (width - lengths[rows])[:, None]
        out[rows] = np.where(mask, vals, 0.0).sum(axis=1)
    return out


def _feature(
    kind: Feature, v: FloatArray, t: FloatArray, horizon: float, t_ref: float
) -> FloatArray:
    """A windowed feature at every tick: the window holds the ticks of the last ``horizon``
    seconds, the current one included (:class:`pcrc_nodes.core.model.windows.Window`)."""
    k = np.arange(len(t))
    start = np.searchsorted(t, t - horizon + _EDGE, side="left")
    n = k - start + 1
    span = t - t[start]
    with np.errstate(divide="ignore", invalid="ignore"):
        per_step = np.where(n >= 2, t_ref / (span / np.maximum(n - 1, 1)), 1.0)
    if kind is Feature.MEAN_CHANGE:
        out = (v - v[start]) / n * per_step
    elif kind is Feature.DEVIATION:
        older = _window_sum(v, start, k)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.abs(v - older / np.maximum(n - 1, 1))
    elif kind is Feature.MEAN_ABS_CHANGE:
        d = np.abs(np.diff(v, prepend=v[:1] if len(v) else v))
        # diffs of the window are d[start+1 .. k]
        total = _window_sum(d, start + 1, k + 1)
        out = total / np.maximum(n - 1, 1) * per_step
    else:
        raise ValueError(f"unknown feature {kind!r}")
    return np.where(n >= 2, out, 0.0)


def _enabled(conditions: tuple[Condition, ...], signals: Signals) -> BoolArray:
    mask = np.ones(len(signals), dtype=bool)
    for c in conditions:
        mask &= _OPS[c.op](signals.values[c.signal], c.value)
    return mask


def _fluid(place: FluidPlace, signals: Signals) -> FloatArray:
    """phi of one component's fluid place at every tick (4.2, 4.3)."""
    t = signals.times
    n = len(t)
    rate = np.zeros(n)
    once = np.zeros(n)
    for term in place.terms:
        obs = term.observation
        if obs.signal is None:
            o = np.zeros(n)
        else:
            o = np.asarray(signals.values[obs.signal], dtype=float)
            if obs.absolute:
                o = np.abs(o)
            if obs.feature is not None:
                o = _feature(obs.feature, o, t, obs.horizon, place.t_ref)
        on = _enabled(term.enable, signals)
        sign = 1.0 if term.kind is TermKind.REWARD else -1.0
        if isinstance(term.shape, OneShot):
            first = np.flatnonzero(on)
            if len(first) and first[0] > 0:  # paid at t = 0 is paid and lost (nothing flows)
                once[first[0]] += sign * term.shape.tau
            continue
        rate = rate + np.where(on, sign * _shape(term.shape, o), 0.0)
    scale = np.empty(n)
    if n:
        scale[0] = 0.0
        scale[1:] = (t[1:] - t[:-1]) / place.t_ref
        rounded = np.round(scale)
        scale = np.where(np.abs(scale - rounded) < 1e-9, rounded, scale)
    return _clamped_sum(place.initial, rate * scale + once)


def _clamped_sum(initial: float, flow: FloatArray) -> FloatArray:
    """phi_0 = initial, phi_k = clamp(phi_{k-1} + flow_k, 0, 1) (4.3): the one recursion of
    the chain. Between clamps it is a running sum (numpy's accumulate adds left to right, the
    same additions as the fluid place's step, so the same bits); stretches where the level
    sits at 1 (or 0) and the flow keeps it there are filled at once."""
    n = len(flow)
    out = np.empty(n)
    if n == 0:
        return out
    out[0] = level = initial
    i, block = 1, 256
    while i < n:
        j = min(n, i + block)
        f0 = flow[i]
        if (level == 1.0 and f0 >= 0.0) or (level == 0.0 and f0 <= 0.0):
            seg = flow[i:j]
            leave = seg < 0.0 if level == 1.0 else seg > 0.0
            k = int(np.argmax(leave)) if leave.any() else len(seg)
            out[i : i + k] = level
            i += k
            block = min(block * 2, 1 << 16) if k == len(seg) else block
            continue
        run = np.add.accumulate(np.concatenate(([level], flow[i:j])))[1:]
        outside = (run > 1.0) | (run < 0.0)
        if outside.any():
            k = int(np.argmax(outside))
            out[i : i + k] = run[:k]
            level = 1.0 if run[k] > 1.0 else 0.0
            out[i + k] = level
            i += k + 1
            block = max(64, block // 2)
        else:
            out[i:j] = run
            level = float(run[-1])
            i = j
            block = min(block * 2, 1 << 16)
    return out


def _sigmoid(wmax: float, gain: float, x: FloatArray) -> FloatArray:
    z = gain * x
    with np.errstate(over="ignore"):
        out = 2.0 * wmax / (1.0 + np.exp(z)) - wmax
    return np.where(z > 700.0, -wmax, out)


@dataclass(frozen=True, slots=True)
class Model:
    """A case study's model built once for many sessions: its fluid places, confidence model,
    control parameters and the kA, kB solved from c_thresh (5.24)."""

    places: Mapping[str, FluidPlace]
    confidence: ConfidenceModel
    params: ControlParams
    k: tuple[float, float]

    @classmethod
    def of(cls, case: CaseStudy) -> Model:
        """The model of ``case``."""
        params = case.role_change.params()
        return cls(
            places={name: case.fluid_place(name) for name in case.components},
            confidence=case.confidence_model(),
            params=params,
            k=params.k,
        )


def run_chain(case: CaseStudy | Model, signals: Signals) -> ChainResult:
    """The case study's model over a whole session of ``signals``."""
    m = case if isinstance(case, Model) else Model.of(case)
    t = np.asarray(signals.times, dtype=float)
    n = len(t)
    dt = np.diff(t)
    if n and np.any(dt <= 0):
        raise ValueError("tick times must increase")
    phi = {name: _fluid(place, signals) for name, place in m.places.items()}
    model = m.confidence
    crit = np.ones(n)
    for c in model.critical:
        crit = crit * phi[c]
    if model.weights:
        weighted = np.zeros(n)
        for comp, g in model.weights.items():
            weighted = weighted + g * phi[comp]
        C = (model.c_min + (1.0 - model.c_min) * weighted) * crit
    else:
        C = crit
    p = m.params
    kA, kB = m.k
    nc = p.n_c
    k = np.arange(n)
    c_start = np.maximum(k - nc + 1, 0)
    c_bar = _window_sum(C, c_start, k + 1) / (k - c_start + 1)
    cdot = np.diff(C) / dt  # cdot[j-1] belongs to sample j
    cddot = np.diff(cdot) / dt[1:]  # cddot[j-2] belongs to sample j
    # the last n_C - 1 first differences and n_C - 2 second differences, at most those so far
    d1_stop = np.maximum(k, 0)
    d1_start = np.maximum(d1_stop - (nc - 1), 0)
    s1 = _window_sum(cdot, d1_start, d1_stop)
    n1 = d1_stop - d1_start
    d2_stop = np.maximum(k - 1, 0)
    d2_start = np.maximum(d2_stop - (nc - 2), 0)
    s2 = _window_sum(cddot, d2_start, d2_stop)
    n2 = d2_stop - d2_start
    with np.errstate(divide="ignore", invalid="ignore"):
        c_dot_bar = np.where(n1 > 0, s1 / np.maximum(n1, 1), 0.0)
        c_ddot_bar = np.where(n2 > 0, s2 / np.maximum(n2, 1), 0.0)
    omega1 = _sigmoid(p.w1max, p.alpha, c_ddot_bar)
    omega2 = _sigmoid(p.w2max, p.beta, c_dot_bar)
    omega3 = kA * np.expm1(kB * c_bar) - p.w3max
    Omega = omega1 + omega2 + omega3
    robot = _dwell(Omega < 0.0, t, p.min_dwell)
    return ChainResult(
        t=t,
        phi=phi,
        C=C,
        C_bar=c_bar,
        C_dot_bar=c_dot_bar,
        C_ddot_bar=c_ddot_bar,
        omega1=omega1,
        omega2=omega2,
        omega3=omega3,
        Omega=Omega,
        robot=robot,
    )


def _dwell(wanted: BoolArray, t: FloatArray, min_dwell: float) -> BoolArray:
    """The decision under the minimum dwell (:class:`pcrc_nodes.core.model.control.MinimumDwell`):
    after a change, the next one waits ``min_dwell`` s of model time."""
    if min_dwell <= 0.0 or len(wanted) == 0:
        return wanted.copy()
    out = wanted.copy()
    want = wanted.tolist()
    times = t.tolist()
    decision = want[0]
    changed_at: float | None = None
    for i in range(1, len(want)):
        w = want[i]
        if w != decision and (
            changed_at is None or times[i] - changed_at >= min_dwell - _DWELL_EPS
        ):
            decision = w
            changed_at = times[i]
        out[i] = decision
    return out
