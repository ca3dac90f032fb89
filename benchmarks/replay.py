"""Offline replay throughput of every shipped bag through the core, as a multiple of real
time, split into bag decoding, observation extraction and model time; a cProfile of one
ANBOT bag says where the time goes."""

from __future__ import annotations

import cProfile
import io
import pstats
import time
from pathlib import Path
from typing import Any

from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "replay"
GOAL_X = 200.0
_NS = 1_000_000_000


def _keys(level: Level) -> list[str]:
    from pcrc_nodes.bags.scenarios import BAGS

    keys = sorted(p.name[: -len(".expect.yaml")] for p in BAGS.glob("*.expect.yaml"))
    if level is Level.SMOKE:
        return [k for k in ("maze_expert",) if k in keys] or keys[:1]
    if level is Level.QUICK:  # one of each cell kind
        pick: list[str] = [
            k for k in ("anbot_exp1", "anbot_normal", "hoist_normal", "maze_expert") if k in keys
        ]
        return pick or keys[:2]
    return keys


def replay_once(key: str) -> dict[str, float]:
    """Seconds of decoding, extraction and model for bag ``key``, and its duration."""
    from pcrc_nodes.bags.expect import load_expectations
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.bags.replay import replay_signals
    from pcrc_nodes.bags.scenarios import BAGS
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.core.model.pipeline import Pipeline
    from pcrc_nodes.launch.cell import ROOT

    expected = load_expectations(BAGS / f"{key}.expect.yaml")
    case = load_case_study(ROOT / expected["case_study"])
    t0 = time.perf_counter()
    bag = read_bag(BAGS / key)
    t1 = time.perf_counter()
    times, rows = replay_signals(bag, case)
    t2 = time.perf_counter()
    pipe = Pipeline(case)
    for t, row in zip(times, rows, strict=True):
        pipe.step(t, row)
    t3 = time.perf_counter()
    span = (times[-1] - times[0] + case.role_change.t_step) if times else 0.0
    duration = max(span, bag.duration_ns / _NS)
    return {
        "decode_s": t1 - t0,
        "extract_s": t2 - t1,
        "model_s": t3 - t2,
        "duration_s": duration,
        "ticks": float(len(times)),
        "messages": float(bag.message_count),
    }


def profile(key: str, top: int = 12) -> dict[str, list[dict[str, Any]]]:
    """The ``top`` functions by own time, and pcrc's own functions by cumulative time, when
    replaying ``key``."""
    prof = cProfile.Profile()
    prof.enable()
    replay_once(key)
    prof.disable()
    st = pstats.Stats(prof, stream=io.StringIO())
    total = sum(v[2] for v in st.stats.values())  # type: ignore[attr-defined]
    rows = []
    for (file, line, fn), (_cc, nc, tt, ct, _callers) in st.stats.items():  # type: ignore[attr-defined]
        rows.append(
            {
                "function": f"{'/'.join(Path(file).parts[-3:])}:{line}({fn})",
                "calls": nc,
                "own_s": tt,
                "cum_s": ct,
                "own_share": tt / total if total else 0.0,
            }
        )
    own = sorted(rows, key=lambda r: r["own_s"], reverse=True)[:top]
    cum = sorted(
        (r for r in rows if "pcrc_nodes/" in r["function"]), key=lambda r: r["cum_s"], reverse=True
    )[:top]
    return {"total_s": [{"seconds": total}], "by_own_time": own, "pcrc_by_cumulative": cum}


def run(level: Level, command: str, notes: dict[str, Any] | None = None) -> list[Row]:
    """One row per bag, plus the profile in ``notes``."""
    out: list[Row] = []
    for key in _keys(level):
        r = replay_once(key)
        total = r["decode_s"] + r["extract_s"] + r["model_s"]
        x = r["duration_s"] / total if total else float("nan")
        out.append(
            Row(
                name=f"replay {key}",
                values={
                    "x_realtime": x,
                    "decode_s": r["decode_s"],
                    "extract_s": r["extract_s"],
                    "model_s": r["model_s"],
                    "duration_s": r["duration_s"],
                    "x_realtime_without_decode": r["duration_s"] / (total - r["decode_s"]),
                    "messages": r["messages"],
                },
                unit="x real time",
                goal=f">= {GOAL_X:g}x",
                met=x >= GOAL_X,
                command=command,
                note="read_bag (rosbags decode) + replay_signals (extractors, tick grid)"
                " + Pipeline.step",
            )
        )
    if notes is not None and level is not Level.SMOKE:
        key = pick(level, "", "anbot_exp1", "anbot_normal")
        notes[f"replay_profile_{key}"] = profile(key)
    return out
