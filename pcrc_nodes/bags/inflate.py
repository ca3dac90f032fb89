"""Bounded decompression of MCAP chunks, for every reader of bags (pcrc's own and rosbags').

A chunk record states how many bytes it holds once decompressed (``uncompressed_size``). That
number, capped by :data:`MAX_CHUNK_BYTES`, is the bound: the data is decompressed as a stream
and refused as soon as it would give one byte more, whatever the zstd or lz4 frame header
claims. A file whose chunks together claim more than :data:`MAX_INFLATION` times the file's
own size (plus one chunk's cap) is refused before any chunk is decompressed, so a small file
cannot make a reader walk gigabytes of filler either. Refusals are :class:`InflateError`, an
:class:`~pcrc_nodes.errors.InputError`: the CLI prints one line and exits 2.

rosbags decompresses chunks through its table ``DECOMPRESSORS``;
:func:`bound_rosbags` puts :func:`inflate` in it, and :func:`check_mcap_file` is the cheap
pre-check (record headers only) the callers of rosbags run before opening a bag.
"""

from __future__ import annotations

import io
import mmap
import os
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pcrc_nodes.errors import InputError

__all__ = [
    "MAX_CHUNK_BYTES",
    "MAX_INFLATION",
    "InflateError",
    "bound_rosbags",
    "check_bag",
    "check_chunks",
    "check_mcap_file",
    "chunk_sizes",
    "inflate",
]

#: the most bytes one chunk may hold decompressed (256 MiB): rosbag2 writes chunks of about
#: 768 KiB, Foxglove's writer 1 MiB; one very large message gets a chunk of its own
MAX_CHUNK_BYTES = 256 * 2**20
#: the most the chunks of one file may claim together, as a multiple of the file's size (on
#: top of one chunk's cap); the shipped bags claim 0.9-4.3 times their size
MAX_INFLATION = 200

_MAGIC = b"\x89MCAP0\r\n"
_ROS1_MAGIC = b"#ROSBAG V2.0\n"
_OP_CHUNK, _OP_DATA_END, _OP_FOOTER = 0x06, 0x0F, 0x02
_REC = struct.Struct("<BQ")
_CHUNK = struct.Struct("<QQQI")  # message start, message end, uncompressed size, crc


class InflateError(InputError):
    """A compressed chunk would decompress to more than it may (a decompression bomb, or a
    chunk whose stated size is wrong)."""


def inflate(data: bytes, compression: str, size: int, where: str = "chunk") -> bytes:
    """``data`` decompressed (``compression``: ``""``, ``"zstd"`` or ``"lz4"``), which must give
    exactly ``size`` bytes; InflateError if ``size`` is over :data:`MAX_CHUNK_BYTES` or the data
    gives more or fewer bytes. Never holds more than ``size + 1`` bytes of output."""
    if size > MAX_CHUNK_BYTES:
        raise InflateError(
            f"{where}: claims {size} bytes decompressed, more than the limit of"
            f" {MAX_CHUNK_BYTES} (MAX_CHUNK_BYTES)"
        )
    if compression == "":
        out = data
    elif compression == "zstd":
        out = _zstd(data, size, where)
    elif compression == "lz4":
        out = _lz4(data, size, where)
    else:
        raise InflateError(f"{where}: unsupported chunk compression {compression!r}")
    if len(out) > size:
        raise InflateError(f"{where}: decompresses to more than the {size} bytes it claims")
    if len(out) < size:
        raise InflateError(f"{where}: decompresses to {len(out)} bytes, it claims {size}")
    return out


def _zstd(data: bytes, size: int, where: str) -> bytes:
    import zstandard

    try:
        # read_across_frames: a chunk may hold several frames (and skippable ones); the bytes
        # themselves as the source (not a BytesIO) let zstd read them in one go: 3x faster
        # on the shipped ANBOT bags' 1 MiB chunks
        with zstandard.ZstdDecompressor().stream_reader(data, read_across_frames=True) as r:
            out: bytes = r.read(size + 1)  # one byte more than allowed tells a liar
    except zstandard.ZstdError as e:
        raise InflateError(f"{where}: not valid zstd data ({e})") from None
    return out


def _lz4(data: bytes, size: int, where: str) -> bytes:
    import lz4.frame

    parts: list[bytes] = []
    have = 0
    rest = data
    try:
        while rest and have <= size:  # one frame after another, each bounded
            d = lz4.frame.LZ4FrameDecompressor()
            while have <= size:
                piece = d.decompress(rest, max_length=size + 1 - have)
                rest = b""
                parts.append(piece)
                have += len(piece)
                if d.eof or (not piece and d.needs_input):
                    break
            if not d.eof:
                if have > size:
                    break
                raise InflateError(f"{where}: lz4 data ends inside a frame")
            rest = d.unused_data
    except RuntimeError as e:  # lz4 raises RuntimeError for bad frames
        raise InflateError(f"{where}: not valid lz4 data ({e})") from None
    return b"".join(parts)


def _rosbags_decompressor(compression: str) -> object:
    def run(data: bytes, size: int) -> bytes:
        return inflate(data, compression, size)

    return run


class _BoundedFile(io.RawIOBase):
    """A zstd stream of a rosbag2 file-compressed bag file, read with a bound on the bytes it
    may give (:data:`MAX_INFLATION` times the compressed file, plus one chunk's cap)."""

    def __init__(self, fobj: io.BufferedReader) -> None:
        import zstandard

        self._size = os.fstat(fobj.fileno()).st_size
        self._limit = MAX_INFLATION * self._size + MAX_CHUNK_BYTES
        self._given = 0
        self._where = getattr(fobj, "name", "file")
        self._reader = zstandard.ZstdDecompressor().stream_reader(fobj, read_across_frames=True)

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        out = self._bounded_read(len(buffer))
        buffer[: len(out)] = out
        return len(out)

    def _bounded_read(self, want: int) -> bytes:
        import zstandard

        try:
            out: bytes = self._reader.read(min(want, self._limit + 1 - self._given))
        except zstandard.ZstdError as e:
            raise InflateError(f"{self._where}: not valid zstd data ({e})") from None
        self._given += len(out)
        if self._given > self._limit:
            raise InflateError(
                f"{self._where}: a file-compressed bag file decompresses to more than"
                f" {MAX_INFLATION} times its {self._size} bytes (MAX_INFLATION): refused as a"
                " decompression bomb"
            )
        return out

    def close(self) -> None:
        self._reader.close()  # type: ignore[no-untyped-call]
        super().close()


class _BoundedZstd:
    """What rosbags' rosbag2 reader uses of its ``zstd`` module, bounded: ``decompress`` (a
    message of a message-compressed bag: at most :data:`MAX_CHUNK_BYTES`) and ``open`` (a
    file of a file-compressed bag, decompressed to a temporary file: :class:`_BoundedFile`).
    rosbags' own calls trust the frame and grow without bound, in memory or on disk."""

    def decompress(self, data: bytes) -> bytes:
        out = _zstd(data, MAX_CHUNK_BYTES, "message")  # at most one byte over the cap
        if len(out) > MAX_CHUNK_BYTES:
            raise InflateError(
                f"message: a compressed message decompresses to more than {MAX_CHUNK_BYTES}"
                " bytes (MAX_CHUNK_BYTES): refused as a decompression bomb"
            )
        return out

    def open(self, fobj: io.BufferedReader, mode: str = "rb") -> io.BufferedReader:
        if mode != "rb":
            raise ValueError(f"read only, got mode {mode!r}")
        return io.BufferedReader(_BoundedFile(fobj))


def bound_rosbags() -> None:
    """Make rosbags decompress through bounded code: MCAP chunks through :func:`inflate`, and
    rosbag2's message and file compression through :class:`_BoundedZstd` (its own
    decompressors trust the frame and grow without bound). Idempotent; every rosbags reader in
    this process is then bounded."""
    from rosbags.rosbag2 import reader, storage_mcap

    table = storage_mcap.DECOMPRESSORS
    for name in ("", "zstd", "lz4"):
        if getattr(table.get(name), "__module__", None) != __name__:
            table[name] = _rosbags_decompressor(name)  # type: ignore[assignment]
    if not isinstance(getattr(reader, "zstd", None), _BoundedZstd):
        reader.zstd = _BoundedZstd()  # type: ignore[assignment,attr-defined]


def chunk_sizes(blob: bytes | mmap.mmap) -> Iterator[tuple[int, int]]:
    """(byte offset, claimed uncompressed size) of each chunk record in the data section of
    the MCAP bytes ``blob``; stops quietly at a record that runs past the end."""
    pos = len(_MAGIC)
    n = len(blob)
    while pos + 9 <= n:
        op, length = _REC.unpack_from(blob, pos)
        if op in (_OP_DATA_END, _OP_FOOTER) or pos + 9 + length > n:
            return
        if op == _OP_CHUNK and length >= _CHUNK.size:
            yield pos, _CHUNK.unpack_from(blob, pos + 9)[2]
        pos += 9 + length


def check_chunks(blob: bytes | mmap.mmap, where: str) -> None:
    """InflateError if a chunk of the MCAP bytes ``blob`` claims more than
    :data:`MAX_CHUNK_BYTES`, or all of them together more than :data:`MAX_INFLATION` times
    the file's size (plus one chunk's cap). Reads the record headers only."""
    total = 0
    for pos, claimed in chunk_sizes(blob):
        if claimed > MAX_CHUNK_BYTES:
            raise InflateError(
                f"{where}: chunk at byte {pos} claims {claimed} bytes decompressed, more than"
                f" the limit of {MAX_CHUNK_BYTES} (MAX_CHUNK_BYTES)"
            )
        total += claimed
    limit = MAX_INFLATION * len(blob) + MAX_CHUNK_BYTES
    if total > limit:
        raise InflateError(
            f"{where}: its chunks claim {total} bytes decompressed, more than {MAX_INFLATION}"
            f" times the file's {len(blob)} bytes (MAX_INFLATION): refused as a decompression"
            " bomb"
        )


def check_mcap_file(path: Path) -> None:
    """:func:`check_chunks` on the MCAP file ``path`` (mapped, not loaded): the pre-check
    before rosbags opens it. Files that are not MCAP, or unreadable, are left to rosbags."""
    try:
        with path.open("rb") as fh:
            if path.stat().st_size < len(_MAGIC):
                return
            with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as blob:
                if blob[: len(_MAGIC)] == _MAGIC:
                    check_chunks(blob, str(path))
    except OSError:
        return  # rosbags names what cannot be read


def check_bag(path: Path) -> None:
    """:func:`bound_rosbags`, then :func:`check_mcap_file` on each MCAP file of bag ``path``
    (a directory or one ``.mcap`` file): call before handing a bag to rosbags. A ROS 1 bag
    is refused: rosbags would read it (its bz2 and lz4 chunks unbounded), and pcrc's contract is
    rosbag2's."""
    bound_rosbags()
    if path.is_file():
        try:
            with path.open("rb") as fh:
                head = fh.read(len(_ROS1_MAGIC))
        except OSError:
            head = b""
        if head == _ROS1_MAGIC:
            raise InputError(
                f"{path}: a ROS 1 bag; pcrc reads rosbag2 bags (MCAP or SQLite 3): convert it"
                f" first, e.g. rosbags-convert --src {path.name} --dst {path.stem}"
            )
    files = [path] if path.is_file() else sorted(path.glob("*.mcap")) if path.is_dir() else []
    for f in files:
        if f.suffix == ".mcap":
            check_mcap_file(f)
