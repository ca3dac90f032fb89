"""`pcrc evaluate CONFIG INPUT -o OUTPUT.csv`."""

from __future__ import annotations

from pathlib import Path

import click

from pcrc_nodes.core.evaluate import evaluate_samples, read_signals_csv, write_results_csv
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import summarise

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
    """Run the case study CONFIG over logged signals INPUT (CSV with a column 't' and one
    column per signal the config names) on the model's tick grid, write OUTPUT and print a
    summary."""
    case = load_case_study(config)
    samples = read_signals_csv(source, sorted(_signals(case)))
    results = evaluate_samples(case, samples)
    write_results_csv(output, case, results)
    click.echo(f"{case.title or case.name}: {len(results)} ticks -> {output}")
    for line in summarise(results).lines():
        click.echo(line)


def _signals(case: object) -> set[str]:
    from pcrc_nodes.core.model.pipeline import Pipeline

    return set(Pipeline(case).signals)  # type: ignore[arg-type]
