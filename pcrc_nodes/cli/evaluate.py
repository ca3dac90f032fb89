"""`pcrc evaluate CONFIG INPUT -o OUTPUT.csv`."""

from __future__ import annotations

from pathlib import Path

import click

from pcrc_nodes.core.evaluate import evaluate_samples, read_signals_csv, write_results_csv
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import summarise
from pcrc_nodes.errors import InputError

__all__ = ["evaluate"]


@click.command()
@click.argument("config", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.argument("source", metavar="INPUT", type=click.Path(exists=True, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="CSV to write: one row per tick.",
)
def evaluate(config: Path, source: Path, output: Path) -> None:
    """Run the case study CONFIG over logged data INPUT on the model's tick grid, write OUTPUT
    and print a summary. INPUT is a CSV (column 't' in s plus one column per signal the config
    names) or a rosbag2 bag (directory, .mcap or .db3), whose driver topics go through the same
    extractors the live nodes run."""
    case = load_case_study(config)
    if source.is_dir() or source.suffix in (".mcap", ".db3"):
        from pcrc_nodes.bags.reader import read_bag
        from pcrc_nodes.bags.replay import replay

        bag = source.parent if source.suffix in (".mcap", ".db3") else source
        results = replay(read_bag(bag), case)
        if not results:
            raise InputError(f"{source}: no tick has every signal of {config}")
    else:
        results = evaluate_samples(case, read_signals_csv(source, sorted(_signals(case))))
    write_results_csv(output, case, results)
    click.echo(f"{case.title or case.name}: {len(results)} ticks -> {output}")
    for line in summarise(results).lines():
        click.echo(line)


def _signals(case: object) -> set[str]:
    from pcrc_nodes.core.model.pipeline import Pipeline

    return set(Pipeline(case).signals)  # type: ignore[arg-type]
