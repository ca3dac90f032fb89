"""`pcrc scenarios record|check|list`: the shipped recordings in bags/."""

from __future__ import annotations

import click

from pcrc_nodes.bags.live import SCENARIO_CELLS, SCENARIO_MODES
from pcrc_nodes.cli.types import RATE

__all__ = ["scenarios"]


@click.group()
def scenarios() -> None:
    """Record every simulated scenario through the live graph, and check the recordings."""


@scenarios.command("list")
def list_() -> None:
    """The scenarios and the cells they run."""
    for key, (cell, sim, name) in SCENARIO_CELLS.items():
        mode = f" ({SCENARIO_MODES[key]})" if key in SCENARIO_MODES else ""
        click.echo(f"{key:20s} cell {cell:22s} simulator {sim}/{name}{mode}")
    from pcrc_nodes.bags.jexo import JEXO_SCENARIOS

    for key, (name, seed, duration) in JEXO_SCENARIOS.items():
        click.echo(
            f"{key:20s} cell {'jexo_assist':22s} simulator jexo/{name} (seed {seed}, {duration} s)"
        )


@scenarios.command()
@click.argument("keys", nargs=-1)
@click.option(
    "--rate",
    type=RATE,
    default=1.0,
    show_default=True,
    help="x real time (a loaded machine records more faithfully at 1).",
)
def record(keys: tuple[str, ...], rate: float) -> None:
    """Record KEYS (default: all) into bags/ with their expectations."""
    from pcrc_nodes.bags.jexo import JEXO_SCENARIOS
    from pcrc_nodes.bags.scenarios import record_scenario

    for key in keys or (*SCENARIO_CELLS, *JEXO_SCENARIOS):
        if key not in SCENARIO_CELLS and key not in JEXO_SCENARIOS:
            raise click.BadParameter(f"unknown scenario {key!r}; see `pcrc scenarios list`")
        click.echo(f"recording {key} ...")
        path, live = record_scenario(key, rate=rate)
        click.echo(
            f"  {path}: {live.messages} messages in {live.wall_seconds:.0f} s,"
            f" {len(live.changes)} published authority changes"
        )


@scenarios.command("check")
@click.argument("keys", nargs=-1)
def check_(keys: tuple[str, ...]) -> None:
    """Replay KEYS (default: every shipped bag) in process and compare with the expectations."""
    from pcrc_nodes.bags.scenarios import check_bag, shipped_keys

    keys = keys or tuple(shipped_keys())
    bad = 0
    for key in keys:
        r = check_bag(key)
        verdict = "ok" if not r.problems else "MISMATCH"
        click.echo(
            f"{key:20s} {r.ticks:5d} ticks  {r.duration / r.seconds:7.0f}x real time  {verdict}"
        )
        for p in r.problems:
            click.echo(f"    {p}")
        bad += bool(r.problems)
    if bad:
        raise SystemExit(1)
