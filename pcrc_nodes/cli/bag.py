"""`pcrc bag record | play | info`: rosbag2 bags on rclpy + rosbags (standard format: the real
``ros2 bag`` opens them, and these tools open its bags)."""

from __future__ import annotations

import math
import re
import sys
import threading
import time
from pathlib import Path

import click

from pcrc_nodes.cli.types import SECONDS
from pcrc_nodes.tools.errors import ToolError
from pcrc_nodes.tools.graph import stop_on_signals

__all__ = ["bag"]


def _err(text: str) -> None:
    click.echo(text, err=True)


def _positive_finite(
    ctx: click.Context, param: click.Parameter, value: float | None
) -> float | None:
    """--rate / --clock: a positive finite number (nan and inf played nothing and exited 0)."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise click.BadParameter(f"must be a positive finite number, got {value}")
    return value


def _regex(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    if value is not None:
        try:
            re.compile(value)
        except re.error as e:
            raise click.BadParameter(f"{value!r} is not a regular expression: {e}") from None
    return value


@click.group()
def bag() -> None:
    """Record, play and inspect rosbag2 bags (MCAP or sqlite3)."""


@bag.command()
@click.argument("topics", nargs=-1)
@click.option("-o", "--output", type=click.Path(path_type=Path), help="Bag directory to create.")
@click.option("--topics", "topic_opts", multiple=True, help="Topic to record (repeatable).")
@click.option("-a", "--all", "all_topics", is_flag=True, help="Record every topic.")
@click.option(
    "-e", "--exclude", callback=_regex, help="Regular expression of topics not to record."
)
@click.option(
    "-s", "--storage", type=click.Choice(["mcap", "sqlite3"]), default="mcap", show_default=True
)
@click.option("-d", "--duration", type=SECONDS, help="Stop after this many seconds.")
@click.option("--max-messages", type=click.IntRange(min=1), help="Stop after this many messages.")
@click.option("--use-sim-time", is_flag=True, help="Stamp messages with /clock, not wall time.")
@click.option(
    "--flush-period",
    type=SECONDS,
    default=1.0,
    show_default=True,
    help="s between writes to disk (MCAP chunk / sqlite3 commit): what a kill -9 can lose;"
    " 0: only when a 1 MiB chunk fills.",
)
def record(
    topics: tuple[str, ...],
    output: Path | None,
    topic_opts: tuple[str, ...],
    all_topics: bool,
    exclude: str | None,
    storage: str,
    duration: float | None,
    max_messages: int | None,
    use_sim_time: bool,
    flush_period: float,
) -> None:
    """Record TOPICS (or --all) into a new bag; Ctrl-C or SIGTERM stops and closes it cleanly.

    Topics that appear later are picked up when their first publisher does.
    """
    from pcrc_nodes.tools.bag_record import BagRecorder, default_bag_name

    names = [*topics, *topic_opts]
    if not names and not all_topics:
        raise click.UsageError("name topics to record, or pass --all")
    try:
        recorder = BagRecorder(
            output or Path(default_bag_name()),
            names,
            all_topics=all_topics,
            exclude=exclude,
            storage=storage,
            max_messages=max_messages,
            on_event=_err,
            use_sim_time=use_sim_time,
            flush_period=flush_period,
        )
    except ToolError as e:
        raise click.ClickException(str(e)) from None
    stop = threading.Event()
    with stop_on_signals(stop):
        try:
            recorder.start()
        except ToolError as e:
            raise click.ClickException(str(e)) from None
        _err(f"recording to {recorder.output} ({storage}); Ctrl-C to stop")
        end = None if duration is None else time.monotonic() + duration
        shown = -1
        try:
            while not stop.is_set() and not recorder.done.is_set():
                left = None if end is None else end - time.monotonic()
                if left is not None and left <= 0:
                    break
                stop.wait(1.0 if left is None else min(1.0, left))
                if recorder.message_count != shown:
                    shown = recorder.message_count
                    per = ", ".join(f"{t}: {n}" for t, n in sorted(recorder.counts.items()))
                    _err(f"recorded {shown} messages ({per})")
        finally:
            summary = recorder.stop()
    _err(f"wrote {summary.messages} messages to {summary.path}")


@bag.command()
@click.argument("bag_path", metavar="BAG", type=click.Path(exists=True, path_type=Path))
@click.option(
    "-r",
    "--rate",
    type=float,
    default=1.0,
    show_default=True,
    callback=_positive_finite,
    help="Speed factor.",
)
@click.option("--topics", multiple=True, help="Play only these topics (repeatable).")
@click.option(
    "--clock",
    type=float,
    is_flag=False,
    flag_value=40.0,
    default=None,
    metavar="[HZ]",
    callback=_positive_finite,
    help="Publish /clock from the bag time (at HZ, default 40).",
)
@click.option(
    "-p",
    "--start-paused",
    is_flag=True,
    help="Wait for ~/resume (std_srvs/Trigger) or Enter; ~/step publishes one message.",
)
@click.option("-l", "--loop/--no-loop", default=False, help="Play again from the start.")
@click.option("--node-name", default="pcrc_bag_player", show_default=True)
def play(
    bag_path: Path,
    rate: float,
    topics: tuple[str, ...],
    clock: float | None,
    start_paused: bool,
    loop: bool,
    node_name: str,
) -> None:
    """Publish BAG's messages with their recorded timing scaled by --rate.

    Control while playing: services ~/pause, ~/resume, ~/toggle_paused, ~/step
    (std_srvs/Trigger); on a terminal, Enter toggles pause and ``s`` + Enter steps.
    """
    from pcrc_nodes.tools.bag_play import BagPlayer

    try:
        player = BagPlayer(
            bag_path,
            rate=rate,
            topics=topics or None,
            clock_hz=clock,
            start_paused=start_paused,
            loop=loop,
            node_name=node_name,
        )
    except ToolError as e:
        raise click.ClickException(str(e)) from None
    stop = threading.Event()
    with stop_on_signals(stop):
        try:
            player.start()
        except ToolError as e:
            raise click.ClickException(str(e)) from None
        try:
            if sys.stdin.isatty():
                threading.Thread(target=_keys, args=(player,), daemon=True).start()
            if start_paused:
                _err(f"paused: call /{node_name}/resume (std_srvs/Trigger) or press Enter")
            while not stop.is_set() and not player.wait(1.0):
                done = sum(player.published.values())
                _err(f"{'[PAUSED] ' if player.paused else ''}published {done} messages")
        finally:
            player.stop()
    if player.error is not None:
        raise click.ClickException(player.error)
    _err(f"played {sum(player.published.values())} messages")


def _keys(player: object) -> None:
    """Terminal control: Enter toggles pause, ``s`` + Enter steps one message."""
    from pcrc_nodes.tools.bag_play import BagPlayer

    assert isinstance(player, BagPlayer)
    for line in sys.stdin:
        if line.strip().lower() == "s":
            player.step()
        elif player.paused:
            player.resume()
        else:
            player.pause()


@bag.command()
@click.argument("bag_path", metavar="BAG", type=click.Path(exists=True, path_type=Path))
def info(bag_path: Path) -> None:
    """Print BAG's files, size, storage, duration, start/end and per-topic counts and types."""
    from pcrc_nodes.tools.bag_info import format_bag_info, read_bag_info

    try:
        click.echo(format_bag_info(read_bag_info(bag_path)))
    except ToolError as e:
        raise click.ClickException(str(e)) from None


@bag.command()
@click.argument("bag_path", metavar="DIR", type=click.Path(exists=True, path_type=Path))
def reindex(bag_path: Path) -> None:
    """Rebuild DIR's metadata.yaml (and the MCAP summary) from what is on disk, e.g. after a
    recorder was killed; the damaged MCAP file is kept as <file>.orig."""
    from pcrc_nodes.bags.io.reindex import reindex as rebuild

    try:
        s = rebuild(bag_path)
    except ToolError as e:
        raise click.ClickException(str(e)) from None
    per = ", ".join(f"{t}: {n}" for t, n in sorted(s.per_topic.items()))
    tail = f"; {s.dropped_bytes} bytes of a cut-off tail dropped" if s.dropped_bytes else ""
    bad = ""
    if s.dropped_chunks:
        at, why = s.dropped_chunks[0]
        bad = (
            f"; {len(s.dropped_chunks)} of {s.chunks} chunks dropped, unreadable (first at byte"
            f" {at}: {why})"
        )
    _err(f"reindexed {s.path} ({s.storage}): kept {s.messages} messages ({per}){bad}{tail}")
