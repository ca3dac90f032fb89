"""`pcrc report BAG -o DIR`."""

from __future__ import annotations

from pathlib import Path

import click

from pcrc_nodes.cli.types import ShippedFile

__all__ = ["report"]


@click.command()
@click.argument("bag", type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", type=click.Path(file_okay=False, path_type=Path), required=True)
@click.option(
    "--config",
    type=ShippedFile("case-study"),
    default=None,
    help="Case study (default: from the bag's expectations or streams).",
)
def report(bag: Path, output: Path, config: Path | None) -> None:
    """Write figures (PNG) and an HTML page for BAG into DIR."""
    from pcrc_nodes.report.build import build_report
    from pcrc_nodes.report.jexo import build_jexo_report, is_jexo_bag

    if is_jexo_bag(bag):  # the Jexo cell (extension): its own one-axis figure
        index, figs, lines = build_jexo_report(bag, output)
        click.echo(f"figures: {', '.join(f.name for f in figs)}")
        for line in lines:
            click.echo(line)
        click.echo(f"open {index}")
        return

    r = build_report(bag, output, config)
    click.echo(f"{r.ticks} ticks; figures: {', '.join(f.name for f in r.figures)}")
    for line in r.summary.lines():
        click.echo(line)
    click.echo(f"open {r.index}")
