"""The exoskeleton cell closed in one process: live detection scored against the injected
events, and the sensitivity of detection to the injected latencies.

``python -m benchmarks.jexo_eval [--seeds N] [--sweep]``. Everything here is a simulator run:
the latencies are *injected* (``JexoParams``) and the detector's output is scored against
them ("injected -> recovered"); nothing is a finding about people.
"""

from __future__ import annotations

import argparse
import time
from typing import Literal

import numpy as np

from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.params import JexoParams, preset
from pcrc_nodes.core.jexo.session import SessionLog, outcomes, run_session, summarise

__all__ = ["confusion", "main", "score_table", "sweep_rows"]


def _fmt(x: float, nd: int = 2) -> str:
    return "–" if not np.isfinite(x) else f"{x:.{nd}f}"


def score_table(logs: list[SessionLog], label: str) -> list[str]:
    """Markdown rows: precision / recall / handover per kind."""
    out = []
    for s in summarise(logs):
        out.append(
            f"| {label} | {s.kind.value} | {s.n_true} | {_fmt(s.precision)} | {_fmt(s.recall)}"
            f" | {_fmt(s.handover_p50_s)} / {_fmt(s.handover_p99_s)} | {_fmt(s.opposing_max_n, 1)}"
            f" | {s.pushes_after_max} |"
        )
    return out


def sweep_rows(
    field: Literal["reflex_s", "follow_s"],
    values: list[float],
    seeds: list[int],
    duration: float,
    kind: EventKind,
) -> list[tuple[float, float, float, int, int, float, float]]:
    """(injected mean s, recall unexpected, recall human, n unexpected, n human, mean
    injected lead t_force - t_grip of the correct detections of ``kind``, their median
    |recovered - injected| lead) per value."""
    base = preset("thesis")
    rows = []
    for v in values:
        timing = (v, getattr(base, field)[1])  # the mean swept, the preset's sd kept
        p: JexoParams = (
            base._replace(reflex_s=timing)
            if field == "reflex_s"
            else base._replace(follow_s=timing)
        )
        logs = [run_session("mixed", s, duration, params=p) for s in seeds]
        rec = dict.fromkeys(EventKind, (0, 0))
        inj: list[float] = []
        err: list[float] = []
        for lg in logs:
            for o in outcomes(lg):
                n, c = rec[o.truth.kind]
                ok = o.detected is o.truth.kind
                rec[o.truth.kind] = (n + 1, c + int(ok))
                if ok and o.lead_s is not None and o.truth.kind is kind:
                    inj.append(o.truth.lead_s)
                    err.append(abs(o.lead_s - o.truth.lead_s))
        nu, cu = rec[EventKind.UNEXPECTED]
        nh, ch = rec[EventKind.HUMAN]
        nan = float("nan")
        rows.append(
            (
                v,
                cu / nu if nu else nan,
                ch / nh if nh else nan,
                nu,
                nh,
                float(np.mean(inj)) if inj else nan,
                float(np.median(err)) if err else nan,
            )
        )
    return rows


def confusion(logs: list[SessionLog]) -> str:
    """Injected kind -> detected kind (missed: no detection matched) counts, one line."""
    counts: dict[tuple[str, str], int] = {}
    for lg in logs:
        for o in outcomes(lg):
            got = (
                "missed" if not o.matched else (o.detected.value if o.detected else "unclassified")
            )
            key = (o.truth.kind.value, got)
            counts[key] = counts.get(key, 0) + 1
    return "; ".join(f"{a} -> {b}: {n}" for (a, b), n in sorted(counts.items()))


def _print_sweep(
    field: Literal["reflex_s", "follow_s"],
    what: str,
    kind_label: str,
    values: list[float],
    seeds: list[int],
    kind: EventKind,
) -> None:
    """One sensitivity table: injected value -> recall per kind, injected -> recovered lead."""
    print()
    print(
        f"| injected {field} ({what}) | recall unexpected |"
        f" recall human | events (u / h) | {kind_label}: injected lead -> recovery error (s) |"
    )
    print("|---|---|---|---|---|")
    for v, ru, rh, nu, nh, li, le in sweep_rows(field, values, seeds, 60.0, kind):
        print(f"| {v:.2f} | {_fmt(ru)} | {_fmt(rh)} | {nu} / {nh} | {li:+.3f} -> {le:.3f} |")


def main(argv: list[str] | None = None) -> int:
    """Print the tables (markdown)."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=8, help="60 s mixed sessions per run")
    ap.add_argument("--sweep", action="store_true", help="also sweep the injected latencies")
    ap.add_argument("--sweep-seeds", type=int, default=4)
    ap.add_argument("--confusion", action="store_true", help="injected kind -> detected kind")
    a = ap.parse_args(argv)
    t0 = time.monotonic()
    seeds = list(range(100, 100 + a.seeds))
    gated = [run_session("mixed", s, 60.0) for s in seeds]
    free = [run_session("mixed", s, 60.0, gated=False) for s in seeds]
    print(
        "| run | kind | events | precision | recall | handover p50 / p99 (s) |"
        " max push against F_R (N) | F_R ticks after report |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for line in score_table(gated, "cell (gated)") + score_table(free, "no cell (always guided)"):
        print(line)
    if a.confusion:
        print()
        print(confusion(gated))
    if a.sweep:
        sw = list(range(200, 200 + a.sweep_seeds))
        _print_sweep(
            "reflex_s",
            "disturbance -> grip; push at 0.35",
            "unexpected",
            [0.05, 0.13, 0.25, 0.30, 0.35, 0.45],
            sw,
            EventKind.UNEXPECTED,
        )
        _print_sweep(
            "follow_s",
            "push -> grip on a path change",
            "human-started",
            [0.0, 0.1, 0.3, 0.5, 0.7, 1.0],
            sw,
            EventKind.HUMAN,
        )
    print(f"\n({time.monotonic() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
