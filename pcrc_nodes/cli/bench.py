"""`pcrc bench`: the benchmark runner (the same as ``python -m benchmarks``)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

__all__ = ["bench", "benchmarks_root"]


def benchmarks_root() -> Path:
    """The repository whose ``benchmarks/`` to run: the checkout pcrc is installed from
    (editable install), else the current directory; a clear error when neither has it."""
    from pcrc_nodes.resources import checkout

    for root in (checkout(), Path.cwd()):
        if root is not None and (root / "benchmarks" / "runner.py").is_file():
            return root
    raise click.ClickException(
        f"no benchmarks/ found beside the pcrc sources ({checkout()}) or in {Path.cwd()}: the"
        " benchmarks are not installed with the package; run pcrc bench (or python -m"
        " benchmarks) from a source checkout installed with pip install -e ."
    )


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
    that produced it). Runs the benchmarks/ of the source checkout pcrc is installed from."""
    root = benchmarks_root()
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from benchmarks.runner import BENCHMARKS, execute

    unknown = set(only) - set(BENCHMARKS)
    if unknown:
        raise click.ClickException(f"unknown benchmarks: {', '.join(sorted(unknown))}")
    argv = (["--quick"] if quick else []) + (["--only", *only] if only else [])
    argv += ["--json", str(json_path)]
    code = execute(list(only) or None, quick, json_path, argv)
    if code:
        sys.exit(code)
