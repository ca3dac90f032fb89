"""The assist pipeline over a whole recording at once, ROS-free: the decisions a fresh
:class:`~pcrc_nodes.core.jexo.assist.AssistPipeline` fed the same inputs one message at a
time gives, bit for bit (a test pins it on every shipped Jexo bag), for a replay.

What the pipeline computes per tick from its inputs alone (the grip verdict, the fresh
confidence decision, the events heard, the distance to the nearest path) is computed for all
ticks with numpy, with the same float operations in the same order; only the rules' state
machine (:class:`~pcrc_nodes.core.jexo.assist.AssistRules`, the very one) runs tick by tick.
The per-message pipeline stays the reference and the live node's path.

Inputs are columns in one merged order: ``at`` is each message's position in it (what the
pipeline has received before a tick is what sits before it), ``t`` its model time (s).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.sensor import P_MAX
from pcrc_nodes.core.jexo.assist import (
    EPS_S,
    AssistParams,
    AssistRules,
    Decision,
    GripFault,
)
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.model.control import Authority

__all__ = ["Column", "Frames", "dead_sensor", "replay_decisions"]

I64 = NDArray[np.int64]


class Column(NamedTuple):
    """One input's messages in merged order: positions, model times (s) and values."""

    at: I64
    t: Sequence[float]
    values: Sequence[object]


class Frames(NamedTuple):
    """Grip frames in merged order: positions, model times (s) and the frames, one uint8 row
    of cells each."""

    at: I64
    t: Sequence[float]
    cells: NDArray[np.uint8]


def dead_sensor(budget_s: float, t: Sequence[float], cells: NDArray[np.uint8]) -> list[bool]:
    """:class:`~pcrc_nodes.core.grip.signal.SensorWatch`'s ``alive`` after each of these uint8
    frames, from a fresh watch: constant (every cell equal) or repeated frames for
    ``budget_s`` or longer make the sensor dead until a live frame."""
    n = len(cells)
    if not n:
        return []
    reason = np.where((cells == cells[:, :1]).all(axis=1), 1, 0)
    frozen = np.zeros(n, dtype=bool)
    frozen[1:] = (cells[1:] == cells[:-1]).all(axis=1)
    reason[(reason == 0) & frozen] = 2
    alive = [True] * n
    since: float | None = None
    last = 0
    for k in np.flatnonzero(reason).tolist():
        r = int(reason[k])
        if k == 0 or not reason[k - 1]:
            since, last = None, 0  # a live frame before it reset the watch
        if since is None or r != last:
            since = t[k] if since is None else since
            last = r
        alive[k] = t[k] - since < budget_s
    return alive


def _saturated_since(
    params: AssistParams, t: Sequence[float], cells: NDArray[np.uint8]
) -> list[float]:
    """GripHealth's saturation start after each frame (NaN: not saturated)."""
    many = (np.count_nonzero(cells >= P_MAX, axis=1) >= params.saturated_cells).tolist()
    out = [np.nan] * len(many)
    since: float | None = None
    for k, sat in enumerate(many):
        if sat:
            since = t[k] if since is None else since
            out[k] = since
        else:
            since = None
    return out


_FAULTS = (GripFault.OK, GripFault.NONE_YET, GripFault.STALE, GripFault.DEAD, GripFault.SATURATED)


def _faults(
    params: AssistParams,
    dead_budget_s: float,
    tick_at: I64,
    tick_t: NDArray[np.float64],
    frames: Frames,
) -> list[GripFault]:
    """GripHealth.fault at each tick."""
    last = np.searchsorted(frames.at, tick_at) - 1
    code = np.ones(len(tick_at), dtype=np.int64)  # NONE_YET
    seen = last >= 0
    if seen.any():
        ft = np.asarray(frames.t, dtype=np.float64)
        alive = np.asarray(dead_sensor(dead_budget_s, frames.t, frames.cells), dtype=bool)
        sat = np.asarray(_saturated_since(params, frames.t, frames.cells), dtype=np.float64)
        k = last[seen]
        t = tick_t[seen]
        c = np.zeros(len(k), dtype=np.int64)
        c[t - sat[k] >= params.saturated_s - EPS_S] = 4  # (False for NaN: not saturated)
        c[~alive[k]] = 3
        c[t - ft[k] >= params.stale_s - EPS_S] = 2
        code[seen] = c
    return [_FAULTS[c] for c in code.tolist()]


def _confidences(
    params: AssistParams, tick_at: I64, tick_t: NDArray[np.float64], decisions: Column
) -> list[Authority | None]:
    """AssistPipeline.confidence at each tick: the newest decision heard by then (stamped
    ``confidence_delay_s`` or more before it, received before it), if fresh."""
    n = len(tick_at)
    if not len(decisions.at):
        return [None] * n
    dt = np.asarray(decisions.t, dtype=np.float64)
    due = tick_t + EPS_S - params.confidence_delay_s
    heard = np.minimum(
        np.searchsorted(dt, due, side="right"), np.searchsorted(decisions.at, tick_at)
    )
    out: list[Authority | None] = [None] * n
    limit = params.arbiter_timeout_s + EPS_S
    vals = decisions.values
    t_list = tick_t.tolist()
    for i, h in enumerate(heard.tolist()):
        if h:
            v = vals[h - 1]
            if v is not None and not t_list[i] - decisions.t[h - 1] > limit:
                out[i] = v
    return out


def _heard(
    params: AssistParams, tick_at: I64, tick_t: NDArray[np.float64], reactions: Column
) -> dict[int, tuple[EventKind | None, ...]]:
    """The events the rules hear at each tick (by tick index; none for most): each at the
    first tick after it was received from ``decided + event_delay_s`` on."""
    heard: dict[int, list[EventKind | None]] = {}
    if not len(reactions.at):
        return {}
    reach = tick_t + EPS_S
    first = np.searchsorted(tick_at, reactions.at, side="right")
    for k0, decided, kind in zip(first.tolist(), reactions.t, reactions.values, strict=True):
        due = decided + params.event_delay_s
        k = max(k0, int(np.searchsorted(reach, due, side="left")))
        if k < len(tick_at):
            heard.setdefault(k, []).append(kind)  # type: ignore[arg-type]
    return {k: tuple(v) for k, v in heard.items()}


def replay_decisions(
    ticks: Column,
    nearest: Column,
    frames: Frames,
    reactions: Column,
    decisions: Column,
    params: AssistParams | None = None,
    dead_budget_s: float = 0.5,
) -> list[tuple[int, Decision]]:
    """(index in ``ticks``, decision) of each tick a fresh ``AssistPipeline(params,
    dead_budget_s)`` (default parameters when None) decides (a tick before the first laser pose decides nothing), fed in
    merged order: ``ticks`` the F_H samples (values unused), ``nearest`` each laser pose's
    |D| to the nearest path (``min`` of its distances, :func:`~pcrc_nodes.core.jexo.guidance.
    nearest_distances`), ``frames`` the grip frames, ``reactions`` each event's decision time and
    kind, ``decisions`` the confidence decisions (an ``Authority`` or None). The confidence
    stream is taken as clean throughout (``on_force``'s ``confidence_clean``), and the guide's
    path lock, which decides no authority, is left out."""
    params = params or AssistParams()
    rules = AssistRules(params)
    pose = np.searchsorted(nearest.at, ticks.at) - 1
    run = np.flatnonzero(pose >= 0)
    if not len(run):
        return []
    at = ticks.at[run]
    t = np.asarray(ticks.t, dtype=np.float64)[run]
    faults = _faults(params, dead_budget_s, at, t, frames)
    conf = _confidences(params, at, t, decisions)
    heard = _heard(params, at, t, reactions)
    near = nearest.values
    rules_tick = rules.tick
    out: list[tuple[int, Decision]] = []
    for k, (i, p, ti) in enumerate(zip(run.tolist(), pose[run].tolist(), t.tolist(), strict=True)):
        d = rules_tick(ti, faults[k], near[p], heard.get(k, ()), conf[k])
        out.append((i, d))
    return out
