"""Errors of the grip package."""

from __future__ import annotations

from pcrc_nodes.errors import PcrcError

__all__ = ["ModelError"]


class ModelError(PcrcError):
    """A saved orientation model cannot be used (unreadable, wrong kind, version mismatch)."""
