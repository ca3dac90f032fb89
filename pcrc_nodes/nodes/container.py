"""``pcrc-container``: several pcrc nodes in one process and one rclpy context (one DDS
participant), spun by one executor (events by default, see ``make_executor``), as ROS 2
composition does. Each stays its own ROS node: own name, namespace, parameters (parameter
files, overrides), remappings and ``/diagnostics`` status.

    pcrc-container --group NAME --node NODE EXECUTABLE --ros-args ... [--node ...]

``EXECUTABLE`` names the node's class through :data:`pcrc_nodes.nodes.registry.COMPOSABLE`;
the ``--ros-args`` after it are that node's alone (``use_global_arguments=False``), exactly
the ones its own process would get (``pcrc_nodes.launch.cell.node_command``).

Members that subscribe the same topic share one decoding subscription
(:func:`pcrc_nodes.nodes.common.share_inputs`: every tracker of a cell would otherwise decode
every signal); ``PCRC_SHARE_INPUTS=0`` turns that off, for measuring what it saves
(``benchmarks/load.py``).
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.context import Context
from rclpy.node import Node

from pcrc_nodes.errors import CONFIG_EXIT_CODE, ConfigError, PcrcError
from pcrc_nodes.nodes.common import run_nodes, share_inputs
from pcrc_nodes.nodes.registry import COMPOSABLE

__all__ = ["Member", "main", "parse_members", "share_clock"]


@dataclass(frozen=True)
class Member:
    """One node of the group: its name, its executable and its own ROS arguments."""

    name: str
    executable: str
    ros_args: tuple[str, ...]

    def factory(self, context: Context | None = None) -> Callable[[], Node]:
        """Builds the node in ``context`` (default: the process's) with only its own
        arguments."""
        module, cls_name = COMPOSABLE[self.executable].split(":")
        cls: Callable[..., Node] = getattr(importlib.import_module(module), cls_name)
        args = list(self.ros_args)
        name = self.name

        def build() -> Node:
            try:
                return cls(context=context, cli_args=args, use_global_arguments=False)
            except PcrcError as e:  # in a group, the one error line says whose it is
                if name in str(e):
                    raise
                raise ConfigError(f"{name}: {e}") from None

        return build


def parse_members(argv: Sequence[str]) -> tuple[str, list[Member]]:
    """The group name and its members from the command line (see the module docstring)."""
    args = list(argv)
    if len(args) < 2 or args[0] != "--group":
        raise ConfigError(
            "usage: pcrc-container --group NAME --node NODE EXECUTABLE --ros-args ..."
        )
    group, rest = args[1], args[2:]
    members: list[Member] = []
    chunks: list[list[str]] = []
    for a in rest:
        if a == "--node":
            chunks.append([])
        elif not chunks:
            raise ConfigError(f"pcrc-container: expected --node before {a!r}")
        else:
            chunks[-1].append(a)
    for c in chunks:
        if len(c) < 2:
            raise ConfigError(f"pcrc-container: --node needs NODE EXECUTABLE, got {c}")
        if c[1] not in COMPOSABLE:
            raise ConfigError(
                f"pcrc-container: {c[1]!r} cannot be composed (composable: {', '.join(COMPOSABLE)})"
            )
        members.append(Member(c[0], c[1], tuple(c[2:])))
    if not members:
        raise ConfigError(f"pcrc-container {group}: no --node given")
    return group, members


def share_clock(nodes: Sequence[Node]) -> int:
    """Let the members on sim time that read the same ``/clock`` (after remapping) share one
    ``/clock`` subscription, as their own processes could not: the first one's time source
    drives the others' clocks, and theirs unsubscribe. Each message then wakes the group once,
    not once per node. Returns how many subscriptions were saved (0 if rclpy's time source
    does not look as expected: then every node keeps its own)."""
    leaders: dict[str, Any] = {}
    saved = 0
    for node in nodes:
        ts = getattr(node, "_time_source", None)
        clocks = getattr(ts, "_associated_clocks", None)
        if ts is None or clocks is None or not ts.ros_time_is_active:
            continue
        topic = node.resolve_topic_name("/clock")
        leader = leaders.setdefault(topic, ts)
        if leader is ts:
            continue
        ts.detach_node()  # drops this node's /clock subscription
        clocks.discard(node.get_clock())
        leader.attach_clock(node.get_clock())
        saved += 1
    return saved


def main(args: list[str] | None = None) -> int:
    """Entry point (``pcrc-container``)."""
    argv = sys.argv[1:] if args is None else args
    try:
        _group, members = parse_members(argv)
    except ConfigError as e:
        print(f"pcrc node: error: {e}", file=sys.stderr)
        return CONFIG_EXIT_CODE
    return run_nodes([m.factory() for m in members], [sys.argv[0]], setup=_share)


def _share(nodes: list[Node]) -> None:
    """One /clock subscription per clock topic, one subscription per input topic."""
    share_clock(nodes)
    if os.environ.get("PCRC_SHARE_INPUTS", "1") != "0":
        share_inputs(nodes)


if __name__ == "__main__":
    sys.exit(main())
