"""`pcrc fit` throughput: model-only trials over cached signals of generated C4 sessions.

*Per core.* One process runs the vectorised chain and scores every session of the study
against its labels (the work of one trial, without Optuna): ticks per second and sessions per
second, and the time of a trial over 10 h of C4 recordings (measured at the full level on
120 sessions x 300 s; quick and smoke measure 1 h and 4 min and scale linearly, said in the
row).

*Workers.* The same trials through the local engine with 1 and with 2 worker processes,
rounds alternated, give the speed-up (goal >= 1.7x on two cores). Before and after each pair
of rounds, two plain CPU loops measure how many cores the machine gives two processes then:
a pair counts only when it gave two (this VM's host takes a core back for minutes at a time). *Ray.* A local Ray with 2
workers runs the same trials beside the local engine with 2 workers, in the same run.

*Optuna.* One TPE trial's own cost with the SQLite study (sampling and storing, no model):
what each trial adds on top of its evaluations.
"""

from __future__ import annotations

import multiprocessing
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "fit"
GOAL_10H_S = 1.0
GOAL_SPEEDUP = 1.7


def _study(tmp: Path, sessions: int, duration: float) -> tuple[Any, list[Any], float]:
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.fit.inputs import load_study
    from pcrc_nodes.fit.study import write_study
    from pcrc_nodes.launch.cell import ROOT

    case = load_case_study(ROOT / "config" / "anbot_role_change.yaml")
    operators = max(1, sessions // 10) if sessions >= 10 else sessions
    per = max(1, sessions // operators)
    write_study(tmp / "study", case, operators, per, duration, 20.0, seed=1)
    t0 = time.perf_counter()
    st = load_study(case, [tmp / "study" / "sessions"], tmp / "study" / "labels.yaml", tmp / "c")
    extract_s = time.perf_counter() - t0
    assert st.labels is not None
    return case, list(zip(st.signals, st.labels, strict=True)), extract_s


def _time_trials(engine: Any, case: Any, n: int, rounds: int) -> list[float]:
    """Each round's time (s) for one trial over ``n`` sessions, after a warm-up."""
    engine.run(case, list(range(n)))  # warm: workers started, signals sent
    out = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        engine.run(case, list(range(n)))
        out.append(time.perf_counter() - t0)
    return out


def _burn(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def _burner(conn: Any) -> None:
    """A worker process: burn each ``n`` it is sent, answer when done; 0 ends it."""
    while n := conn.recv():
        conn.send(_burn(n))


class _Capacity:
    """How many cores the machine gives two processes right now: the time of two fixed
    pure-Python loops run one after the other over their time run at once, one in each of two
    worker processes (2.0 on two free cores; a host that takes a core back reads less)."""

    def __init__(self) -> None:
        ctx = multiprocessing.get_context("spawn")
        self._pipes = []
        self._procs = []
        for _ in range(2):
            here, there = ctx.Pipe()
            proc = ctx.Process(target=_burner, args=(there,), daemon=True)
            proc.start()
            self._pipes.append(here)
            self._procs.append(proc)
        self.measure(1000)  # both started

    def measure(self, n: int) -> float:
        t0 = time.perf_counter()
        for c in self._pipes:  # one after the other, in the same two processes
            c.send(n)
            c.recv()
        serial = time.perf_counter() - t0
        t0 = time.perf_counter()
        for c in self._pipes:
            c.send(n)
        for c in self._pipes:
            c.recv()
        return serial / (time.perf_counter() - t0)

    def close(self) -> None:
        for c in self._pipes:
            c.send(0)
        for proc in self._procs:
            proc.join(5.0)


#: the machine gave two processes two cores when two plain CPU loops ran at least this many
#: times faster at once than one after the other (this VM's host takes a core back for minutes
#: at a time: then two workers measure the host, not the engine)
CAPACITY_MIN = 1.8


@dataclass
class _Speedup:
    r1: list[float] = field(default_factory=list)  # every round, 1 worker
    r2: list[float] = field(default_factory=list)
    caps: list[float] = field(default_factory=list)  # the machine's capacity after each pair
    waited_s: float = 0.0


def _speedup(one: Any, two: Any, case: Any, n: int, rounds: int, level: Level) -> _Speedup:
    """1 and 2 workers, rounds alternated, the machine's capacity measured after each pair:
    3 pairs, then more (until the wait runs out) while the machine has not given two cores
    for 3 pairs in a row."""
    burn_n = pick(level, 1_000_000, 3_000_000, 6_000_000)
    wait_s = pick(level, 5.0, 60.0, 300.0)
    out = _Speedup()
    capacity = _Capacity()
    try:
        t0 = time.monotonic()
        good = 0
        while len(out.caps) < 3 or (good < 3 and time.monotonic() - t0 < wait_s):
            out.r1 += _time_trials(one, case, n, rounds)
            out.r2 += _time_trials(two, case, n, rounds)
            out.caps.append(capacity.measure(burn_n))
            good = good + 1 if out.caps[-1] >= CAPACITY_MIN else 0
        out.waited_s = time.monotonic() - t0
    finally:
        capacity.close()
    return out


def _speedup_row(sp: _Speedup, command: str) -> Row:
    # the fastest round of each, as timeit reports: another process taking a core for a
    # while (these machines are shared) only ever slows a round down
    t1, t2 = min(sp.r1), min(sp.r2)
    speedup = t1 / t2
    load = os.getloadavg()[0]
    two_cores = max(sp.caps) >= CAPACITY_MIN
    return Row(
        name="fit local workers 1 -> 2",
        values={
            "trial_s_1": t1,
            "trial_s_2": t2,
            "speedup": speedup,
            "speedup_of_means": (sum(sp.r1) / len(sp.r1)) / (sum(sp.r2) / len(sp.r2)),
            "pairs": float(len(sp.caps)),
            "machine_parallel_x_max": max(sp.caps),
            "machine_parallel_x_min": min(sp.caps),
            "measured_s": sp.waited_s,
            "load_1min": load,
            "cores": float(os.cpu_count() or 1),
        },
        unit="s; x",
        goal=f"speed-up >= {GOAL_SPEEDUP:g}x",
        met=speedup >= GOAL_SPEEDUP,
        command=command,
        note=f"fastest of {len(sp.r1)} rounds each, 1 and 2 workers alternated in"
        f" {len(sp.caps)} pairs; after each pair two plain CPU loops ran"
        f" {min(sp.caps):.2f}-{max(sp.caps):.2f}x faster at once than one after the other"
        + (
            ""
            if two_cores
            else f" (the machine never gave two processes {CAPACITY_MIN:g} cores in"
            f" {sp.waited_s:.0f} s: this figure measures the host)"
        )
        + f"; 1-min load average {load:.1f} on {os.cpu_count()} cores",
    )


def run(level: Level, command: str) -> list[Row]:
    """Every row of the stage."""
    from pcrc_nodes.core.fit.chain import Model
    from pcrc_nodes.core.fit.trial import evaluate_one
    from pcrc_nodes.fit.engine import LocalEngine, RayEngine

    sessions, duration = pick(level, (4, 60.0), (12, 300.0), (120, 300.0))
    rounds = pick(level, 3, 5, 5)
    rows: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="pcrc-bench-fit-") as d:
        case, work, extract_s = _study(Path(d), sessions, duration)
        ticks = sum(len(s) for s, _ in work)
        hours = sessions * duration / 3600.0
        model = Model.of(case)
        for s, lab in work:  # warm
            evaluate_one(model, s, lab)
        best = float("inf")
        for _ in range(rounds):
            t0 = time.perf_counter()
            m = Model.of(case)
            for s, lab in work:
                evaluate_one(m, s, lab)
            best = min(best, time.perf_counter() - t0)
        per_10h = best * 10.0 / hours
        rows.append(
            Row(
                name="fit model-only trial, one core",
                values={
                    "ticks_per_s": ticks / best,
                    "sessions_per_s": len(work) / best,
                    "trial_s": best,
                    "recorded_h": hours,
                    "trial_s_per_10h": per_10h,
                },
                unit="ticks/s; s",
                goal=f"a trial over 10 h of C4 < {GOAL_10H_S:g} s",
                met=per_10h < GOAL_10H_S,
                command=command,
                note="10 h measured"
                if hours >= 10.0
                else f"{hours:.2f} h measured, scaled linearly to 10 h",
            )
        )
        rows.append(
            Row(
                name="fit signal extraction (CSV -> tick grid, cached)",
                values={"sessions_per_s": len(work) / extract_s, "s": extract_s},
                unit="sessions/s",
                goal="context (once per session; later runs read the cache)",
                met=None,
                command=command,
            )
        )
        one = LocalEngine(work, 0.5, 1)
        two = LocalEngine(work, 0.5, 2)
        try:
            sp = _speedup(one, two, case, len(work), rounds, level)
        finally:
            one.close()
        rows.append(_speedup_row(sp, command))
        t0 = time.perf_counter()
        ray = RayEngine(work, 0.5, 2)
        start_s = time.perf_counter() - t0
        try:
            rr: list[float] = []
            rl: list[float] = []
            for _ in range(2):
                rr += _time_trials(ray, case, len(work), rounds)
                rl += _time_trials(two, case, len(work), rounds)
            tr, tl = min(rr), min(rl)
        finally:
            ray.close()
            two.close()
        rows.append(
            Row(
                name="fit Ray (local, 2 workers) vs local engine (2 workers)",
                values={
                    "ray_trial_s": tr,
                    "local_trial_s": tl,
                    "ray_over_local": tr / tl,
                    "ray_start_s": start_s,
                },
                unit="s; x",
                goal="context (same study, same run)",
                met=None,
                command=command,
            )
        )
        rows.append(_optuna_overhead(Path(d), pick(level, 5, 20, 40), command))
    return rows


def _optuna_overhead(tmp: Path, trials: int, command: str) -> Row:
    import optuna

    from pcrc_nodes.fit.fitting import open_storage, storage_url

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        storage=open_storage(storage_url(tmp / "o.db")),
        sampler=optuna.samplers.TPESampler(seed=0),
        direction="maximize",
    )
    t0 = time.perf_counter()
    study.optimize(
        lambda t: t.suggest_float("a", 0.0, 1.0) + t.suggest_float("b", 0.0, 1.0),
        n_trials=trials,
    )
    per = (time.perf_counter() - t0) / trials
    return Row(
        name="fit Optuna TPE + SQLite per trial (no model)",
        values={"ms_per_trial": per * 1e3, "trials": float(trials)},
        unit="ms",
        goal="context (added to every trial's evaluations)",
        met=None,
        command=command,
    )
