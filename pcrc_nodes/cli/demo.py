"""`pcrc demo`: the main job. The ANBOT exp2 scenario with the whole suite live (every node its
own process over DDS), role changes shown as they happen, the run recorded to a bag, and the
report written from it."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, cast

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from pcrc_nodes.cli.types import RATE
from pcrc_nodes.launch.cell import ROOT

if TYPE_CHECKING:
    from rosbags.typesys.stores.ros2_jazzy import (
        diagnostic_msgs__msg__DiagnosticArray as DiagnosticArray,
    )

    from pcrc_nodes.bags.live import LiveResult
    from pcrc_nodes.launch.status import CellStatus
    from pcrc_nodes.report.build import Report

__all__ = ["demo"]


@click.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("out") / "demo",
    show_default=True,
)
@click.option(
    "--rate",
    type=RATE,
    default=None,
    help="Simulation speed (x real time) [default: 2, closed loop 1: its simulator computes"
    " the robot's motion live, and a loaded machine keeps up at 1x].",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Operator seed.")
@click.option(
    "--closed-loop",
    is_flag=True,
    help="Run the closed-loop cell instead (anbot_closed_loop: the mux drives the simulated"
    " UR-10, which moves only by what it forwards) and show who commanded the robot.",
)
def demo(output: Path, rate: float | None, seed: int, closed_loop: bool) -> None:
    """Run ANBOT experiment 2 live, record it, and write the report."""
    if closed_loop:
        _closed_loop(output, 1.0 if rate is None else rate, seed)
        return
    rate = 2.0 if rate is None else rate

    from pcrc_nodes.bags.live import run_live
    from pcrc_nodes.report.patterns import exp2_claims

    con = Console()
    domain, raw, bag = _fresh(output, "anbot_exp2")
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

        def on_tick(s: CellStatus, frac: float) -> None:
            prog.update(
                task,
                completed=frac,
                description=(
                    f"t {s.t:6.1f} s  C {s.C:5.3f}  Omega {s.Omega:8.2f}  {s.authority:5s}"
                ),
            )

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
    rep = _record(con, live, raw, bag, output, ROOT / "config" / "anbot_role_change.yaml")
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


def _closed_loop(output: Path, rate: float, seed: int) -> None:
    """`pcrc demo --closed-loop`: exp2 with the role change acting on the robot."""
    import numpy as np

    from pcrc_nodes.bags.expect import load_expectations
    from pcrc_nodes.bags.live import run_live
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.bags.replay import anbot_geometry
    from pcrc_nodes.bags.scenarios import BAGS
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.report.build import wall_track
    from pcrc_nodes.report.commands import path_error_track
    from pcrc_nodes.report.patterns import closed_loop_claims

    con = Console()
    domain, raw, bag = _fresh(output, "anbot_closed_loop")
    config = ROOT / "config" / "anbot_closed_loop.yaml"
    dwell = load_case_study(config).role_change.min_dwell
    con.print(
        f"[bold]pcrc demo --closed-loop[/]: ANBOT experiment 2, closed loop (C4 + {dwell:g} s"
        f" dwell), namespace /anbot, ROS_DOMAIN_ID={domain}, {rate:g}x real time"
    )
    con.print(
        "starting 6 nodes (switches, blasting, tracker_a, aggregator, arbiter, mux), the"
        " closed-loop simulator (the UR-10 moves only by what the mux forwards to"
        " forward_velocity_controller/commands) and the recorder ..."
    )
    t0 = time.monotonic()

    def on_change(t: float, authority: str, reason: str) -> None:
        who = "planner" if authority == "ROBOT" else "operator"
        colour = "red" if authority == "ROBOT" else "green"
        con.print(f"  t = {t:7.2f} s  role change -> [{colour}]{authority}[/] ({reason}), {who}")

    live = run_live(
        "anbot_closed_loop",
        bag=raw,
        logs=output / "logs",
        rate=rate,
        seed=seed,
        on_change=on_change,
    )
    rep = _record(con, live, raw, bag, output, config)
    track = rep.commands
    if track is None:
        raise SystemExit("the bag has no mux output")
    con.print("who commanded the robot (mux output by source; stretches over 0.5 s):")
    for line in track.lines(min_duration=0.5):
        con.print(line)
    contents = read_bag(bag)
    wall, expected = anbot_geometry()
    t_err, err = path_error_track(contents, wall, expected)
    times = [c.t for c in rep.summary.changes]
    wt = wall_track(contents, times)
    sections = wt[1] if wt is not None else [0] * len(times)
    con.print("what the robot then did (path error of the blasting point at each change):")
    for c in rep.summary.changes:
        k = max(int(np.searchsorted(t_err, c.t, side="right")) - 1, 0)
        con.print(f"  t = {c.t:7.2f} s  -> {c.to.value:5s}  path error {err[k]:.3f} m")
    open_loop = load_expectations(BAGS / "anbot_exp2.expect.yaml")
    share = open_loop["robot_time"] / (open_loop["t_last"] - open_loop["t_first"])
    starts = [s.t0 for s in track.segments if s.source == "planner"]
    errors = list(zip(t_err.tolist(), err.tolist(), strict=True))
    trip = _first_fail_safe(contents.outputs.get("pcrc/authority", []))
    con.print("closed-loop exp2 (the model's decisions replayed from the bag):")
    ok_all = True
    claims = closed_loop_claims(rep.summary, sections, errors, starts, dwell, share)
    claims.append(
        (
            "the live arbiter followed the model until the switch release"
            + (
                f" (NO: fail-safe at t = {trip[0]:.1f} s, {trip[1]}:"
                " see docs/guides/closed-loop.md, Under load)"
                if trip
                else ""
            ),
            trip is None,
        )
    )
    for claim, ok in claims:
        ok_all &= ok
        con.print(f"  [{'green' if ok else 'red'}]{'yes' if ok else 'NO '}[/] {claim}")
    con.print(f"done in {time.monotonic() - t0:.0f} s")
    if not ok_all:
        raise SystemExit(1)


def _fresh(output: Path, name: str) -> tuple[str, Path, Path]:
    """(ROS domain, raw bag, bag) of a demo run into ``output``: a domain of its own, and no
    bags left from a previous run."""
    import shutil

    from pcrc_nodes.bags.live import isolate_domain

    domain = isolate_domain()
    output.mkdir(parents=True, exist_ok=True)
    raw, bag = output / "bag-raw", output / name
    for p in (raw, bag):
        shutil.rmtree(p, ignore_errors=True)
    return domain, raw, bag


def _record(
    con: Console, live: LiveResult, raw: Path, bag: Path, output: Path, config: Path
) -> Report:
    """After a live run, open or closed loop: compress its bag, write the report with the case
    study ``config``, and print each of these with the report's summary."""
    import shutil

    from pcrc_nodes.bags.io.compress import compress_bag
    from pcrc_nodes.report.build import build_report

    con.print(
        f"live run: {live.wall_seconds:.0f} s wall, {live.messages} messages recorded; "
        f"node logs in {output / 'logs'}"
    )
    compress_bag(raw, bag)
    shutil.rmtree(raw, ignore_errors=True)
    con.print(f"bag: {bag} (MCAP, zstd) — `pcrc bag info {bag}`")
    rep = build_report(bag, output / "report", config)
    con.print(f"report: {rep.index}  ({', '.join(f.name for f in rep.figures)})")
    for line in rep.summary.lines():
        con.print("  " + line)
    return rep


def _first_fail_safe(authority: list[object]) -> tuple[float, str] | None:
    """(t, reason) of the first recorded authority message, after the grant at the switch
    press, in which the safety gate overrode a HUMAN model decision for anything but the
    switch release at the end; None if there was none."""
    granted = False
    for msg in authority:
        m = cast("DiagnosticArray", msg)  # the recorded pcrc/authority stream
        st = m.status[0]
        kv = {v.key: v.value for v in st.values}
        granted = granted or st.message == "HUMAN"
        if not granted or st.message != "ROBOT" or kv.get("model") != "HUMAN":
            continue
        reason = kv.get("reason", "")
        if reason.startswith("enabling switch released"):
            return None
        stamp = m.header.stamp
        return stamp.sec + stamp.nanosec * 1e-9, reason
    return None
