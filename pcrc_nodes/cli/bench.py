"""`pcrc bench`: the benchmark runner (the same as ``python -m benchmarks``)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

__all__ = ["bench"]

_NAMES = ["orientation", "hops", "e2e", "replay", "load", "scale", "netns"]


@click.command()
@click.option("--quick", is_flag=True, help="Tiny configurations (under about 2 minutes).")
@click.option(
    "--only", "only", multiple=True, type=click.Choice(_NAMES), help="Run only this (repeatable)."
)
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=Path("out/bench.json"),
    show_default=True,
    help="Where the JSON table goes.",
)
def bench(quick: bool, only: tuple[str, ...], json_path: Path) -> None:
    """Run the benchmarks, print the table and write it as JSON (every row with the command
    that produced it). Needs the repository's benchmarks/ package importable."""
    try:
        from benchmarks.runner import BENCHMARKS, execute
    except ImportError as e:
        raise click.ClickException(f"benchmarks package not importable: {e}") from None
    unknown = set(only) - set(BENCHMARKS)
    if unknown:
        raise click.ClickException(f"unknown benchmarks: {', '.join(sorted(unknown))}")
    argv = (["--quick"] if quick else []) + (["--only", *only] if only else [])
    argv += ["--json", str(json_path)]
    code = execute(list(only) or None, quick, json_path, argv)
    if code:
        sys.exit(code)
