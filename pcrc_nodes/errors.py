"""Errors raised by pcrc: every one says what was wrong, where, and what was expected."""

from __future__ import annotations

__all__ = ["CONFIG_EXIT_CODE", "ConfigError", "InputError", "PcrcError"]

#: The exit status of a process stopped by a configuration error (one line naming the
#: parameter): the supervisor never restarts it, and a CLI exits with it (click's usage code).
CONFIG_EXIT_CODE = 2


class PcrcError(Exception):
    """Base class of every error pcrc raises on purpose."""


class ConfigError(PcrcError):
    """A configuration file or parameter is invalid (names file, key, value, expectation)."""


class InputError(PcrcError):
    """Input data (CSV, bag, message) is malformed (names row/column or field)."""
