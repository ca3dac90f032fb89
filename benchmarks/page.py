"""The results page, ``docs/benchmarks.md``: written by the runner from the table it measured,
never by hand. ``python -m benchmarks.page out/bench.json [-o docs/benchmarks.md]`` writes it
again from a run's JSON (the same function the runner calls).

The page holds only what the run measured: a header saying when, where and on which commit,
then one table per stage. What each figure means and what limits it lives in the hand-written
``docs/benchmarks-notes.md``, which links here.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["DEFAULT_PAGE", "git_commit", "main", "render", "stage_of", "write"]

#: where the runner writes the page (relative to the repository root)
DEFAULT_PAGE = Path("docs/benchmarks.md")

_REPO = Path(__file__).resolve().parents[1]


def git_commit(repo: Path = _REPO) -> str:
    """The commit the benchmarks ran on (``+ local changes`` when tracked files differ from
    it), or ``unknown`` outside a git checkout."""
    try:
        head = subprocess.run(
            ["git", "-C", str(repo), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + (" + local changes" if dirty else "")


def stage_of(row: dict[str, Any]) -> str:
    """The stage a row came from, read from the command that reproduces it."""
    words = str(row.get("command", "")).split()
    for flag in ("--only", "-k"):
        if flag in words and words.index(flag) + 1 < len(words):
            return words[words.index(flag) + 1]
    return "other"


def _cell(text: object) -> str:
    """Text safe inside a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _values(values: dict[str, float]) -> str:
    from benchmarks.table import fmt_value

    return "<br>".join(f"{k} {fmt_value(float(v))}" for k, v in values.items())


def _met(met: bool | None) -> str:
    return "–" if met is None else ("yes" if met else "**no**")


def render(data: dict[str, Any]) -> str:
    """The page for one run (the JSON of :meth:`benchmarks.table.Table.to_json`)."""
    notes: dict[str, Any] = data.get("notes", {})
    machine: dict[str, str] = data.get("machine", {})
    load = notes.get("loadavg_start")
    load_text = ", ".join(f"{x:.2f}" for x in load) if load else "not recorded"
    rows: list[dict[str, Any]] = data.get("rows", [])
    level = notes.get("level", "full")
    out = [
        "# Benchmark results",
        "",
        "<!-- Written by `python -m benchmarks` (benchmarks/page.py). Do not edit by hand:"
        " run the benchmarks again. -->",
        "",
        "Written by the benchmark runner from the run below; what each figure means and what"
        " limits it is in [What the figures mean](benchmarks-notes.md).",
        "",
        "| run | |",
        "|---|---|",
        f"| command | `{_cell(data.get('command', 'python -m benchmarks'))}` |",
        f"| level | {_cell(level)} |",
        f"| started | {_cell(data.get('started', 'not recorded'))} |",
        f"| git commit | `{_cell(notes.get('git_commit', 'not recorded'))}` |",
        f"| machine | {_cell(machine.get('cores', '?'))} cores, {_cell(machine.get('cpu', '?'))}"
        f", Python {_cell(machine.get('python', '?'))} |",
        f"| platform | {_cell(machine.get('platform', '?'))} |",
        f"| load average at start (1, 5, 15 min) | {load_text} |",
        f"| whole run | {_cell(notes.get('total_seconds', '?'))} s |",
        "",
    ]
    met = [r["met"] for r in rows if r.get("met") is not None]
    out += [
        f"{sum(1 for m in met if m)} of {len(met)} goals met"
        f" ({len(rows) - len(met)} rows are context figures without a goal).",
        "",
    ]
    stages: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        stages.setdefault(stage_of(r), []).append(r)
    for stage, stage_rows in stages.items():
        seconds = notes.get(f"{stage}_seconds")
        out += [f"## {stage}", ""]
        out += [
            f"Reproduce: `{_cell(stage_rows[0].get('command', ''))}`"
            + (f" (this stage took {seconds} s)." if seconds is not None else "."),
            "",
            "| figure | measured | unit | goal | met | note |",
            "|---|---|---|---|---|---|",
        ]
        for r in stage_rows:
            out.append(
                f"| {_cell(r.get('name', ''))} | {_values(r.get('values', {}))}"
                f" | {_cell(r.get('unit', ''))} | {_cell(r.get('goal', ''))}"
                f" | {_met(r.get('met'))} | {_cell(r.get('note', ''))} |"
            )
        out.append("")
    return "\n".join(out)


def write(data: dict[str, Any], path: Path) -> None:
    """Write the page for ``data`` to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render(data), encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m benchmarks.page JSON [-o PAGE]``."""
    ap = argparse.ArgumentParser(prog="python -m benchmarks.page", description=__doc__)
    ap.add_argument("json", type=Path, help="a run's JSON (python -m benchmarks --json)")
    ap.add_argument("-o", "--output", type=Path, default=_REPO / DEFAULT_PAGE)
    args = ap.parse_args(argv)
    try:
        data = json.loads(args.json.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        print(f"python -m benchmarks.page: cannot read {args.json}: {e}", file=sys.stderr)
        return 2
    write(data, args.output)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
