"""Grip-reaction detection (thesis 3.3): large grip increases, and who caused them.

Streams: F_G, the tared TMMAS sum (50 Hz), and F_H, the load-cell force on the handlebar
(any rate). A grip onset is flagged when F_G climbs well above its recent baseline; the event is
decided ``decide_s`` later, once the peak is known and the handlebar force around the onset can
be inspected. If F_G rose first (by more than ``tie_s``), the robot misbehaved (reflexive
tightening, ~200 ms before F_H); if F_H rose first, the human initiated a change (F_G follows
~300 ms later). Time is given by the caller (message stamps); nothing reads a clock.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcrc_nodes.core.jexo.events import EventKind, TrueEvent
from pcrc_nodes.core.jexo.params import JexoParams

__all__ = [
    "DetectorConfig",
    "ReactionDetector",
    "ReactionEvent",
    "Recovery",
    "RecoverySummary",
    "Score",
    "SweepRow",
    "detect",
    "evaluate_sessions",
    "recover",
    "score",
    "summarise_recovery",
    "sweep",
]


@dataclass(frozen=True, slots=True)
class DetectorConfig:
    """Thresholds and windows (s) of the detector."""

    min_increase_pct: float = 100.0  # a "large" increase: peak over pre-event mean
    trigger_ratio: float = 1.8  # F_G above this multiple of the baseline flags an onset
    trigger_abs: float = 80.0  # ... and at least this far above it (tared sum units)
    baseline_s: tuple[float, float] = (2.0, 0.3)  # baseline window [t - 2.0, t - 0.3]
    onset_sigma: float = 3.0  # onset: last sample within baseline + 3 sigma (MAD) + 10 % rise
    decide_s: float = 1.2  # decide this long after the grip onset
    force_search_s: float = 0.8  # look for the F_H onset within +- this of the grip onset
    force_ref_s: tuple[float, float] = (1.2, 0.6)  # F_H reference: [t_G - 1.2, t_G - 0.6]
    force_rise_n: float = 8.0  # F_H onset: |F_H - reference| above this (N)
    refractory_s: float = 2.0  # no new onset this soon after the last
    tie_s: float = 0.0  # |lead| at or below this is unclassified


class ReactionEvent(NamedTuple):
    """One large grip increase and its classification."""

    t_grip: float  # s, grip onset
    t_force: float | None  # s, handlebar-force onset, None when none was found
    kind: EventKind | None  # None: no force onset near the grip onset (or a tie)
    lead_s: float | None  # t_force - t_grip: > 0 grip leads (unexpected), < 0 force leads
    increase_pct: float  # peak over pre-event mean, %
    baseline: float  # pre-event mean F_G
    peak: float  # peak F_G

    @property
    def t(self) -> float:
        """When the interaction changed: the earlier of the two onsets."""
        return self.t_grip if self.t_force is None else min(self.t_grip, self.t_force)


class ReactionDetector:
    """Streaming detector: push samples in time order, collect decided events."""

    def __init__(self, config: DetectorConfig = DetectorConfig(), horizon_s: float = 6.0) -> None:
        self.config = config
        self.horizon_s = horizon_s
        self._g: deque[tuple[float, float]] = deque()
        self._h: deque[tuple[float, float, float, float]] = deque()
        self._pending: list[float] = []
        self._last_onset = -np.inf

    def push_grip(self, t: float, f_g: float) -> list[ReactionEvent]:
        """Add one F_G sample; returns the events decided up to ``t``."""
        if self._g and t <= self._g[-1][0]:
            raise ValueError(f"grip stamps must increase: {t} after {self._g[-1][0]}")
        if not np.isfinite(f_g):
            raise ValueError(f"F_G is {f_g}")
        self._g.append((t, float(f_g)))
        self._trim(t)
        self._check_onset(t, float(f_g))
        return self._decide(t)

    def push_force(self, t: float, f_h: Sequence[float]) -> list[ReactionEvent]:
        """Add one F_H sample (x, y, z in N); returns the events decided up to ``t``."""
        if self._h and t <= self._h[-1][0]:
            raise ValueError(f"force stamps must increase: {t} after {self._h[-1][0]}")
        fx, fy, fz = (float(v) for v in f_h)
        if not all(np.isfinite((fx, fy, fz))):
            raise ValueError(f"F_H is {(fx, fy, fz)}")
        self._h.append((t, fx, fy, fz))
        self._trim(t)
        return self._decide(t)

    def flush(self) -> list[ReactionEvent]:
        """Decide every pending onset with the data at hand (end of a session)."""
        out = [e for e in (self._event(t0) for t0 in self._pending) if e is not None]
        self._pending.clear()
        return out

    # -- internals ----------------------------------------------------------------------------
    def _trim(self, t: float) -> None:
        while self._g and self._g[0][0] < t - self.horizon_s:
            self._g.popleft()
        while self._h and self._h[0][0] < t - self.horizon_s:
            self._h.popleft()

    def _grip(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        a = np.array(self._g, dtype=float).reshape(-1, 2)
        return a[:, 0], a[:, 1]

    def _check_onset(self, t: float, g: float) -> None:
        c = self.config
        if t - self._last_onset < c.refractory_s:
            return
        tg, fg = self._grip()
        base = fg[(tg >= t - c.baseline_s[0]) & (tg <= t - c.baseline_s[1])]
        if base.size < 5:
            return
        b = float(np.median(base))
        if g < b + c.trigger_abs or g < c.trigger_ratio * max(b, 1.0):
            return
        sigma = 1.4826 * float(np.median(np.abs(base - b))) + 1.0
        level = b + max(c.onset_sigma * sigma, 0.1 * (g - b))
        recent = np.flatnonzero((tg <= t) & (fg <= level))
        t0 = float(tg[recent[-1]]) if recent.size else t
        self._pending.append(t0)
        self._last_onset = t0

    def _decide(self, t: float) -> list[ReactionEvent]:
        # Decide once the grip is ``decide_s`` past the onset and the force stream has covered
        # the search window (streams may arrive out of step); a force stream lagging by more
        # than 2 s more is not waited for.
        c = self.config
        tg = self._g[-1][0] if self._g else -np.inf
        th = self._h[-1][0] if self._h else None
        ready = [
            t0
            for t0 in self._pending
            if tg >= t0 + c.decide_s
            and (th is None or th >= t0 + c.force_search_s or tg >= t0 + c.decide_s + 2.0)
        ]
        if not ready:
            return []
        self._pending = [t0 for t0 in self._pending if t0 not in ready]
        return [e for e in (self._event(t0) for t0 in ready) if e is not None]

    def _event(self, t0: float) -> ReactionEvent | None:
        c = self.config
        tg, fg = self._grip()
        pre = fg[(tg >= t0 - 1.0) & (tg < t0 - 0.05)]
        post = fg[(tg >= t0) & (tg <= t0 + c.decide_s)]
        if pre.size == 0 or post.size == 0:
            return None
        base = max(float(pre.mean()), 1.0)
        peak = float(post.max())
        pct = (peak - base) / base * 100.0
        if pct < c.min_increase_pct:
            return None
        t_force = self._force_onset(t0)
        if t_force is None:
            return ReactionEvent(t0, None, None, None, pct, base, peak)
        lead = t_force - t0
        kind = None
        if lead > c.tie_s:
            kind = EventKind.UNEXPECTED
        elif lead < -c.tie_s:
            kind = EventKind.HUMAN
        return ReactionEvent(t0, t_force, kind, lead, pct, base, peak)

    def _force_onset(self, t0: float) -> float | None:
        c = self.config
        if not self._h:
            return None
        h = np.array(self._h, dtype=float)
        th, f = h[:, 0], h[:, 1:]
        ref_rows = (th >= t0 - c.force_ref_s[0]) & (th <= t0 - c.force_ref_s[1])
        if not ref_rows.any():
            return None
        ref = f[ref_rows].mean(axis=0)
        dev = np.linalg.norm(f - ref, axis=1)
        window = np.flatnonzero((th >= t0 - c.force_search_s) & (th <= t0 + c.force_search_s))
        above = window[dev[window] > c.force_rise_n]
        if above.size == 0:
            return None
        first = int(above[0])
        # Walk back through the rise while the deviation stays above half the threshold.
        start = first
        while start > window[0] and dev[start - 1] > c.force_rise_n / 2.0:
            start -= 1
        return float(th[start])


def detect(
    t_grip: ArrayLike,
    f_g: ArrayLike,
    t_force: ArrayLike,
    f_h: ArrayLike,
    config: DetectorConfig = DetectorConfig(),
) -> list[ReactionEvent]:
    """Run the streaming detector over two recorded streams, merged in time order."""
    tg = np.asarray(t_grip, dtype=float)
    g = np.asarray(f_g, dtype=float)
    th = np.asarray(t_force, dtype=float)
    h = np.asarray(f_h, dtype=float).reshape(len(th), -1)
    if h.shape[1] == 2:
        h = np.hstack([h, np.zeros((len(h), 1))])
    det = ReactionDetector(config)
    out: list[ReactionEvent] = []
    i = j = 0
    while i < len(tg) or j < len(th):
        if j >= len(th) or (i < len(tg) and tg[i] <= th[j]):
            out += det.push_grip(float(tg[i]), float(g[i]))
            i += 1
        else:
            out += det.push_force(float(th[j]), h[j])
            j += 1
    return out + det.flush()


class Score(NamedTuple):
    """Detection and classification against ground truth."""

    n_true: int
    n_detected: int
    matched: int  # detections within the matching window of a true event
    correct: int  # matched and of the right kind
    precision: float  # correct / detected
    recall: float  # correct / true
    detection_precision: float  # matched / detected
    detection_recall: float  # matched / true
    lead_unexpected_ms: float  # mean lead of correctly classified unexpected events
    lead_human_ms: float  # mean lead (negative: F_H first) of human-initiated events


def _match(
    events: Iterable[ReactionEvent], truth: Iterable[TrueEvent], window: tuple[float, float]
) -> tuple[list[tuple[ReactionEvent, TrueEvent]], int, int]:
    """(detection, true event) pairs: each detection to the nearest unmatched true event
    starting within ``window`` of it; and the numbers of detections and true events."""
    det = sorted(events, key=lambda e: e.t)
    tru = sorted(truth, key=lambda e: e.t)
    used = [False] * len(tru)
    pairs = []
    for e in det:
        best, best_d = -1, np.inf
        for k, te in enumerate(tru):
            d = e.t - te.t
            if not used[k] and window[0] <= d <= window[1] and abs(d) < best_d:
                best, best_d = k, abs(d)
        if best >= 0:
            used[best] = True
            pairs.append((e, tru[best]))
    return pairs, len(det), len(tru)


def score(
    events: Iterable[ReactionEvent],
    truth: Iterable[TrueEvent],
    window: tuple[float, float] = (-0.3, 0.8),
) -> Score:
    """Match each detection to the nearest unmatched true event starting within ``window``."""
    pairs, nd, nt = _match(events, truth, window)
    matched = len(pairs)
    correct = 0
    leads: dict[EventKind, list[float]] = {EventKind.UNEXPECTED: [], EventKind.HUMAN: []}
    for e, te in pairs:
        if e.kind is te.kind:
            correct += 1
            if e.lead_s is not None:
                leads[e.kind].append(e.lead_s * 1e3)
    return Score(
        nt,
        nd,
        matched,
        correct,
        correct / nd if nd else 1.0,
        correct / nt if nt else 1.0,
        matched / nd if nd else 1.0,
        matched / nt if nt else 1.0,
        float(np.mean(leads[EventKind.UNEXPECTED]))
        if leads[EventKind.UNEXPECTED]
        else float("nan"),
        float(np.mean(leads[EventKind.HUMAN])) if leads[EventKind.HUMAN] else float("nan"),
    )


def evaluate_sessions(
    seeds: Iterable[int],
    duration: float = 60.0,
    kind: str = "mixed",
    config: DetectorConfig = DetectorConfig(),
    params: JexoParams | None = None,
) -> tuple[Score, list[ReactionEvent], list[TrueEvent]]:
    """Simulate seeded Jexo sessions (injected ``params``, default the ``thesis`` preset),
    detect, and score them all together.

    Sessions are laid end to end (each shifted by its index x (duration + 100 s)), so events
    of different sessions can never match each other.
    """
    from pcrc_nodes.core.jexo.plant import simulate

    found: list[ReactionEvent] = []
    truth: list[TrueEvent] = []
    for k, seed in enumerate(seeds):
        s = simulate(seed, duration=duration, kind=kind, params=params)
        off = k * (duration + 100.0)
        for e in detect(s.t_grip, s.f_g, s.t, s.f_h, config):
            tf = None if e.t_force is None else e.t_force + off
            found.append(e._replace(t_grip=e.t_grip + off, t_force=tf))
        truth += [
            te._replace(t=te.t + off, t_grip=te.t_grip + off, t_force=te.t_force + off)
            for te in s.events
        ]
    return score(found, truth), found, truth


class Recovery(NamedTuple):
    """One correctly classified event: what the simulator injected and what was recovered."""

    kind: EventKind
    injected_lead_s: float  # t_force - t_grip the simulator used
    recovered_lead_s: float | None  # the detector's, None without a force onset
    injected_pct: float  # the increase the simulator was given
    recovered_pct: float  # the detector's peak-over-baseline increase
    grip_onset_error_s: float  # detected minus injected grip onset
    force_onset_error_s: float | None  # detected minus injected F_H onset

    @property
    def lead_error_s(self) -> float | None:
        """Recovered minus injected lead."""
        if self.recovered_lead_s is None:
            return None
        return self.recovered_lead_s - self.injected_lead_s

    @property
    def pct_error(self) -> float:
        """Recovered minus injected increase, percentage points."""
        return self.recovered_pct - self.injected_pct


def recover(
    events: Iterable[ReactionEvent],
    truth: Iterable[TrueEvent],
    window: tuple[float, float] = (-0.3, 0.8),
) -> list[Recovery]:
    """Per-event errors of the matched, correctly classified events against the ground truth."""
    pairs, _, _ = _match(events, truth, window)
    out = []
    for e, te in pairs:
        if e.kind is not te.kind:
            continue
        out.append(
            Recovery(
                te.kind,
                te.lead_s,
                e.lead_s,
                te.increase_pct,
                e.increase_pct,
                e.t_grip - te.t_grip,
                None if e.t_force is None else e.t_force - te.t_force,
            )
        )
    return out


class RecoverySummary(NamedTuple):
    """Injected -> recovered over the events of one kind (means, ms and %)."""

    kind: EventKind
    n: int
    injected_lead_ms: float
    recovered_lead_ms: float
    lead_error_ms: float  # mean of recovered - injected
    lead_error_sd_ms: float
    lead_abs_error_ms: float  # mean |recovered - injected|
    injected_pct: float
    recovered_pct: float
    pct_error: float  # mean recovered - injected, percentage points
    pct_error_sd: float


def summarise_recovery(rows: Sequence[Recovery]) -> list[RecoverySummary]:
    """One summary per kind present in ``rows``."""
    out = []
    for k in EventKind:
        r = [x for x in rows if x.kind is k and x.lead_error_s is not None]
        if not r:
            continue
        le = np.array([x.lead_error_s for x in r], dtype=float) * 1e3
        pe = np.array([x.pct_error for x in r])
        out.append(
            RecoverySummary(
                k,
                len(r),
                float(np.mean(np.array([x.injected_lead_s for x in r], dtype=float))) * 1e3,
                float(np.mean(np.array([x.recovered_lead_s for x in r], dtype=float))) * 1e3,
                float(le.mean()),
                float(le.std()),
                float(np.abs(le).mean()),
                float(np.mean([x.injected_pct for x in r])),
                float(np.mean([x.recovered_pct for x in r])),
                float(pe.mean()),
                float(pe.std()),
            )
        )
    return out


class SweepRow(NamedTuple):
    """One injected setting of the sweep and what the detector recovered."""

    params: JexoParams
    score: Score
    summaries: tuple[RecoverySummary, ...]


def sweep(
    settings: Sequence[JexoParams],
    seeds: Sequence[int],
    duration: float = 60.0,
    config: DetectorConfig = DetectorConfig(),
    progress: Callable[[str], None] | None = None,
) -> list[SweepRow]:
    """Run the detector on mixed sessions under each injected setting."""
    rows = []
    for i, p in enumerate(settings):
        sc, found, truth = evaluate_sessions(seeds, duration, "mixed", config, p)
        rows.append(SweepRow(p, sc, tuple(summarise_recovery(recover(found, truth)))))
        if progress is not None:
            progress(f"setting {i + 1}/{len(settings)}")
    return rows
