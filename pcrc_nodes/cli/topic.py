"""`pcrc topic list | info | echo | hz`: ros2 topic's everyday verbs, on rclpy alone."""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager

import click

from pcrc_nodes.cli.types import SECONDS
from pcrc_nodes.tools.errors import BadNameError, ToolError
from pcrc_nodes.tools.graph import RosSession, ros_session, spin_until, stop_on_signals

__all__ = ["discover", "tool_session", "topic"]

_RELIABILITY = click.Choice(["auto", "reliable", "best_effort", "system_default"])
_DURABILITY = click.Choice(["auto", "volatile", "transient_local", "system_default"])


@contextmanager
def tool_session(verb: str) -> Iterator[tuple[RosSession, threading.Event]]:
    """A hidden node for one CLI verb, with Ctrl-C / SIGTERM turned into a stop event and the
    tools' errors turned into a clear message and exit status 1."""
    stop = threading.Event()
    try:
        with (
            stop_on_signals(stop),
            ros_session(f"_pcrc_{verb}_{os.getpid()}") as session,
        ):
            yield session, stop
    except BadNameError as e:
        raise click.UsageError(str(e)) from None
    except ToolError as e:
        raise click.ClickException(str(e)) from None


def discover(session: RosSession, spin_time: float) -> None:
    """Spin for ``spin_time`` seconds so discovery fills the graph cache."""
    spin_until(session.executor, lambda: False, spin_time)


@click.group()
def topic() -> None:
    """List, echo and measure topics (works against any ROS 2 node)."""


@topic.command("list")
@click.option("-t", "--show-types", is_flag=True, help="Show each topic's type.")
@click.option("-a", "--include-hidden-topics", is_flag=True, help="Also list hidden topics.")
@click.option(
    "--spin-time", type=SECONDS, default=1.0, show_default=True, help="Seconds of discovery."
)
def list_(show_types: bool, include_hidden_topics: bool, spin_time: float) -> None:
    """Print the topics in the graph (ROS_DOMAIN_ID from the environment)."""
    from pcrc_nodes.tools.graph import topic_names_and_types

    with tool_session("topic_list") as (session, _):
        discover(session, spin_time)
        for row in topic_names_and_types(session.node, include_hidden=include_hidden_topics):
            click.echo(f"{row.name} [{row.type}]" if show_types else row.name)


@topic.command()
@click.argument("topic_name", metavar="TOPIC")
@click.option("-v", "--verbose", is_flag=True, help="Each endpoint's node and QoS.")
@click.option(
    "--spin-time",
    type=SECONDS,
    default=2.0,
    show_default=True,
    help="Longest wait for the topic to be discovered.",
)
def info(topic_name: str, verbose: bool, spin_time: float) -> None:
    """Print TOPIC's type and its publisher and subscription counts (like ros2 topic info)."""
    from pcrc_nodes.tools.graph import describe_topic, resolve_topic

    with tool_session("topic_info") as (session, stop):
        name = resolve_topic(session.node, topic_name)
        node = session.node

        def known() -> bool:
            # endpoints can be discovered before the node that owns them is named
            ends = [
                *node.get_publishers_info_by_topic(name),
                *node.get_subscriptions_info_by_topic(name),
            ]
            return bool(ends) and not any(
                e.node_name.startswith("_NODE_NAME_UNKNOWN") for e in ends
            )

        spin_until(session.executor, known, spin_time, stop=stop)
        click.echo(describe_topic(session.node, topic_name, verbose=verbose))


@topic.command()
@click.argument("topic_name", metavar="TOPIC")
@click.option("--once", is_flag=True, help="Print the first message and exit.")
@click.option("--count", type=click.IntRange(min=1), help="Exit after this many messages.")
@click.option("--field", help="Print only this field (dotted path, e.g. header.stamp.sec).")
@click.option(
    "--timeout",
    type=SECONDS,
    default=10.0,
    show_default=True,
    help="Seconds to wait for the topic to appear (and, with --once/--count, for the messages).",
)
@click.option("--qos-reliability", type=_RELIABILITY, default="auto", show_default=True)
@click.option("--qos-durability", type=_DURABILITY, default="auto", show_default=True)
@click.option("--qos-depth", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--full-length", "-l", is_flag=True, help="Do not cut long strings and arrays.")
@click.option("--no-arr", is_flag=True, help="Print array sizes instead of their contents.")
def echo(
    topic_name: str,
    once: bool,
    count: int | None,
    field: str | None,
    timeout: float,
    qos_reliability: str,
    qos_durability: str,
    qos_depth: int,
    full_length: bool,
    no_arr: bool,
) -> None:
    """Print TOPIC's messages as YAML, separated by ``---`` (type read from the graph)."""
    from pcrc_nodes.tools.echo import EchoOptions
    from pcrc_nodes.tools.echo import echo as run_echo

    options = EchoOptions(
        topic=topic_name,
        limit=1 if once else count,
        field=field,
        timeout=timeout,
        reliability=qos_reliability,
        durability=qos_durability,
        depth=qos_depth,
        truncate_length=None if full_length else 128,
        no_arr=no_arr,
    )
    with tool_session("topic_echo") as (session, stop):
        run_echo(session, options, lambda text: click.echo(text, nl=False), stop)


@topic.command()
@click.argument("topic_name", metavar="TOPIC")
@click.option("-w", "--window", type=click.IntRange(min=2), default=10000, show_default=True)
@click.option("--count", type=click.IntRange(min=2), help="Exit after this many messages.")
@click.option("--duration", type=SECONDS, help="Exit after this many seconds.")
@click.option(
    "--timeout", type=SECONDS, default=10.0, show_default=True, help="Wait this long for TOPIC."
)
@click.option("--qos-reliability", type=_RELIABILITY, default="auto", show_default=True)
def hz(
    topic_name: str,
    window: int,
    count: int | None,
    duration: float | None,
    timeout: float,
    qos_reliability: str,
) -> None:
    """Print TOPIC's average receive rate and gap statistics every second."""
    from pcrc_nodes.tools.hz import hz as run_hz

    with tool_session("topic_hz") as (session, stop):
        run_hz(
            session,
            topic_name,
            lambda text: click.echo(text, nl=False),
            window=window,
            count=count,
            duration=duration,
            timeout=timeout,
            reliability=qos_reliability,
            stop=stop,
        )
