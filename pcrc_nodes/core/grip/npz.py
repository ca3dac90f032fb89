"""Reading ``.npz`` files with bounds: only the members asked for, each checked before it is read.

``numpy.load`` of an ``.npz`` trusts the file: it reads whatever member is asked for, and
allocates what the member's ``.npy`` header declares before reading a byte of it (a header
declaring 10^13 elements is a MemoryError; a deflated member of gigabytes of zeros is read in
full). Here each wanted member's zip entry must declare at most :data:`MAX_MEMBER_BYTES`
(zip reading never gives more than the entry declares), its ``.npy`` header is parsed on its
own, and its dtype and shape must fit before the array is read; members nobody asked for are
never opened. Refusals are :class:`NpzError` (a ValueError), which the readers of model and
data files turn into their own one-line errors.
"""

from __future__ import annotations

import zipfile
from collections.abc import Collection, Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_FILE_BYTES", "MAX_MEMBER_BYTES", "NpzError", "member_names", "read_members"]

#: the most bytes one member may hold decompressed (128 MiB: 800 000 frames of 10x16 bytes,
#: 80 times the thesis's LF data set of one subject)
MAX_MEMBER_BYTES = 128 * 2**20
#: the most bytes all members read from one file may hold together
MAX_FILE_BYTES = 256 * 2**20


class NpzError(ValueError):
    """An .npz member that cannot or may not be read (names the member and the reason)."""


def _header(fh: Any, name: str) -> tuple[tuple[int, ...], np.dtype[Any]]:
    try:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):
            shape, _fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise NpzError(f"{name}: .npy format version {version} is not supported")
    except (ValueError, SyntaxError, EOFError, OSError) as e:
        if isinstance(e, NpzError):
            raise
        raise NpzError(f"{name}: not a valid .npy header ({e})") from None
    return tuple(int(n) for n in shape), dtype


def member_names(path: Path) -> list[str]:
    """The array names an .npz holds (from its directory: nothing is decompressed)."""
    with zipfile.ZipFile(path) as zf:
        return [n.removesuffix(".npy") for n in zf.namelist()]


def read_members(
    path: Path,
    names: Iterable[str],
    *,
    kinds: str = "biuf",
    optional: Collection[str] = (),
    text: Collection[str] = (),
) -> dict[str, NDArray[Any]]:
    """The arrays ``names`` of the .npz ``path`` (those in ``optional`` may be missing), each
    with a dtype of a kind in ``kinds`` (``text`` members: a unicode string); NpzError says
    which member is missing, too large, of the wrong dtype or damaged. OSError and
    zipfile.BadZipFile pass through (the caller names the file)."""
    out: dict[str, NDArray[Any]] = {}
    total = 0
    with zipfile.ZipFile(path) as zf:
        present = {n.removesuffix(".npy"): n for n in zf.namelist()}
        for name in names:
            if name not in present:
                if name in optional:
                    continue
                raise NpzError(f"{name}: missing")
            info = zf.getinfo(present[name])
            if info.file_size > MAX_MEMBER_BYTES:
                raise NpzError(
                    f"{name}: {info.file_size} bytes decompressed, more than the limit of"
                    f" {MAX_MEMBER_BYTES} (MAX_MEMBER_BYTES)"
                )
            with zf.open(info) as fh:
                shape, dtype = _header(fh, name)
                want = "U" if name in text else kinds
                if dtype.hasobject or dtype.kind not in want or dtype.fields is not None:
                    raise NpzError(f"{name}: dtype {dtype}, expected one of kind {want!r}")
                if any(n < 0 for n in shape):
                    raise NpzError(f"{name}: negative shape {shape}")
                size = int(np.prod(shape, dtype=object)) * dtype.itemsize
                if size > MAX_MEMBER_BYTES or size > info.file_size:
                    raise NpzError(
                        f"{name}: shape {shape} of {dtype} needs {size} bytes, the member holds"
                        f" {info.file_size} (limit {MAX_MEMBER_BYTES}, MAX_MEMBER_BYTES)"
                    )
                total += size
                if total > MAX_FILE_BYTES:
                    raise NpzError(
                        f"{name}: the arrays read need more than {MAX_FILE_BYTES} bytes in all"
                        " (MAX_FILE_BYTES)"
                    )
            with zf.open(info) as fh:
                try:
                    out[name] = np.lib.format.read_array(fh, allow_pickle=False)
                except (ValueError, EOFError, OSError, zipfile.BadZipFile) as e:
                    raise NpzError(f"{name}: damaged ({e})") from None
    return out
