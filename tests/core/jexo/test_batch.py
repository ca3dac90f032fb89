"""The assist pipeline over a whole recording at once gives, decision for decision, what the
pipeline fed one message at a time gives, on streams that reach every rule (A1-A4)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pcrc_nodes.core.grip.signal import SensorWatch
from pcrc_nodes.core.jexo.assist import AssistParams, AssistPipeline
from pcrc_nodes.core.jexo.batch import Column, Frames, dead_sensor, replay_decisions
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.model.control import Authority

_NS = 1_000_000_000
P = AssistParams(recover_s=0.5, resume_settle_s=0.2, human_hold_s=0.3, unexpected_hold_s=0.6)


def _frame(rng: np.random.Generator, kind: str, last: np.ndarray) -> np.ndarray:
    if kind == "constant":
        return np.zeros(160, dtype=np.uint8)
    if kind == "frozen":
        return last
    f = rng.integers(0, 60, 160).astype(np.uint8)
    if kind == "saturated":
        f[:45] = 127
    return f


def _stream(seed: int) -> list[tuple[int, str, Any]]:
    """12 s of merged inputs: F_H at 100 Hz, poses (from 0.3 s), frames at 50 Hz that turn
    constant, frozen, saturated or stop for a while, reactions and confidence decisions."""
    rng = np.random.default_rng(seed)
    t0 = 1_797_307_158_422_970_090 + seed  # stamps as large as the recordings'
    spells = {int(a * 50): k for a, k in ((2.0, "constant"), (4.0, "frozen"), (6.0, "saturated"))}
    out: list[tuple[int, str, Any]] = []
    kind, until, last = "live", -1, np.zeros(160, dtype=np.uint8)
    for k in range(1200):
        s = t0 + k * 10_000_000
        if k % 2 == 0 and not 800 <= k < 830:  # frames stop for 0.3 s at 8 s
            j = k // 2
            if j in spells:
                kind, until = spells[j], j + int(rng.integers(30, 45))  # 0.6-0.9 s
            elif j >= until:
                kind = "live"
            last = _frame(rng, kind, last)
            out.append((s, "frame", last))
        if rng.random() < 0.012:
            out.append(
                (
                    s - int(rng.integers(0, 40_000_000)),
                    "reaction",
                    rng.choice([EventKind.UNEXPECTED, EventKind.HUMAN, None]),
                )
            )
        if k % 5 == 0 and not 300 <= k < 400:  # the arbiter stops for 1 s at 3 s
            choice = rng.choice([Authority.ROBOT, Authority.ROBOT, Authority.HUMAN, None])
            out.append((s, "decision", choice))
        if k >= 30:
            far = 0.2 if 500 <= k < 540 else 0.0
            x, y = 0.5 + 0.01 * rng.standard_normal(), far + 0.01 * rng.standard_normal()
            out.append((s, "pose", (x, y)))
        out.append((s, "force", None))
    order = {"frame": 1, "reaction": 2, "decision": 3, "pose": 4, "force": 5}
    out.sort(key=lambda e: (e[0], order[e[1]]))
    return out


def _per_message(events: list[tuple[int, str, Any]]) -> list[tuple[int, Any]]:
    pipe = AssistPipeline(P)
    out, n = [], 0
    for s, what, v in events:
        t = s / _NS
        if what == "frame":
            pipe.on_frame(t, v.reshape(10, 16))
        elif what == "reaction":
            pipe.on_reaction(v, t)
        elif what == "decision":
            pipe.on_confidence(t, v)
        elif what == "pose":
            pipe.on_pose(*v)
        else:
            tick = pipe.on_force(t, (0.0, 0.0, 0.0))
            if tick is not None:
                out.append((n, tick.decision))
            n += 1
    return out


def _batch(events: list[tuple[int, str, Any]]) -> list[tuple[int, Any]]:
    cols: dict[str, tuple[list[int], list[float], list[Any]]] = {}
    for i, (s, what, v) in enumerate(events):
        c = cols.setdefault(what, ([], [], []))
        c[0].append(i)
        c[1].append(s / _NS)
        c[2].append(v)
    lines = AssistPipeline().guide.lines

    def col(what: str, values: list[Any] | None = None) -> Column:
        at, t, v = cols.get(what, ([], [], []))
        return Column(np.array(at, dtype=np.int64), t, v if values is None else values)

    poses = cols["pose"][2]
    near = [min(line.distance(x, y) for line in lines) for x, y in poses]
    at, t, frames = cols["frame"]
    return replay_decisions(
        col("force"),
        col("pose", near),
        Frames(np.array(at, dtype=np.int64), t, np.stack(frames)),
        col("reaction"),
        col("decision"),
        P,
    )


@pytest.mark.parametrize("seed", range(6))
def test_batch_gives_the_per_message_decisions(seed: int) -> None:
    """Every tick's decision (authority, state, reason, changed) equal, and the stream reached
    A1-A4's outcomes."""
    events = _stream(seed)
    want = _per_message(events)
    assert _batch(events) == want
    reasons = {d.reason for _, d in want}
    assert reasons >= {"A4: grip input dead", "A4: grip input stale", "A4: grip input saturated"}
    assert any(r.startswith("A1: resume") for r in reasons)
    assert reasons & {"A3: unexpected event", "A2: human-started change"}


def test_dead_sensor_is_the_watch_frame_by_frame() -> None:
    """``dead_sensor`` gives SensorWatch's ``alive`` after each frame: constant, frozen and
    mixed runs, shorter and longer than the budget."""
    rng = np.random.default_rng(7)
    frames, t = [], []
    last = np.zeros(160, dtype=np.uint8)
    for k in range(600):
        kind = ["live", "constant", "frozen", "live", "frozen", "constant"][(k // 37) % 6]
        last = _frame(rng, kind, last)
        frames.append(last)
        t.append(k * 0.02)
    watch = SensorWatch(0.5)
    want = [watch.update(tk, f).alive for tk, f in zip(t, frames, strict=True)]
    assert dead_sensor(0.5, t, np.stack(frames)) == want
    assert not all(want)


def test_no_pose_no_decision() -> None:
    """Ticks before the first laser pose decide nothing, as ``on_force`` returns None."""
    events = [e for e in _stream(1) if e[1] != "pose"]
    assert _per_message(events) == []
    empty = Column(np.zeros(0, dtype=np.int64), [], [])
    ticks = Column(np.arange(3, dtype=np.int64), [0.0, 0.01, 0.02], [None] * 3)
    frames = Frames(np.zeros(0, dtype=np.int64), [], np.zeros((0, 160), dtype=np.uint8))
    assert replay_decisions(ticks, empty, frames, empty, empty) == []
