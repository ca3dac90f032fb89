"""`pcrc node list`: the nodes in the graph, like ``ros2 node list``."""

from __future__ import annotations

import click

from pcrc_nodes.cli.topic import discover, tool_session
from pcrc_nodes.cli.types import SECONDS

__all__ = ["node"]


@click.group()
def node() -> None:
    """Inspect the nodes in the graph (works against any ROS 2 node)."""


@node.command("list")
@click.option("-a", "--all", "show_all", is_flag=True, help="Also list hidden nodes.")
@click.option("-c", "--count-nodes", is_flag=True, help="Print only the number of nodes.")
@click.option(
    "--spin-time", type=SECONDS, default=1.0, show_default=True, help="Seconds of discovery."
)
def list_(show_all: bool, count_nodes: bool, spin_time: float) -> None:
    """Print the fully qualified names of the nodes (ROS_DOMAIN_ID from the environment)."""
    from pcrc_nodes.tools.graph import node_names

    with tool_session("node_list") as (session, _):
        discover(session, spin_time)
        names = [
            n
            for n in node_names(session.node)
            if show_all or not n.rsplit("/", 1)[-1].startswith("_")
        ]
        if count_nodes:
            click.echo(str(len(names)))
        for name in [] if count_nodes else names:
            click.echo(name)
