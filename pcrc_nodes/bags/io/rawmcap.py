"""The raw messages of MCAP files, per topic, as offsets into one buffer (no decoding).

A small reader of the MCAP container (https://mcap.dev/spec): it scans the data section once,
decompresses the chunks (zstd, lz4 or none, checking their CRC), and keeps, for each channel
of interest, each message's log time and where its payload sits in the concatenation of the
chunk records. A replay then decodes whole topics at once (:mod:`pcrc_msgs_py.cdr.columns`)
instead of building one object per message, and skips rosbags' metadata parsing, which on the
shipped bags costs more than reading them.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.bags.inflate import check_chunks, inflate
from pcrc_nodes.errors import InputError

__all__ = ["McapError", "RawBag", "RawTopic", "read_mcap"]

MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 0x02, 0x03, 0x04, 0x05, 0x06
_OP_MESSAGE_INDEX, _OP_STATISTICS, _OP_DATA_END = 0x07, 0x0B, 0x0F
_REC = struct.Struct("<BQ")
#: a record header and, for a message record, channel id, sequence and log time
_HEAD = struct.Struct("<BQHIQ")
_CHUNK = struct.Struct("<QQQI")  # start, end, uncompressed size, crc
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")


class McapError(InputError):
    """An MCAP file this reader cannot read (the caller may fall back to rosbags)."""


@dataclass
class RawTopic:
    """The messages of one topic, in log-time order: payload ``k`` is
    ``RawBag.data[starts[k]:ends[k]]``."""

    topic: str
    msgtype: str
    log_times: NDArray[np.int64]
    starts: NDArray[np.int64]
    ends: NDArray[np.int64]


@dataclass
class RawBag:
    """Every chunk's records, concatenated, and the wanted topics' messages in them;
    ``start_ns`` and ``end_ns`` are the first and last log times of any message."""

    data: bytes
    topics: dict[str, RawTopic] = field(default_factory=dict)
    start_ns: int = 0
    end_ns: int = 0


def _string(buf: bytes | memoryview, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    return bytes(buf[pos + 4 : pos + 4 + n]).decode("utf-8"), pos + 4 + n


class _IndexMismatchError(Exception):
    """The message indexes do not account for every message: scan again without them."""


def _summary(blob: bytes) -> tuple[list[tuple[int, int]], int] | None:
    """Where the summary's schema and channel records are, and the Statistics record's message
    count, or None if the file has no summary with statistics."""
    fpos = len(blob) - len(MAGIC) - 29  # the footer record: 9 bytes of header, 20 of content
    if fpos < len(MAGIC) or not blob.endswith(MAGIC):
        return None
    op, length = _REC.unpack_from(blob, fpos)
    (start,) = _U64.unpack_from(blob, fpos + 9)
    if op != _OP_FOOTER or length != 20 or not len(MAGIC) <= start < fpos:
        return None
    records, count, pos = [], None, start
    while pos + 9 <= fpos:
        op, length = _REC.unpack_from(blob, pos)
        if op in (_OP_SCHEMA, _OP_CHANNEL):
            records.append((pos, pos + 9 + length))
        elif op == _OP_STATISTICS:
            (count,) = _U64.unpack_from(blob, pos + 9)
        pos += 9 + length
    return (records, count) if count is not None and pos == fpos else None


class _Scan:
    """State of one scan: channels and schemas seen, message positions per channel. With
    ``indexed``, a chunk followed by message-index records is not walked: its wanted messages
    are found at the indexed offsets, all at once."""

    def __init__(self, path: Path, wanted: Callable[[str], bool], indexed: bool = False) -> None:
        self.path = path
        self.wanted = wanted
        self.indexed = indexed
        #: chunk not yet read (base in the joined data, its records), with its indexes
        self.pending: tuple[int, bytes, dict[int, np.ndarray]] | None = None
        #: per channel, messages found by index: (log times, starts, ends)
        self.found: dict[int, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
        #: index entries of wanted channels not yet checked against their records: (channel,
        #: entries, chunk base in the joined data, chunk size); :meth:`check_indexed` checks
        #: them all at once, once the scan's data is joined
        self.unchecked: list[tuple[int, np.ndarray, int, int]] = []
        #: log times of indexed messages, for ``first`` and ``last``
        self.indexed_times: list[np.ndarray] = []
        self.counted = 0  # messages seen, walked or indexed
        self.schemas: dict[int, str] = {}
        self.channels: dict[int, tuple[str, int]] = {}
        self.keep: dict[int, bool] = {}
        self.pieces: list[bytes] = []
        self.size = 0
        self.msgs: dict[int, tuple[list[int], list[int], list[int]]] = {}
        #: log times of every message, wanted or not
        self.first = 2**64
        self.last = -1

    def records(self, buf: bytes, pos: int, end: int, base: int | None) -> int:
        """Walk the records of ``buf[pos:end]``; ``base`` is where ``buf`` starts in the joined
        data (None for the file itself, whose messages are copied into it). Returns where the
        walk stopped (at DataEnd or ``end``)."""
        keep = self.keep
        msgs = self.msgs
        head = _HEAD.unpack_from
        while pos < end:
            if pos + 9 > end:
                raise McapError(f"record header at byte {pos} runs past the end")
            if pos + 23 <= end:  # long enough to hold a message record's header
                op, length, ch, _seq, t = head(buf, pos)
            else:
                op, length = _REC.unpack_from(buf, pos)
                ch = t = -1
            body = pos + 9
            nxt: int = body + length
            if nxt > end:
                raise McapError(f"record of {length} bytes at byte {pos} runs past the end")
            if base is None and self.pending is not None:
                if op == _OP_MESSAGE_INDEX:
                    (cid,) = _U16.unpack_from(buf, body)
                    (n,) = _U32.unpack_from(buf, body + 2)
                    if n % 16 or body + 6 + n > nxt:
                        raise McapError(f"message index of {n} bytes at byte {pos}")
                    entries = np.frombuffer(buf, "<u8", n // 8, body + 6).reshape(-1, 2)
                    self.pending[2][cid] = entries
                    pos = nxt
                    continue
                self._flush()
            if op == _OP_MESSAGE:
                if length < 22:
                    raise McapError(f"message record of {length} bytes at byte {pos}")
                self.counted += 1
                if t < self.first:
                    self.first = t
                if t > self.last:
                    self.last = t
                if keep.get(ch, False):
                    if base is None:  # an unchunked message: copy it into the joined data
                        self.pieces.append(bytes(buf[body + 22 : nxt]))
                        start = self.size
                        self.size += length - 22
                    else:
                        start = base + body + 22
                    m = msgs[ch]
                    m[0].append(t)
                    m[1].append(start)
                    m[2].append(start + length - 22)
                elif ch not in self.channels:
                    raise McapError(f"message on unknown channel {ch} at byte {pos}")
            elif op == _OP_CHUNK:
                if base is not None:
                    raise McapError(f"nested chunk at byte {pos}")
                self._chunk(buf, body, nxt)
            elif op == _OP_CHANNEL:
                (cid,) = _U16.unpack_from(buf, body)
                (sid,) = _U16.unpack_from(buf, body + 2)
                topic, _ = _string(buf, body + 4)
                self.channels[cid] = (topic, sid)
                self.keep[cid] = self.wanted(topic)
                self.msgs.setdefault(cid, ([], [], []))
            elif op == _OP_SCHEMA:
                (sid,) = _U16.unpack_from(buf, body)
                self.schemas[sid], _ = _string(buf, body + 2)
            elif op == _OP_DATA_END and base is None:
                return nxt
            pos = nxt
        if base is None:
            self._flush()
        return pos

    def _flush(self) -> None:
        """Read the pending chunk: by its message indexes when they are there and agree with
        the records they point at, else by walking it."""
        if self.pending is None:
            return
        base, raw, indexes = self.pending
        self.pending = None
        if not indexes or any(cid not in self.channels for cid in indexes):
            self.records(raw, 0, len(raw), base)  # a channel defined inside the chunk: walk
            return
        for cid, entries in indexes.items():
            if not len(entries):
                continue
            self.counted += len(entries)
            self.indexed_times.append(entries[:, 0])
            if self.keep.get(cid, False):
                self.unchecked.append((cid, entries, base, len(raw)))

    def check_indexed(self, data: NDArray[np.uint8], offset: int) -> None:
        """Check every indexed entry against the message record it points at, in the joined
        data (this scan's part starts at ``offset``), and file them under ``found``, each
        channel in file order as a walk finds them; _IndexMismatchError if one disagrees."""
        if self.indexed_times:
            every = np.concatenate(self.indexed_times)
            self.first = min(self.first, int(every.min()))
            self.last = max(self.last, int(every.max()))
        if not self.unchecked:
            return
        # each channel in file order: by chunk, then by offset in it (chunks lie one after
        # another in the joined data, an offset within its own chunk); the parts (one per
        # chunk and channel) put in that order first, usually leave nothing to sort
        parts = sorted(self.unchecked, key=lambda p: (p[0], p[2]))
        sizes = [len(e) for _, e, _, _ in parts]
        cids = np.repeat(np.array([c for c, _, _, _ in parts], dtype=np.int64), sizes)
        table = np.concatenate([e for _, e, _, _ in parts])
        base = np.repeat(np.array([b for _, _, b, _ in parts], dtype=np.int64), sizes)
        size = np.repeat(np.array([n for _, _, _, n in parts], dtype=np.int64), sizes)
        rel = table[:, 1].astype(np.int64)  # an offset past 2**63 turns negative: refused
        if (rel < 0).any() or (rel > size - 31).any():  # (no sum that could overflow)
            raise _IndexMismatchError("an index offset past its chunk")
        limit = base + size
        at = base + rel
        same = cids[1:] == cids[:-1]
        if (at[1:][same] > at[:-1][same]).all():  # already in order
            times = table[:, 0]
        else:
            order = np.lexsort((at, cids))
            cids, times, limit, at = cids[order], table[order, 0], limit[order], at[order]
        off = offset + at
        limit = offset + limit
        # the 31 bytes of each record's header (rows of a strided view: no index array)
        head = np.lib.stride_tricks.sliding_window_view(data, 31)[off]
        length = head[:, 1:9].copy().view("<u8")[:, 0].astype(np.int64)
        ok = (
            (head[:, 0] == _OP_MESSAGE)
            & (head[:, 9:11].copy().view("<u2")[:, 0] == cids)
            & (head[:, 15:23].copy().view("<u8")[:, 0] == times)
            & (length >= 22)
            & (off + 9 + length <= limit)
        )
        if not ok.all():
            raise _IndexMismatchError("an index entry disagrees with its record")
        bounds = np.flatnonzero(np.diff(cids)) + 1
        for lo, hi in zip([0, *bounds.tolist()], [*bounds.tolist(), len(cids)], strict=True):
            self.found.setdefault(int(cids[lo]), []).append(
                (
                    times[lo:hi].astype(np.int64),
                    off[lo:hi] + 31 - offset,
                    off[lo:hi] + 9 + length[lo:hi] - offset,
                )
            )

    def _chunk(self, buf: bytes, body: int, end: int) -> None:
        _start, _end, size, crc = _CHUNK.unpack_from(buf, body)
        compression, pos = _string(buf, body + 28)
        (clen,) = _U64.unpack_from(buf, pos)
        pos += 8
        if pos + clen > end:
            raise McapError(f"chunk data at byte {pos} runs past its record")
        raw = inflate(
            bytes(buf[pos : pos + clen]),
            compression,
            size,
            f"{self.path}: chunk at byte {body - 9}",
        )
        if crc and zlib.crc32(raw) != crc:
            raise McapError(f"chunk at byte {body}: CRC mismatch")
        base = self.size
        self.pieces.append(raw)
        self.size += len(raw)
        if self.indexed:
            self.pending = (base, raw, {})  # the message indexes follow the chunk
        else:
            self.records(raw, 0, len(raw), base)


def read_mcap(paths: Sequence[Path], wanted: Callable[[str], bool]) -> RawBag:
    """The messages of the topics ``wanted`` accepts, from the MCAP files ``paths`` (one bag),
    each topic sorted by log time (stable: ties keep their order in the files); McapError
    says why a file cannot be read."""
    try:
        try:
            return _read(paths, wanted, indexed=True)
        except _IndexMismatchError:
            return _read(paths, wanted, indexed=False)
    except (struct.error, UnicodeDecodeError, ValueError, IndexError, OSError) as e:
        raise McapError(f"{', '.join(map(str, paths))}: unreadable MCAP: {e}") from None


def _read(paths: Sequence[Path], wanted: Callable[[str], bool], *, indexed: bool) -> RawBag:
    """One scan of each file; with ``indexed``, chunks are read by their message indexes where
    the file has a summary (channels, statistics) to check them against."""
    scans = []
    for path in paths:
        blob = path.read_bytes()
        if not blob.startswith(MAGIC):
            raise McapError(f"{path}: not an MCAP file")
        check_chunks(blob, str(path))
        summary = _summary(blob) if indexed else None
        scan = _Scan(path, wanted, indexed=summary is not None)
        if summary is not None:
            for a, b in summary[0]:  # channels and schemas up front
                scan.records(blob, a, b, 0)
        scan.records(blob, len(MAGIC), len(blob), None)
        if summary is not None and scan.counted != summary[1]:
            raise _IndexMismatchError(f"{path}: {scan.counted} messages, {summary[1]} counted")
        scans.append(scan)
    out = RawBag(b"".join(p for scan in scans for p in scan.pieces))
    joined = np.frombuffer(out.data, dtype=np.uint8)
    offset = 0
    for scan in scans:
        scan.check_indexed(joined, offset)
        offset += scan.size
    offset = 0
    collected: dict[str, tuple[str, list[NDArray[np.int64]], list[NDArray[np.int64]]]] = {}
    ends: dict[str, list[NDArray[np.int64]]] = {}
    for scan in scans:
        for cid in scan.channels:
            ts, ss, es = scan.msgs.get(cid, ([], [], []))
            pieces_t = [np.asarray(ts, dtype=np.int64), *(p[0] for p in scan.found.get(cid, []))]
            pieces_s = [np.asarray(ss, dtype=np.int64), *(p[1] for p in scan.found.get(cid, []))]
            pieces_e = [np.asarray(es, dtype=np.int64), *(p[2] for p in scan.found.get(cid, []))]
            if not sum(len(x) for x in pieces_t):
                continue
            topic, sid = scan.channels[cid]
            msgtype = scan.schemas.get(sid, "")
            c = collected.setdefault(topic, (msgtype, [], []))
            if c[0] != msgtype:
                raise McapError(f"topic {topic} has two types, {c[0]} and {msgtype}")
            c[1].extend(pieces_t)
            c[2].extend(x + offset for x in pieces_s)
            ends.setdefault(topic, []).extend(x + offset for x in pieces_e)
        offset += scan.size
    seen = [sc for sc in scans if sc.last >= 0]
    if seen:
        out.start_ns = min(sc.first for sc in seen)
        out.end_ns = max(sc.last for sc in seen)
    for topic, (msgtype, t_parts, s_parts) in collected.items():
        stamps = np.concatenate(t_parts)
        order = np.argsort(stamps, kind="stable")
        out.topics[topic] = RawTopic(
            topic,
            msgtype,
            stamps[order],
            np.concatenate(s_parts)[order],
            np.concatenate(ends[topic])[order],
        )
    return out
