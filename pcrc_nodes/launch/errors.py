"""Errors of the launcher (``pcrc up``, live sessions): a node that died, a cell that did not
come up or finish in time. Each is a :class:`PcrcError`, so the CLI prints one clear message
and exits non-zero instead of a traceback."""

from __future__ import annotations

from pathlib import Path

from pcrc_nodes.errors import CONFIG_EXIT_CODE, PcrcError

__all__ = ["CellTimeoutError", "LaunchError", "NodeDiedError"]


class LaunchError(PcrcError):
    """A cell could not be brought up or kept up."""


class NodeDiedError(LaunchError):
    """A node exited and the cell's policy does not restart it (or it exited for a
    configuration error, which is never restarted); quotes the end of its log."""

    def __init__(self, name: str, code: int, log: Path, nodes: tuple[str, ...] = ()) -> None:
        self.what = (
            f"group {name!r} ({', '.join(nodes)})"
            if nodes and nodes != (name,)
            else f"node {name!r}"
        )
        tail = ""
        if log.exists():
            tail = "\n".join(log.read_text(errors="replace").splitlines()[-8:])
        why = (
            "a configuration error (not restarted)"
            if code == CONFIG_EXIT_CODE
            else f"exit code {code}"
        )
        super().__init__(f"{self.what} exited with code {code}: {why} (log {log}):\n{tail}")
        self.name = name
        self.code = code
        self.log = log

    @property
    def config_error(self) -> bool:
        """The node stopped for a configuration error (exit code 2)."""
        return self.code == CONFIG_EXIT_CODE


class CellTimeoutError(LaunchError):
    """A cell, or a step of a live session, did not get where it should within its deadline."""
