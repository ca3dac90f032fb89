"""`pcrc evaluate CONFIG INPUT -o OUTPUT.csv`."""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from pathlib import Path

import click

from pcrc_nodes.cli.types import ShippedFile
from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.pipeline import Summariser, TickResult
from pcrc_nodes.core.stream.evaluate import (
    MAX_TICKS,
    check_tick_count,
    evaluate_csv,
    write_results_csv,
)
from pcrc_nodes.errors import InputError

__all__ = ["bag_path", "evaluate", "inputs_of", "refuse_overwriting"]


@click.command()
@click.argument("config", type=ShippedFile("case-study"))
@click.argument("source", metavar="INPUT", type=click.Path(exists=True, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="CSV to write: one row per tick (never one of the inputs).",
)
@click.option(
    "--max-ticks",
    type=click.IntRange(min=1),
    default=MAX_TICKS,
    show_default=True,
    help="Refuse inputs whose time span needs more ticks (catches t in ns or ms).",
)
def evaluate(config: Path, source: Path, output: Path, max_ticks: int) -> None:
    """Run the case study CONFIG (a path, or a shipped name) over logged data INPUT on the model's tick grid, write OUTPUT
    and print a summary. INPUT is a CSV (column 't' in s plus one column per signal the config
    names) or a rosbag2 bag (directory, or the .mcap / .db3 file itself), whose driver topics
    go through the same extractors the live nodes run."""
    is_bag = source.is_dir() or source.suffix in (".mcap", ".db3")
    refuse_overwriting(output, inputs_of(config, source, is_bag))
    case = load_case_study(config)
    results: Iterable[TickResult]
    if is_bag:
        results = _bag_results(case, config, source, max_ticks)
    else:
        results = evaluate_csv(case, source, sorted(_signals(case)), max_ticks)
    summary = Summariser()
    n = write_results_csv(output, case, summary.observe(results))
    if n == 0:
        raise InputError(f"{source}: no tick has every signal of {config}")
    click.echo(f"{case.title or case.name}: {n} ticks -> {output}")
    for line in summary.summary().lines():
        click.echo(line)


def _bag_results(
    case: CaseStudy, config: Path, source: Path, max_ticks: int
) -> Iterator[TickResult]:
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.bags.replay import replay

    contents = read_bag(bag_path(source))
    for why, n in sorted(contents.invalid.items()):  # dropped as the live nodes drop them
        click.echo(f"{source}: {n} malformed message(s) dropped ({why})", err=True)
    check_tick_count(0.0, contents.duration_ns / 1e9, case.role_change.t_step, max_ticks)
    results = replay(contents, case)
    if not results:
        raise InputError(f"{source}: no tick has every signal of {config}")
    yield from results


def bag_path(source: Path) -> Path:
    """What to open for INPUT: a bag directory, or exactly the file named (an .mcap opens
    alone; a .db3 needs the metadata.yaml beside it to list it)."""
    if source.is_dir() or source.suffix == ".mcap":
        return source
    meta = source.parent / "metadata.yaml"
    listed = meta.is_file() and source.name in meta.read_text(encoding="utf-8", errors="replace")
    if not listed:
        raise InputError(
            f"{source}: a .db3 opens only through its bag's metadata.yaml, which does not list"
            f" it; run 'pcrc bag reindex {source.parent}'"
        )
    return source.parent


def inputs_of(config: Path, source: Path, is_bag: bool) -> list[Path]:
    """Every file the evaluation reads: the config, the CSV, or the bag's files."""
    out = [config, source]
    bag_dir = source if source.is_dir() else (source.parent if is_bag else None)
    if bag_dir is not None:
        out.append(bag_dir)
        out += [p for p in bag_dir.iterdir() if p.is_file()]
    return out


def refuse_overwriting(output: Path, inputs: Iterable[Path]) -> None:
    """InputError if ``output`` resolves (through symlinks, hard links) to one of ``inputs``."""
    real = os.path.realpath(output)
    for p in inputs:
        same = os.path.realpath(p) == real
        if not same and output.exists() and p.exists():
            try:
                same = output.samefile(p)
            except OSError:
                same = False
        if same:
            raise InputError(f"-o {output}: that is an input ({p}); choose another output file")


def _signals(case: CaseStudy) -> set[str]:
    from pcrc_nodes.core.model.pipeline import Pipeline

    return set(Pipeline(case).signals)
