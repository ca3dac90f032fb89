"""`pcrc scenarios record|check|list`: the shipped recordings in bags/."""

from __future__ import annotations

import click

from pcrc_nodes.cli.types import RATE

__all__ = ["scenarios"]


@click.group()
def scenarios() -> None:
    """Record every simulated scenario through the live graph, and check the recordings."""


@scenarios.command("list")
def list_() -> None:
    """The scenarios and the cells they run."""
    from pcrc_nodes import cell_kinds

    for kind in reversed(cell_kinds.KINDS):
        for key, what in kind.scenario_table().items():
            click.echo(f"{key:20s} {what}")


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
    from pcrc_nodes import cell_kinds
    from pcrc_nodes.bags.scenarios import record_scenario

    known = cell_kinds.scenario_keys()
    for key in keys or known:
        if key not in known:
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
