"""Errors raised by the Foxglove bridge."""

from __future__ import annotations

from pcrc_nodes.errors import PcrcError

__all__ = ["BindError", "ViewError"]


class ViewError(PcrcError):
    """Base class of the bridge's errors."""


class BindError(ViewError):
    """The WebSocket server cannot listen on the requested address (names host, port, reason)."""
