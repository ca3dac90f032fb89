"""Click parameter types shared by the commands: seconds and rates that must be finite (a nan
timeout waited forever, a nan rate played nothing and exited 0)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

__all__ = ["RATE", "SECONDS", "FiniteFloat", "ShippedFile"]

if TYPE_CHECKING:
    # the installed click types ParamType by what it converts; click 8.1 (allowed) cannot subscript it
    _FloatType = click.ParamType[float, Any]
    _PathType = click.ParamType[Path, Any]
else:
    _FloatType = click.ParamType
    _PathType = click.ParamType


class FiniteFloat(_FloatType):
    """A finite float ``>= 0`` (``> 0`` with ``positive``); nan and inf are usage errors."""

    def __init__(self, name: str, *, positive: bool = False) -> None:
        self.name = name
        self.positive = positive

    def convert(
        self, value: Any, param: click.Parameter | None, ctx: click.Context | None
    ) -> float:
        """The value as a float, or a usage error saying what is expected."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        bound = "> 0" if self.positive else ">= 0"
        if not math.isfinite(v) or v < 0 or (self.positive and v == 0):
            self.fail(f"expected a finite {self.name} {bound}, got {value!r}", param, ctx)
        return v


#: a duration, timeout or period in seconds
SECONDS = FiniteFloat("number of seconds")
#: a speed factor or frequency
RATE = FiniteFloat("rate", positive=True)


class ShippedFile(_PathType):
    """A config file of one kind: a path of the user's own, or the name of a shipped one
    (``anbot_role_change``; see ``pcrc config path``)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.name = f"{kind} (path or shipped name)"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Path:
        """The file's path, or a usage error naming the shipped files of the kind."""
        from pcrc_nodes.errors import ConfigError
        from pcrc_nodes.resources import find

        if isinstance(value, Path):
            return value
        try:
            path = find(str(value), self.kind)
        except ConfigError as e:
            self.fail(str(e), param, ctx)
        if path.is_dir():
            self.fail(f"{value}: is a directory, not a {self.kind} file", param, ctx)
        return path
