"""`pcrc view [NAMESPACE]`: serve the live graph to Foxglove over a WebSocket (own process)."""

from __future__ import annotations

import os
import queue
import sys
import threading
import time
from pathlib import Path
from typing import Any

import click

from pcrc_nodes.cli.types import ShippedFile

__all__ = ["view"]


def _executor(context: Any) -> Any:
    """The bridge's executor on ``context``: rclpy's C++ events executor, which halves the
    cost per received message, or the Python one with ``PCRC_EXECUTOR=single`` (as the nodes)."""
    from rclpy.executors import SingleThreadedExecutor

    from pcrc_nodes.nodes.common import EXECUTORS

    choice = os.environ.get("PCRC_EXECUTOR", EXECUTORS[0])
    if choice not in EXECUTORS:
        raise click.BadParameter(f"PCRC_EXECUTOR = {choice!r}: expected one of {EXECUTORS}")
    if choice == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


@click.command()
@click.argument("namespace", required=False, default="")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to listen on.")
@click.option(
    "--port",
    type=click.IntRange(0, 65535),
    default=8765,
    show_default=True,
    help="WebSocket port (0: any free port, printed).",
)
@click.option(
    "--frame-rate",
    type=click.FloatRange(min=0.1),
    default=10.0,
    show_default=True,
    help="Forward Image topics (the grip frames) at most this often, Hz.",
)
@click.option(
    "--tf-rate",
    type=click.FloatRange(min=0.1),
    default=20.0,
    show_default=True,
    help="Send frame transforms and the 3-D scene at most this often, Hz.",
)
@click.option(
    "--params-file",
    type=ShippedFile("params"),
    default=None,
    help="Parameter file whose 'blasting' node gives the wall and path "
    "(default: the ANBOT cell's, as config/params/anbot.yaml).",
)
@click.option("--duration", type=float, default=None, help="Stop after this many seconds.")
@click.option(
    "--bag",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="Instead of serving: copy this bag to -o with the frames and scene added.",
)
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path),
    default=None,
    help="MCAP file written by --bag.",
)
def view(
    namespace: str,
    host: str,
    port: int,
    frame_rate: float,
    tf_rate: float,
    params_file: Path | None,
    duration: float | None,
    bag: Path | None,
    output: Path | None,
) -> None:
    """Bridge a cell (all topics under NAMESPACE, plus /diagnostics) to Foxglove.

    Open Foxglove, connect to ws://HOST:PORT and load a layout of config/foxglove/. Runs in its
    own process, so it never takes CPU from the cell's nodes; Ctrl-C stops it.
    """
    from pcrc_nodes.tools.graph import ros_session, stop_on_signals
    from pcrc_nodes.view.bridge import Bridge, RequestListener, ServerLog, ViewConfig, start_server
    from pcrc_nodes.view.scene import CellGeometry

    if namespace and not namespace.startswith("/"):
        namespace = "/" + namespace
    geometry = CellGeometry.from_params_file(params_file) if params_file else None
    if bag is not None:
        from pcrc_nodes.view.export import export_bag

        if output is None:
            raise click.UsageError("--bag needs -o OUT.mcap")
        res = export_bag(
            bag, output, namespace=namespace or "/anbot", tf_rate=tf_rate, geometry=geometry
        )
        click.echo(
            f"{res.path}: {res.copied} messages copied, {res.transforms} frame transforms and"
            f" scenes added (open it in Foxglove with a layout of config/foxglove/)"
        )
        return
    config = ViewConfig(namespace, host, port, frame_rate, tf_rate, geometry=geometry)
    if host not in ("127.0.0.1", "localhost", "::1"):
        click.echo(
            f"pcrc view: warning: listening on {host}: the cell's data is readable from other"
            " hosts, with no authentication (the default 127.0.0.1 keeps it on this machine)",
            err=True,
        )
    server_log = ServerLog.install(lambda line: click.echo(f"pcrc view: {line}", err=True))
    requests: queue.SimpleQueue[tuple[str, int, int]] = queue.SimpleQueue()
    server = start_server(config, RequestListener(requests))  # BindError -> exit 2, graph untouched
    stop = threading.Event()
    try:
        with (
            stop_on_signals(stop),
            ros_session(f"_pcrc_view_{os.getpid()}") as session,
        ):
            # the C++ events executor halves rclpy's cost per received message (docs/guides/composing.md)
            session.executor.remove_node(session.node)
            executor = _executor(session.context)
            executor.add_node(session.node)
            bridge = Bridge(session.node, config, requests, server_log=server_log)
            click.echo(
                f"pcrc view: serving {namespace or 'every topic'} on "
                f"ws://{host}:{server.port} (Foxglove: open connection, then a layout from "
                "config/foxglove/)",
                err=True,
            )
            end = None if duration is None else time.monotonic() + duration
            while not stop.is_set() and (end is None or time.monotonic() < end):
                executor.spin_once(timeout_sec=0.2)
            stats = bridge.stats()
            bridge.close()
            sent = sum(f for f, _ in stats.values())
            throttled = sum(d for _, d in stats.values())
            click.echo(
                f"pcrc view: forwarded {sent} messages on {len(stats)} channels, {throttled}"
                f" held back by --frame-rate, {bridge.errors} errors",
                err=True,
            )
            executor.remove_node(session.node)
            executor.shutdown(timeout_sec=1.0)
            session.executor.add_node(session.node)
    finally:
        server.stop()
    click.echo("pcrc view: stopped", err=True)
    sys.stdout.flush()
