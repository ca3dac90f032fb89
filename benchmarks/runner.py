"""The one benchmark runner: ``python -m benchmarks [--quick] [--only NAME ...] [--json FILE]``
and ``pcrc bench`` call :func:`main`."""

from __future__ import annotations

import argparse
import importlib
import os
import shlex
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path

from benchmarks.table import Level, Row, Table

__all__ = ["BENCHMARKS", "DEFAULT_JSON", "main", "run_all"]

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
}
DEFAULT_JSON = Path("out/bench.json")


def command_for(name: str, level: Level) -> str:
    """The exact command that reproduces one benchmark's rows."""
    if level is Level.SMOKE:
        return f"pytest tests/benchmarks/test_bench_smoke.py -k {name}"
    return "python -m benchmarks" + (" --quick" if level is Level.QUICK else "") + f" --only {name}"


def run_all(
    names: Sequence[str],
    level: Level,
    progress: Callable[[str], None] | None = None,
    command: str = "python -m benchmarks",
) -> Table:
    """Run ``names`` in order; a benchmark that fails becomes a failed row, not a crash."""
    table = Table(command=command)
    table.notes["loadavg_start"] = list(os.getloadavg())
    for name in names:
        mod = importlib.import_module(BENCHMARKS[name])
        cmd = command_for(name, level)
        t0 = time.monotonic()
        if progress is not None:
            progress(f"{name} ...")
        try:
            if name == "replay":
                rows: list[Row] = mod.run(level, cmd, table.notes)
            else:
                rows = mod.run(level, cmd)
        except Exception as e:  # one benchmark's failure is a row
            rows = [
                Row(
                    name=name,
                    values={},
                    unit="",
                    goal="runs",
                    met=False,
                    command=cmd,
                    note=f"error: {e!r}",
                )
            ]
            table.notes[f"{name}_traceback"] = traceback.format_exc()
        table.add(rows)
        table.notes[f"{name}_seconds"] = round(time.monotonic() - t0, 1)
        if progress is not None:
            progress(f"{name} done in {time.monotonic() - t0:.0f} s")
    table.notes["loadavg_end"] = list(os.getloadavg())
    return table


def main(argv: Sequence[str] | None = None) -> int:
    """Run, print the table (rich) and write the JSON; exit 0 unless a benchmark errored."""
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="tiny configurations (< ~2 min)")
    ap.add_argument(
        "--only", nargs="+", choices=sorted(BENCHMARKS), metavar="NAME", help="run only these"
    )
    ap.add_argument("--json", type=Path, default=DEFAULT_JSON, help="where the JSON goes")
    args = ap.parse_args(argv)
    return execute(args.only, args.quick, args.json, list(sys.argv[1:] if argv is None else argv))


def execute(only: Sequence[str] | None, quick: bool, json_path: Path, argv: list[str]) -> int:
    """Shared by ``python -m benchmarks`` and ``pcrc bench``."""
    from rich.console import Console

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
    errored = any(r.met is False and r.note.startswith("error:") for r in table.rows)
    return 1 if errored else 0
