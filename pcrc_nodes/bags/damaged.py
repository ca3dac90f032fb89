"""Damaged bags get one line: the errors rosbags, struct, numpy and the decompressors raise on
bytes that are not what they claim, turned into an :class:`~pcrc_nodes.errors.InputError` that
names the bag and the reason (exit 2), never an internal error (exit 70)."""

from __future__ import annotations

import functools
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pcrc_nodes.bags.inflate import InflateError
from pcrc_nodes.errors import InputError, PcrcError

__all__ = ["damaged_bag", "library_errors", "reason"]


@functools.lru_cache(maxsize=1)
def library_errors() -> tuple[type[BaseException], ...]:
    """What readers raise on a damaged file: rosbags' own errors, and what its CDR, MCAP and
    sqlite3 code lets through on a cut-off file or a lying length (a length of 2**32 - 1
    allocates gigabytes: MemoryError)."""
    import sqlite3

    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag2 import ReaderError
    from rosbags.serde import SerdeError

    return (
        AnyReaderError,
        ReaderError,
        SerdeError,
        sqlite3.DatabaseError,
        struct.error,
        ValueError,  # UnicodeDecodeError, zstd and numpy errors among them
        IndexError,
        KeyError,
        EOFError,
        MemoryError,
        OverflowError,
        RecursionError,
        AssertionError,  # rosbags asserts on record layouts
        RuntimeError,  # lz4
    )


def reason(e: BaseException) -> str:
    """One line for a library's error: its message, or its type when the message is empty."""
    if isinstance(e, MemoryError):
        return "a length or size in it asks for more memory than there is (MemoryError)"
    text = " ".join(str(e).split())
    text = text if len(text) <= 200 else text[:200] + "..."
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


@contextmanager
def damaged_bag(path: Path | str, what: str = "not a readable rosbag2 bag") -> Iterator[None]:
    """Inside the block, a library's error on a damaged bag becomes an InputError naming
    ``path``; pcrc's own errors pass through."""
    try:
        yield
    except InflateError as e:  # rosbags' chunks are bounded without knowing the file
        if str(e).startswith(str(path)):
            raise
        raise InflateError(f"{path}: {e}") from None
    except PcrcError:
        raise
    except library_errors() as e:
        raise InputError(f"{path}: {what}: {reason(e)}") from None
