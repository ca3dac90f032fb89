"""Errors of the wire contract."""

from __future__ import annotations

__all__ = ["MessageError"]


class MessageError(ValueError):
    """A message failed validation; ``reason`` is a short, countable category."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
        self.detail = detail
