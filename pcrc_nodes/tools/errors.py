"""Errors raised by the topic, node and bag tools."""

from __future__ import annotations

from pcrc_nodes.errors import PcrcError

__all__ = [
    "BadNameError",
    "BagError",
    "FieldError",
    "ToolError",
    "TopicNotFoundError",
    "UnknownTypeError",
]


class ToolError(PcrcError):
    """Base class of the tools' errors."""


class TopicNotFoundError(ToolError):
    """A topic did not appear in the graph (with a publisher and a type) before the deadline."""


class UnknownTypeError(ToolError):
    """A message type named by the graph or a bag is not importable / not describable."""


class FieldError(ToolError):
    """A ``--field`` path does not name a field of the message."""


class BadNameError(ToolError):
    """A topic or node name breaks the ROS naming rules (a usage error)."""


class BagError(ToolError):
    """A bag cannot be written, opened or played (names the path and the reason)."""
