"""Labelled orientation data from recorded ``grip/frame`` messages and a labels CSV (the bag
is read by :mod:`pcrc_nodes.bags.grip`).

Labels CSV (UTF-8, header required, ``#`` starts a comment line)::

    start_s,end_s,position,grasp,subject,set
    2.0,6.0,5,1,1,LF
    8.5,12.0,9,2,1,LR

* ``start_s``, ``end_s`` -- seconds from the first frame's header stamp in the bag; a frame
  belongs to a row when ``start_s <= t < end_s``; rows must not overlap;
* ``position`` -- the mark 1..17 the hand is on (for LR, the mark nearest the hand's marker);
* ``grasp`` -- an integer id of the grasp (one id per regrasp);
* ``subject`` -- an integer id of the subject;
* ``set`` -- optional: ``LF`` (aligned, for training) or ``LR`` (random, for testing), on every
  row or on none (an empty column is none).

Frames outside every row (reaching for the bar, releasing it) are left out. The result is the
``.npz`` schema of :mod:`pcrc_nodes.core.grip.data`.
"""

from __future__ import annotations

import csv
import itertools
from collections.abc import Iterable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.data import LF, LR
from pcrc_nodes.core.grip.dataset import OrientationSet
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.sensor import COLS, N_POSITIONS, P_MAX, ROWS

__all__ = ["Extracted", "LabelRow", "accept_frames", "extract", "read_labels", "suggest_ranges"]

_COLUMNS = ("start_s", "end_s", "position", "grasp", "subject")


class LabelRow(NamedTuple):
    """One labelled time range."""

    start_s: float
    end_s: float
    position: int
    grasp: int
    subject: int
    set_: int | None  # LF, LR or None
    line: int  # in the CSV, for messages


class Extracted(NamedTuple):
    """Labelled frames, the set of each (None without a ``set`` column), and what was left out."""

    data: OrientationSet
    set_: NDArray[np.int64] | None
    frames_in_bag: int
    rejected: dict[str, int]  # malformed frames by reason
    per_row: tuple[int, ...]  # frames found for each label row


#: the largest grasp / subject / position number a labels CSV may hold
_MAX_LABEL_INT = 2**31 - 1


def read_labels(path: str | Path) -> list[LabelRow]:
    """Parse a labels CSV; DataError names the file, line and column of any problem."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise DataError(f"{p}: cannot read labels ({e})") from None
    numbered = [(i, ln) for i, ln in enumerate(text.splitlines(), 1) if ln.strip()]
    numbered = [(i, ln) for i, ln in numbered if not ln.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{p}: empty labels file (header {','.join(_COLUMNS)}[,set] expected)")
    reader = csv.reader([ln for _, ln in numbered])
    header = [h.strip() for h in next(reader)]
    missing = [c for c in _COLUMNS if c not in header]
    if missing:
        raise DataError(
            f"{p}:{numbered[0][0]}: missing column(s) {', '.join(missing)}; header must hold"
            f" {','.join(_COLUMNS)}[,set]"
        )
    col = {h: k for k, h in enumerate(header)}
    rows: list[LabelRow] = []
    for (line, _), cells in zip(numbered[1:], reader, strict=True):
        if len(cells) != len(header):
            raise DataError(f"{p}:{line}: {len(cells)} fields, header has {len(header)}")

        def num(name: str, line: int = line, cells: list[str] = cells) -> float:
            raw = cells[col[name]].strip()
            shown = raw if len(raw) <= 40 else f"{raw[:40]}... ({len(raw)} characters)"
            try:
                v = float(raw)
            except ValueError:
                raise DataError(f"{p}:{line}: {name} = {shown!r} is not a number") from None
            if not np.isfinite(v):
                raise DataError(f"{p}:{line}: {name} = {shown!r} is not finite")
            return v

        def integer(name: str, line: int = line) -> int:
            v = num(name)
            if v != int(v):
                raise DataError(f"{p}:{line}: {name} = {v:g} must be an integer")
            if abs(v) > _MAX_LABEL_INT:  # stored in int32/int64 arrays: checked before
                raise DataError(f"{p}:{line}: {name} = {v:g} is out of range (|n| <= 2^31-1)")
            return int(v)

        start, end = num("start_s"), num("end_s")
        if not 0 <= start < end:
            raise DataError(f"{p}:{line}: need 0 <= start_s < end_s, got {start:g}, {end:g}")
        pos = integer("position")
        if not 1 <= pos <= N_POSITIONS:
            raise DataError(f"{p}:{line}: position = {pos} must be a mark 1..17")
        set_: int | None = None
        if "set" in col and cells[col["set"]].strip():
            raw = cells[col["set"]].strip().upper()
            codes = {"LF": LF, "LR": LR, "1": LF, "2": LR}
            if raw not in codes:
                raise DataError(f"{p}:{line}: set = {raw!r}, expected LF or LR (or empty)")
            set_ = codes[raw]
        rows.append(LabelRow(start, end, pos, integer("grasp"), integer("subject"), set_, line))
    if not rows:
        raise DataError(f"{p}: no label rows after the header")
    given = [r for r in rows if r.set_ is not None]
    if given and len(given) != len(rows):
        blank = next(r.line for r in rows if r.set_ is None)
        raise DataError(f"{p}:{blank}: set is empty here but given on other lines: all or none")
    ordered = sorted(rows, key=lambda r: r.start_s)
    for a, b in itertools.pairwise(ordered):
        if b.start_s < a.end_s:
            raise DataError(
                f"{p}:{b.line}: range {b.start_s:g}..{b.end_s:g} s overlaps line {a.line}"
                f" ({a.start_s:g}..{a.end_s:g} s)"
            )
    return rows


def accept_frames(
    where: str, topic: str, messages: Iterable[Any]
) -> tuple[NDArray[np.int64], NDArray[np.uint8], dict[str, int]]:
    """(header stamps ns, frames (n, 10, 16), rejected by reason) of ``Image`` messages in
    recorded order: mono8 10 x 16 frames within range, with increasing positive stamps;
    ``where`` and ``topic`` name the source in the error when none is left."""
    stamps: list[int] = []
    frames: list[NDArray[np.uint8]] = []
    rejected: dict[str, int] = {}

    def reject(reason: str) -> None:
        rejected[reason] = rejected.get(reason, 0) + 1

    for msg in messages:
        if msg.encoding != "mono8":
            reject("bad_encoding")
            continue
        if (msg.height, msg.width) != (ROWS, COLS) or len(msg.data) != ROWS * COLS:
            reject("bad_shape")
            continue
        f = np.asarray(msg.data, dtype=np.uint8).reshape(ROWS, COLS)
        if int(f.max()) > P_MAX:
            reject("out_of_range")
            continue
        ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        if ns <= 0 or (stamps and ns <= stamps[-1]):
            reject("bad_stamp")
            continue
        stamps.append(ns)
        frames.append(f.copy())
    if not frames:
        raise DataError(f"{where}: no valid frames on {topic} (rejected: {rejected or 'none'})")
    return np.asarray(stamps, dtype=np.int64), np.stack(frames), rejected


def extract(
    stamps: NDArray[np.int64],
    frames: NDArray[np.uint8],
    rejected: dict[str, int],
    labels: str | Path,
) -> Extracted:
    """Cut the labelled ``frames`` (header ``stamps``; ``rejected``: what
    :func:`accept_frames` left out) by the time ranges of ``labels``."""
    rows = read_labels(labels)
    t = (stamps - stamps[0]) * 1e-9
    xs, ys, gs, ss, sets, counts = [], [], [], [], [], []
    for r in rows:
        idx = np.flatnonzero((t >= r.start_s) & (t < r.end_s))
        counts.append(int(idx.size))
        xs.append(frames[idx].reshape(-1, ROWS * COLS))
        ys.append(np.full(idx.size, r.position))
        gs.append(np.full(idx.size, r.grasp))
        ss.append(np.full(idx.size, r.subject))
        sets.append(np.full(idx.size, r.set_ or 0))
    empty = [r.line for r, c in zip(rows, counts, strict=True) if c == 0]
    if empty:
        raise DataError(
            f"{labels}: no frames in the range of line(s) {', '.join(map(str, empty))}"
            f" (the bag's frames span 0..{t[-1]:.2f} s)"
        )
    y = np.concatenate(ys).astype(np.int64)
    data = OrientationSet(
        np.concatenate(xs).astype(np.uint8),
        y,
        (y - 1).astype(np.float64),
        np.concatenate(gs).astype(np.int64),
        np.concatenate(ss).astype(np.int64),
    )
    has_set = [r.set_ is not None for r in rows]
    set_arr = np.concatenate(sets).astype(np.int64) if all(has_set) else None
    return Extracted(data, set_arr, len(frames), rejected, tuple(counts))


def suggest_ranges(
    stamps: NDArray[np.int64],
    frames: NDArray[np.uint8],
    min_s: float = 0.5,
    trim_s: float = 0.0,
    on_sum: float = 250.0,
    on_cells: int = 0,
    max_gap: int = 2,
) -> list[tuple[float, float]]:
    """Time ranges (s from the first frame) in which the bar is loaded, to start a labels CSV.

    The tare is the mean sum of the 10 % lowest-sum frames (the bar unloaded). A frame is loaded
    when its tared sum reaches ``on_sum`` (and, if ``on_cells`` > 0, that many cells exceed 25:
    off by default, since a broad, soft grasp can stay under 25 everywhere);
    runs of loaded frames with gaps of at most ``max_gap`` frames form one grasp, from its first
    loaded frame to just after its last. ``trim_s`` is cut from each end (the onset and release),
    and ranges shorter than ``min_s`` are dropped."""
    from pcrc_nodes.core.grip.sensor import GRASP_LEVEL

    flat = frames.reshape(len(frames), -1)
    sums = flat.sum(axis=1).astype(np.float64)
    tare = float(np.sort(sums)[: max(1, len(sums) // 10)].mean())
    loaded = ((sums - tare) >= on_sum) & ((flat > GRASP_LEVEL).sum(axis=1) >= on_cells)
    t = (stamps - stamps[0]) * 1e-9
    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.02
    idx = np.flatnonzero(loaded)
    out: list[tuple[float, float]] = []
    if idx.size:
        breaks = np.flatnonzero(np.diff(idx) > max_gap + 1)
        starts = np.concatenate([[idx[0]], idx[breaks + 1]])
        ends = np.concatenate([idx[breaks], [idx[-1]]])
        for a, b in zip(starts, ends, strict=True):
            lo, hi = float(t[a]) + trim_s, float(t[b]) + period / 2 - trim_s
            if hi - lo >= min_s:
                out.append((lo - period / 2 if trim_s == 0 else lo, hi))
    return out
