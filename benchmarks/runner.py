"""The one benchmark runner: ``python -m benchmarks [--quick] [--only NAME ...] [--json FILE]``
and ``pcrc bench`` call :func:`main`."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from benchmarks.dds import LOGS_ENV
from benchmarks.table import Level, Row, Table, pick

__all__ = ["BENCHMARKS", "DEADLINE_S", "DEFAULT_JSON", "main", "run_all", "run_stage"]

#: name -> module (each has ``run(level, command) -> list[Row]``), in run order
BENCHMARKS: dict[str, str] = {
    "orientation": "benchmarks.orientation",
    "hops": "benchmarks.hops",
    "e2e": "benchmarks.e2e",
    "mux": "benchmarks.mux",
    "jexo": "benchmarks.jexo",
    "replay": "benchmarks.replay",
    "load": "benchmarks.load",
    "scale": "benchmarks.scale",
    "netns": "benchmarks.netns",
    "view": "benchmarks.view",
    "memory": "benchmarks.memory",
    "blend": "benchmarks.blend",
    "study": "benchmarks.study",
    "fit": "benchmarks.fit",
}
DEFAULT_JSON = Path("out/bench.json")


def command_for(name: str, level: Level) -> str:
    """The exact command that reproduces one benchmark's rows."""
    if level is Level.SMOKE:
        return f"pytest tests/benchmarks/test_bench_smoke.py -k {name}"
    return "python -m benchmarks" + (" --quick" if level is Level.QUICK else "") + f" --only {name}"


#: each stage's deadline in s (smoke, quick, full): a stage still running then is killed, with
#: every process it started, and reported as "timed out after N s" (about 3x its usual time)
DEADLINE_S: dict[str, tuple[float, float, float]] = {
    "orientation": (120.0, 180.0, 300.0),
    "hops": (120.0, 240.0, 480.0),
    "e2e": (120.0, 240.0, 480.0),
    "replay": (180.0, 300.0, 600.0),
    "load": (180.0, 300.0, 600.0),
    "scale": (240.0, 480.0, 1200.0),
    "netns": (120.0, 240.0, 480.0),
    "mux": (120.0, 240.0, 480.0),
    "jexo": (120.0, 240.0, 1500.0),  # full: one 450 s live session at real rate
    "view": (180.0, 300.0, 600.0),
    "memory": (120.0, 240.0, 600.0),
    "blend": (120.0, 240.0, 480.0),
    "study": (240.0, 480.0, 1800.0),  # full: 32 sessions of about 4 s CPU each
    "fit": (240.0, 480.0, 1200.0),  # Ray's start-up is most of smoke
}
#: the repository root: a stage's process imports ``benchmarks`` from here
REPO = Path(__file__).resolve().parents[1]


def deadline_for(name: str, level: Level) -> float:
    """The deadline of stage ``name`` at ``level`` (s)."""
    return pick(level, *DEADLINE_S[name])


def run_stage(
    name: str, level: Level, command: str, deadline: float, module: str | None = None
) -> tuple[list[Row], dict[str, Any]]:
    """Run one stage (``module``, default ``BENCHMARKS[name]``) in its own process
    (``benchmarks.stage``) with a deadline; a stage that runs over is killed with every process
    under it and becomes one failed row."""
    import psutil

    # the logs of the processes the stage starts: removed after a stage that ran, kept (and
    # named in its row) after one that errored or timed out
    logs = Path(tempfile.mkdtemp(prefix=f"pcrc-bench-{name}-logs-"))
    rows, notes = _run_stage(name, level, command, deadline, module, logs, psutil)
    if any(r.met is False and r.note.startswith(("error:", "timed out")) for r in rows):
        if any(logs.iterdir()):
            rows = [
                dataclasses.replace(r, note=f"{r.note}; the stage's logs: {logs}")
                if r.note.startswith(("error:", "timed out"))
                else r
                for r in rows
            ]
        else:
            logs.rmdir()
    else:
        shutil.rmtree(logs, ignore_errors=True)
    return rows, notes


def _run_stage(
    name: str,
    level: Level,
    command: str,
    deadline: float,
    module: str | None,
    logs: Path,
    psutil: Any,
) -> tuple[list[Row], dict[str, Any]]:
    with tempfile.TemporaryDirectory(prefix=f"pcrc-bench-{name}-") as tmp:
        result = Path(tmp) / "result.json"
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
        env[LOGS_ENV] = str(logs)
        token = f"{name}-{os.getpid()}-{time.monotonic_ns()}"
        env[STAGE_ENV] = token
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "benchmarks.stage",
                name,
                module or BENCHMARKS[name],
                level.value,
                command,
                str(result),
            ],
            cwd=REPO,
            env=env,
            start_new_session=True,
        )
        try:
            code: int | None = proc.wait(deadline)
        except subprocess.TimeoutExpired:
            code = None
            _kill_tree(proc, psutil)
        # what the stage left running (it leaves with os._exit) would take CPU from every
        # later stage: it is ended here and named in the notes
        leftover = _end_session(proc.pid, token, psutil)
        if code is None:
            return [
                _failed(name, command, f"timed out after {deadline:g} s (killed)", deadline)
            ], {}
        if code != 0 or not result.exists():
            return [
                _failed(name, command, f"error: stage process exited with {code}", deadline)
            ], {}
        data = json.loads(result.read_text(encoding="utf-8"))
    rows = [Row(**r) for r in data["rows"]]
    notes = dict(data["notes"])
    if leftover:
        notes[f"{name}_leftover_processes"] = leftover
    return rows, notes


def _failed(name: str, command: str, note: str, deadline: float) -> Row:
    return Row(
        name=name,
        values={"deadline_s": float(deadline)},
        unit="s",
        goal="finishes within its deadline",
        met=False,
        command=command,
        note=note,
    )


#: set in a stage's environment to its own token: every process it starts inherits it (a
#: launched node in a session of its own included), so what outlives the stage can be found
STAGE_ENV = "PCRC_BENCH_STAGE"


def _end_session(sid: int, token: str, psutil: Any) -> list[str]:
    """End every process the stage left: in its session ``sid`` (it was started with
    ``start_new_session``) or with its ``token`` in the environment; returns their names."""
    left = []
    for p in psutil.process_iter(["pid", "name"]):
        if p.pid == os.getpid():
            continue
        with contextlib.suppress(psutil.Error, OSError):
            if os.getsid(p.pid) == sid or p.environ().get(STAGE_ENV) == token:
                left.append(p)
    _end(left, psutil)
    return sorted(str(p.info["name"]) for p in left)


def _end(procs: list[Any], psutil: Any) -> None:
    """SIGTERM ``procs``, SIGKILL those still alive after 5 s."""
    for p in procs:
        with contextlib.suppress(psutil.Error):
            p.terminate()
    _gone, alive = psutil.wait_procs(procs, timeout=5.0)
    for p in alive:
        with contextlib.suppress(psutil.Error):
            p.kill()
    psutil.wait_procs(alive, timeout=5.0)


def _kill_tree(proc: subprocess.Popen[bytes], psutil: Any) -> None:
    """SIGTERM the stage and everything it started (own sessions included), SIGKILL after 5 s."""
    try:
        tree = [psutil.Process(proc.pid), *psutil.Process(proc.pid).children(recursive=True)]
    except psutil.Error:
        tree = []
    _end(tree, psutil)
    proc.wait()


def run_all(
    names: Sequence[str],
    level: Level,
    progress: Callable[[str], None] | None = None,
    command: str = "python -m benchmarks",
    deadlines: dict[str, float] | None = None,
) -> Table:
    """Run ``names`` in order, each in its own process with its deadline (``deadlines``
    overrides :data:`DEADLINE_S`); a benchmark that fails or times out becomes a failed row."""
    from benchmarks.page import git_commit

    table = Table(command=command)
    table.notes["loadavg_start"] = list(os.getloadavg())
    table.notes["git_commit"] = git_commit(REPO)
    table.notes["level"] = level.value
    for name in names:
        cmd = command_for(name, level)
        deadline = (deadlines or {}).get(name, deadline_for(name, level))
        t0 = time.monotonic()
        if progress is not None:
            progress(f"{name} ... (deadline {deadline:g} s)")
        rows, notes = run_stage(name, level, cmd, deadline)
        table.add(rows)
        table.notes.update(notes)
        table.notes[f"{name}_seconds"] = round(time.monotonic() - t0, 1)
        if progress is not None:
            progress(f"{name} done in {time.monotonic() - t0:.0f} s")
    table.notes["loadavg_end"] = list(os.getloadavg())
    return table


def main(argv: Sequence[str] | None = None) -> int:
    """Run, print the table (rich) and write the JSON; exit 0 unless a benchmark errored or
    timed out."""
    from benchmarks.page import DEFAULT_PAGE

    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="tiny configurations (< ~2 min)")
    ap.add_argument(
        "--only", nargs="+", choices=sorted(BENCHMARKS), metavar="NAME", help="run only these"
    )
    ap.add_argument("--json", type=Path, default=DEFAULT_JSON, help="where the JSON goes")
    ap.add_argument(
        "--page",
        type=Path,
        default=None,
        help=f"the results page to write (default: {DEFAULT_PAGE} when every stage runs,"
        " none with --only)",
    )
    args = ap.parse_args(argv)
    argv_list = list(sys.argv[1:] if argv is None else argv)
    return execute(args.only, args.quick, args.json, argv_list, args.page)


def execute(
    only: Sequence[str] | None,
    quick: bool,
    json_path: Path,
    argv: list[str],
    page: Path | None = None,
) -> int:
    """Shared by ``python -m benchmarks`` and ``pcrc bench``. Writes the results page
    (:mod:`benchmarks.page`) to ``page``, by default ``docs/benchmarks.md`` of the checkout
    when every stage ran."""
    from rich.console import Console

    from benchmarks.page import DEFAULT_PAGE, write

    console = Console()
    names = [n for n in BENCHMARKS if not only or n in only]
    command = "python -m benchmarks" + ("" if not argv else " " + shlex.join(argv))
    t0 = time.monotonic()
    level = Level.QUICK if quick else Level.FULL
    table = run_all(names, level, lambda m: console.log(m), command)
    table.notes["total_seconds"] = round(time.monotonic() - t0, 1)
    console.print(table.render())
    for r in table.rows:
        if r.note:
            console.print(f"[dim]{r.name}: {r.note}[/dim]")
    table.write(json_path)
    console.print(f"JSON: {json_path}  ({table.notes['total_seconds']} s)")
    if page is None and not only:
        page = REPO / DEFAULT_PAGE
    if page is not None:
        write(table.to_json(), page)
        console.print(f"results page: {page}")
    errored = any(r.met is False and r.note.startswith(("error:", "timed out")) for r in table.rows)
    return 1 if errored else 0
