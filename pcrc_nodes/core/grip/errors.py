"""Errors of the grip package."""

from __future__ import annotations

from pcrc_nodes.errors import InputError, PcrcError

__all__ = ["DataError", "ModelError", "PluginError"]


class ModelError(PcrcError):
    """A saved orientation model cannot be used (unreadable, unsafe, wrong kind, incompatible)."""


class DataError(InputError):
    """Orientation data (an .npz, a labels CSV, a bag of frames) is malformed or unusable."""


class PluginError(PcrcError):
    """A frame-source plugin (``module:Class``) cannot be loaded or does not fit ``FrameSource``."""
