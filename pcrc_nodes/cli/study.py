"""`pcrc study -o DIR`: the shared-control study (switch, switch with dwell, blend, scale) on
the closed-loop UR-10 with a simulated operator, in process; a table, figures and an HTML page."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import click

__all__ = ["study"]


@click.command()
@click.option("-o", "--output", type=click.Path(file_okay=False, path_type=Path), required=True)
@click.option(
    "--seeds",
    type=click.IntRange(1, 1000),
    default=8,
    show_default=True,
    help="Seeded exp2 sessions per mode (seeds 0..N-1).",
)
@click.option(
    "--config",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="Case study (default: config/anbot_closed_loop.yaml).",
)
def study(output: Path, seeds: int, config: Path | None) -> None:
    """Compare the ways of sharing control on the closed-loop UR-10 (simulated operator)."""
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.core.sim.study import MODES, run_study
    from pcrc_nodes.launch.cell import ROOT
    from pcrc_nodes.report.study import markdown_table, winners, write_study

    case = load_case_study(config or ROOT / "config" / "anbot_closed_loop.yaml")
    total = seeds * len(MODES)
    done = [0]

    def progress(mode: str, seed: int) -> None:
        done[0] += 1
        click.echo(f"[{done[0]}/{total}] {mode} seed {seed}", err=True)

    results = run_study(case, range(seeds), progress=progress)
    command = "pcrc study " + shlex.join(sys.argv[2:]) if len(sys.argv) > 2 else "pcrc study"
    index, figs = write_study(results, output, command)
    click.echo("These numbers come from a simulated operator, not from people.")
    click.echo(markdown_table(results))
    for key, mode in winners(results).items():
        click.echo(f"lowest {key}: {mode}")
    click.echo(f"figures: {', '.join(f.name for f in figs)}")
    click.echo(f"open {index}")
