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
    from pcrc_nodes import cell_kinds
    from pcrc_nodes.bags.io.opener import list_topics

    kind = cell_kinds.for_topics(list_topics(bag))  # the Jexo's: its own one-axis figure
    index, lines = kind.part("report")(bag, output, config)
    for line in lines:
        click.echo(line)
    click.echo(f"open {index}")
