"""Offline replay throughput of every shipped bag through the core, as a multiple of real
time, split into bag reading, observation extraction and model time, for the fast path
(CDR fields straight from the bytes, only the driver samples some tick holds) and, in the same
run, the full path (rosbags builds every message, every sample is extracted), which gives the
same ticks; a cProfile of one ANBOT bag's fast replay says where the time goes."""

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
GOAL_X = 1000.0  # every bag at least 1000x real time (issue 23)
_NS = 1_000_000_000


def _keys(level: Level) -> list[str]:
    from pcrc_nodes.bags.scenarios import BAGS

    keys = sorted(p.name[: -len(".expect.yaml")] for p in BAGS.glob("*.expect.yaml"))
    if level is Level.SMOKE:
        return [k for k in ("maze_expert",) if k in keys] or keys[:1]
    if level is Level.QUICK:  # one of each cell kind
        chosen = ("anbot_exp1", "anbot_normal", "hoist_normal", "maze_expert", "jexo_guided")
        pick: list[str] = [k for k in chosen if k in keys]
        return pick or keys[:2]
    return keys


def _is_jexo(key: str) -> bool:
    from pcrc_nodes import cell_kinds

    return cell_kinds.for_scenario(key) is cell_kinds.JEXO


def replay_once(key: str, *, fast: bool = True) -> dict[str, float]:
    """Seconds of reading, extraction and model for bag ``key``, and its duration."""
    if _is_jexo(key):
        return _replay_jexo(key)
    from pcrc_nodes.bags.expect import load_expectations
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.bags.replay import replay_signals
    from pcrc_nodes.bags.scenarios import BAGS
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.core.model.pipeline import Pipeline
    from pcrc_nodes.launch.cell import ROOT

    expected = load_expectations(BAGS / f"{key}.expect.yaml")
    case = load_case_study(ROOT / expected["case_study"])
    c0 = time.process_time()
    t0 = time.perf_counter()
    bag = read_bag(BAGS / key, outputs=False, decoder="fast" if fast else "full")
    t1 = time.perf_counter()
    times, rows = replay_signals(bag, case, held_only=fast)
    t2 = time.perf_counter()
    pipe = Pipeline(case)
    for t, row in zip(times, rows, strict=True):
        pipe.step(t, row)
    t3 = time.perf_counter()
    c3 = time.process_time()
    span = (times[-1] - times[0] + case.role_change.t_step) if times else 0.0
    duration = max(span, bag.duration_ns / _NS)
    return {
        "decode_s": t1 - t0,
        "extract_s": t2 - t1,
        "model_s": t3 - t2,
        "cpu_s": c3 - c0,
        "duration_s": duration,
        "ticks": float(len(times)),
        "messages": float(bag.message_count),
    }


def _replay_jexo(key: str) -> dict[str, float]:
    """A Jexo bag through its own replay (`pcrc_nodes.bags.jexo`): the inputs read from the
    CDR bytes through the assist node's checks (``decode_s``), then fed to the assist pipeline (``model_s``); the duration is
    the span of the replayed force samples."""
    from pcrc_nodes.bags.jexo import read_inputs, run_batch
    from pcrc_nodes.bags.scenarios import BAGS

    c0 = time.process_time()
    t0 = time.perf_counter()
    events = read_inputs(BAGS / key).events
    t1 = time.perf_counter()
    s = run_batch(events)
    t2 = time.perf_counter()
    c2 = time.process_time()
    ts = s["t"]
    return {
        "decode_s": t1 - t0,
        "extract_s": 0.0,
        "model_s": t2 - t1,
        "cpu_s": c2 - c0,
        "duration_s": (ts[-1] - ts[0]) if ts else 0.0,
        "ticks": float(len(ts)),
        "messages": float(len(events)),
    }


def _jexo_per_message(key: str, repeats: int) -> float:
    """Seconds of the per-message reference (``run_inputs``, what ``run_batch`` is pinned to)
    on Jexo bag ``key``'s inputs, the quickest of ``repeats``."""
    from pcrc_nodes.bags.jexo import read_inputs, run_inputs
    from pcrc_nodes.bags.scenarios import BAGS

    events = read_inputs(BAGS / key).events
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_inputs(events)
        best = min(best, time.perf_counter() - t0)
    return best


def _replay_jexo_full(key: str) -> float:
    """Seconds of the rosbags path's replay of Jexo bag ``key`` (the reference)."""
    from pcrc_nodes.bags.jexo import replay_series
    from pcrc_nodes.bags.scenarios import BAGS

    t0 = time.perf_counter()
    replay_series(BAGS / key, decoder="full")
    return time.perf_counter() - t0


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


def _best(key: str, fast: bool, repeats: int) -> dict[str, float]:
    """The quickest of ``repeats`` replays (the machine is shared: the minimum is the cost,
    the rest is other load)."""
    runs = [replay_once(key, fast=fast) for _ in range(repeats)]
    return min(runs, key=lambda r: r["decode_s"] + r["extract_s"] + r["model_s"])


def run(level: Level, command: str, notes: dict[str, Any] | None = None) -> list[Row]:
    """One row per bag (fast path, with the full path's figures of the same run beside it),
    plus the profile in ``notes``."""
    out: list[Row] = []
    repeats = 1 if level is Level.SMOKE else 3
    replay_once(_keys(level)[0])  # imports and the UR-10 model load once, outside the figures
    for key in _keys(level):
        r = _best(key, True, repeats)
        total = r["decode_s"] + r["extract_s"] + r["model_s"]
        x = r["duration_s"] / total if total else float("nan")
        values = {
            "x_realtime": x,
            # this process's CPU time: what the replay costs, whatever else the machine runs
            "x_realtime_cpu": r["duration_s"] / r["cpu_s"] if r["cpu_s"] else float("nan"),
            "decode_s": r["decode_s"],
            "extract_s": r["extract_s"],
            "model_s": r["model_s"],
            "duration_s": r["duration_s"],
        }
        if "messages" in r:
            values["messages"] = r["messages"]
        jexo = _is_jexo(key)
        if jexo:
            values["model_per_message_s"] = _jexo_per_message(key, repeats)
            full_total = _replay_jexo_full(key)
        else:
            full = replay_once(key, fast=False)
            full_total = full["decode_s"] + full["extract_s"] + full["model_s"]
        values["x_realtime_full_path"] = r["duration_s"] / full_total
        values["speedup"] = full_total / total if total else float("nan")
        out.append(
            Row(
                name=f"replay {key}",
                values=values,
                unit="x real time",
                goal=f">= {GOAL_X:g}x",
                met=x >= GOAL_X,
                command=command,
                note=(
                    "pcrc_nodes.bags.jexo: fast_inputs (CDR fields, decode_s) + run_batch, the"
                    " AssistPipeline at once (model_s; model_per_message_s: the per-message"
                    " reference); full path: rosbags decode"
                    if jexo
                    else "read_bag (CDR fields) + replay_signals (held samples: extractors,"
                    " tick grid) + Pipeline.step; full path: rosbags decode, every sample"
                ),
            )
        )
    if notes is not None and level is not Level.SMOKE:
        key = pick(level, "", "anbot_exp1", "anbot_normal")
        notes[f"replay_profile_{key}"] = profile(key)
    return out
