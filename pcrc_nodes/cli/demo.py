"""`pcrc demo`: the main job. The ANBOT exp2 scenario with the whole suite live (every node its
own process over DDS), role changes shown as they happen, the run recorded to a bag, and the
report written from it."""

from __future__ import annotations

import time
from pathlib import Path

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from pcrc_nodes.cli.types import RATE
from pcrc_nodes.launch.cell import ROOT

__all__ = ["demo"]


@click.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(file_okay=False, path_type=Path),
    default=ROOT / "out" / "demo",
    show_default=True,
)
@click.option(
    "--rate", type=RATE, default=2.0, show_default=True, help="Simulation speed (x real time)."
)
@click.option("--seed", type=int, default=0, show_default=True, help="Operator seed.")
def demo(output: Path, rate: float, seed: int) -> None:
    """Run ANBOT experiment 2 live, record it, and write the report."""
    import shutil

    from pcrc_nodes.bags.compress import compress_bag
    from pcrc_nodes.bags.live import isolate_domain, run_live
    from pcrc_nodes.report.build import build_report
    from pcrc_nodes.report.patterns import exp2_claims

    con = Console()
    domain = isolate_domain()
    output.mkdir(parents=True, exist_ok=True)
    raw, bag = output / "bag-raw", output / "anbot_exp2"
    for p in (raw, bag):
        shutil.rmtree(p, ignore_errors=True)
    con.print(
        f"[bold]pcrc demo[/]: ANBOT experiment 2 (C4), live suite in namespace /anbot, "
        f"ROS_DOMAIN_ID={domain}, {rate:g}x real time"
    )
    con.print(
        "starting 5 nodes (switches, blasting, tracker_a, aggregator, arbiter), the "
        "simulator and the recorder ..."
    )
    t0 = time.monotonic()
    with Progress(
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>3.0f}%"),
        TimeElapsedColumn(),
        console=con,
        transient=False,
    ) as prog:
        task = prog.add_task("exp2", total=1.0)

        def on_change(t: float, authority: str, reason: str) -> None:
            colour = "red" if authority == "ROBOT" else "green"
            prog.console.print(
                f"  t = {t:7.2f} s  role change -> [{colour}]{authority}[/] ({reason})"
            )

        def on_tick(st: object, frac: float) -> None:
            s = st  # CellStatus
            prog.update(
                task,
                completed=frac,
                description=(
                    f"t {s.t:6.1f} s  C {s.C:5.3f}  Omega {s.Omega:8.2f}  {s.authority:5s}"
                ),
            )  # type: ignore[attr-defined]

        live = run_live(
            "anbot_exp2",
            bag=raw,
            logs=output / "logs",
            rate=rate,
            seed=seed,
            on_change=on_change,
            on_tick=on_tick,
        )
        prog.update(task, completed=1.0)
    con.print(
        f"live run: {live.wall_seconds:.0f} s wall, {live.messages} messages recorded; "
        f"node logs in {output / 'logs'}"
    )
    compress_bag(raw, bag)
    shutil.rmtree(raw, ignore_errors=True)
    con.print(f"bag: {bag} (MCAP, zstd) — `pcrc bag info {bag}`")
    rep = build_report(bag, output / "report", ROOT / "config" / "anbot_role_change.yaml")
    con.print(f"report: {rep.index}  ({', '.join(f.name for f in rep.figures)})")
    for line in rep.summary.lines():
        con.print("  " + line)
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.report.build import wall_track

    contents = read_bag(bag)
    times = [c.t for c in rep.summary.changes]
    wall = wall_track(contents, times)
    sections = wall[1] if wall is not None else [0] * len(times)
    con.print("thesis, experiment 2 (ch. 5.3.2):")
    ok_all = True
    for claim, ok in exp2_claims(rep.summary, sections):
        ok_all &= ok
        con.print(f"  [{'green' if ok else 'red'}]{'yes' if ok else 'NO '}[/] {claim}")
    con.print(f"done in {time.monotonic() - t0:.0f} s")
    if not ok_all:
        raise SystemExit(1)
