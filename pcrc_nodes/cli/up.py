"""`pcrc up CELL`: start a cell's node suite, each node its own process or composed in groups
(``--compose``), with a status line."""

from __future__ import annotations

import signal
import sys
import time
from datetime import datetime
from pathlib import Path

import click

from pcrc_nodes.cli.types import SECONDS
from pcrc_nodes.errors import PcrcError
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.errors import NodeDiedError
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.status import StatusListener
from pcrc_nodes.launch.supervisor import Supervisor

__all__ = ["up"]


@click.command()
@click.argument("cell")
@click.option("--duration", type=SECONDS, default=None, help="Stop after this many seconds.")
@click.option(
    "--log-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Where each node's log goes (default out/logs/<cell>-<time>).",
)
@click.option("--status/--no-status", default=True, help="Show the live status line.")
@click.option(
    "--driver",
    default=None,
    help="A driver profile (config/drivers/NAME.yaml or a path): the real driver's topic"
    " names, frames and command type, e.g. ur_robot_driver.",
)
@click.option(
    "--compose/--no-compose",
    default=None,
    help="Run nodes composed in groups, one process and one context each (the cell's"
    " 'compose' groups, else each arbiter alone and the rest together), or each node in its"
    " own process. Default: as the cell file says (process per node if it says nothing).",
)
def up(
    cell: str,
    duration: float | None,
    log_dir: Path | None,
    status: bool,
    driver: str | None,
    compose: bool | None,
) -> None:
    """Bring up CELL (a name from config/cells or a path): every node as a separate process,
    or composed in groups. Ctrl-C stops them all; exits non-zero naming the node (or group)
    if one dies; a node that exits for a configuration error stops the cell."""
    spec, path = load_cell(cell)
    if driver is not None:
        from pcrc_nodes.launch.driver import apply_driver, load_driver

        profile, _ = load_driver(driver)
        spec = apply_driver(spec, profile)
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    logs = log_dir or Path("out") / "logs" / f"{spec.cell}-{stamp}"
    sup = Supervisor(spec, path.parent, logs, compose=compose)
    groups = [f"{p.name} ({', '.join(p.nodes)})" for p in sup.procs if p.nodes != (p.name,)]
    click.echo(
        f"pcrc up {spec.cell}: {len(spec.nodes)} nodes in {len(sup.procs)} processes in"
        f" {spec.namespace or '/'}; logs {logs}"
        + (f"; composed: {'; '.join(groups)}" if groups else "")
    )
    tty = sys.stdout.isatty()

    def changed(t: float, authority: str, reason: str) -> None:
        click.echo(("\n" if tty else "") + f"[{t:9.2f} s] role change -> {authority} ({reason})")

    listener = StatusListener(spec.namespace, on_change=changed) if status else None
    ready = ChainReadiness.for_cell(listener.node, spec) if listener is not None else None
    # Ctrl-C and SIGTERM stop the cell, also when started with SIGINT ignored (a background
    # job of a non-interactive shell inherits SIG_IGN, and Python keeps it).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    sup.start()
    t_start = time.monotonic()
    t_end = None if duration is None else time.monotonic() + duration
    last_print = 0.0
    try:
        while t_end is None or time.monotonic() < t_end:
            for event in sup.poll():
                click.echo(("\n" if tty else "") + event)
            if listener is not None:
                listener.spin_once(0.1)
                now = time.monotonic()
                if ready is not None and ready.ready():
                    click.echo(
                        ("\n" if tty else "")
                        + f"chain matched (every writer sees its readers) after {now - t_start:.1f} s"
                    )
                    ready.destroy()
                    ready = None
                if now - last_print >= (0.2 if tty else 2.0):
                    last_print = now
                    line = f"{sup.running()}/{len(sup.procs)} up | {listener.status.line()}"
                    click.echo(("\r" + line[:150].ljust(150)) if tty else line, nl=not tty)
            else:
                time.sleep(0.1)
    except KeyboardInterrupt:
        click.echo("\nstopping...")
    except NodeDiedError as e:
        click.echo(
            ("\n" if tty else "")
            + f"stopping the cell: {e.what.replace(repr(e.name), e.name)} "
            + ("exited for a configuration error" if e.config_error else f"exited with {e.code}"),
            err=True,
        )
        sup.stop()
        if listener is not None:
            listener.close()
        raise PcrcError(str(e)) from None
    codes = sup.stop()
    if listener is not None:
        listener.close()
    click.echo(
        ("\n" if tty else "") + "stopped: " + ", ".join(f"{k}={v}" for k, v in codes.items())
    )
