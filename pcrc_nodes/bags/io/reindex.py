"""``bag reindex DIR``: rebuild a bag's ``metadata.yaml`` (and, for MCAP, the summary) from what
is on disk, as ``ros2 bag reindex`` does; for a recording cut short by SIGKILL or a power loss.

An MCAP file is read record by record from its start: schemas, channels and every message of
each complete chunk (and of loose message records) are kept; a truncated or corrupt tail is
where recovery stops. The recovered messages are written to a fresh, complete MCAP file that
replaces the damaged one (kept beside it as ``<file>.orig``), then ``metadata.yaml``. A sqlite3
bag keeps what it committed: its messages are counted and ``metadata.yaml`` is rewritten.
"""

from __future__ import annotations

import shutil
import sqlite3
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import yaml
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import get_qos
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from pcrc_nodes.bags.inflate import InflateError, inflate
from pcrc_nodes.tools.errors import BagError

if TYPE_CHECKING:
    from rosbags.interfaces import Connection

__all__ = ["ReindexSummary", "reindex"]

_MAGIC = b"\x89MCAP0\r\n"
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")


@dataclass
class ReindexSummary:
    """What a reindex recovered."""

    path: Path
    storage: str
    messages: int
    per_topic: dict[str, int] = field(default_factory=dict)
    dropped_bytes: int = 0  # of a truncated / corrupt tail
    chunks: int = 0  # chunk records met, good or bad
    #: chunks that could not be read and were skipped: (byte offset, reason)
    dropped_chunks: list[tuple[int, str]] = field(default_factory=list)


class _Buf:
    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.data):
            raise ValueError("truncated")
        out = self.data[self.pos : self.pos + n]
        self.pos += n
        return out

    def u16(self) -> int:
        return int(_U16.unpack(self.take(2))[0])

    def u32(self) -> int:
        return int(_U32.unpack(self.take(4))[0])

    def u64(self) -> int:
        return int(_U64.unpack(self.take(8))[0])

    def string(self) -> str:
        return self.take(self.u32()).decode("utf-8")


def _records(data: bytes, start: int) -> Iterator[tuple[int, bytes, int]]:
    """(opcode, content, end offset) of each complete record from ``start``."""
    pos = start
    while pos + 9 <= len(data):
        op = data[pos]
        (length,) = _U64.unpack_from(data, pos + 1)
        end = pos + 9 + length
        if end > len(data):
            return
        yield op, data[pos + 9 : end], end
        pos = end


class _Schema(NamedTuple):
    sid: int
    name: str
    text: str


class _Channel(NamedTuple):
    cid: int
    sid: int
    topic: str
    meta: bytes


class _Message(NamedTuple):
    cid: int
    log_time: int
    payload: bytes


_Event = _Schema | _Channel | _Message


def _inner(op: int, content: bytes) -> Iterator[_Event]:
    b = _Buf(content)
    if op == 0x03:  # schema
        sid, name, _enc = b.u16(), b.string(), b.string()
        yield _Schema(sid, name, b.take(b.u32()).decode("utf-8"))
    elif op == 0x04:  # channel
        cid, sid, topic, _enc = b.u16(), b.u16(), b.string(), b.string()
        yield _Channel(cid, sid, topic, b.take(b.u32()))
    elif op == 0x05:  # message
        cid, _seq, log_time, _pub = b.u16(), b.u32(), b.u64(), b.u64()
        yield _Message(cid, log_time, content[b.pos :])
    elif op == 0x06:  # chunk: bounded by its own stated size (pcrc_nodes.bags.inflate)
        b.u64(), b.u64()
        size, crc = b.u64(), b.u32()
        compression = b.string()
        raw = inflate(b.take(b.u64()), compression, size)
        if crc and zlib.crc32(raw) != crc:
            raise ValueError("CRC mismatch")
        events: list[_Event] = []
        for iop, icontent, _ in _records(raw, 0):
            events.extend(_inner(iop, icontent))
        yield from events


def _summary_definitions(data: bytes) -> list[_Event]:
    """The schema and channel records of the file's summary, when its footer is intact: the
    summary repeats them, so the messages of good chunks stay readable when the chunk that
    first defined their channel is the bad one."""
    fpos = len(data) - len(_MAGIC) - 29
    if fpos <= len(_MAGIC) or not data.endswith(_MAGIC) or data[fpos] != 0x02:
        return []
    (start,) = _U64.unpack_from(data, fpos + 9)
    if not len(_MAGIC) <= start < fpos:
        return []
    out: list[_Event] = []
    for op, content, end in _records(data[:fpos], start):
        if op in (0x03, 0x04):
            try:
                out.extend(_inner(op, content))
            except (ValueError, struct.error):
                continue
        if end >= fpos:
            break
    return out


def _rihs01(msgtype: str, msgdef: str) -> str:
    """The type hash: from the installed types, else from the definition in the file."""
    from pcrc_nodes.tools.types import typestore_for

    try:
        return typestore_for([msgtype]).hash_rihs01(msgtype)
    except Exception:  # not installed here: use the definition the bag carries
        store = get_typestore(Stores.EMPTY)
        parts = msgdef.split("=" * 80 + "\n")
        store.register(get_types_from_msg(parts[0], msgtype))
        for part in parts[1:]:
            head, _, body = part.partition("\n")
            name = head.removeprefix("MSG: ").strip()
            if name:
                store.register(get_types_from_msg(body, name))
        return store.hash_rihs01(msgtype)


def _reindex_mcap(bag: Path, mcap: Path) -> ReindexSummary:
    data = mcap.read_bytes()
    if not data.startswith(_MAGIC) and not _MAGIC.startswith(data):  # b"" : nothing written
        raise BagError(f"{mcap}: not an MCAP file (bad magic)")
    tmp_root = bag.parent / f".{bag.name}.reindex"
    shutil.rmtree(tmp_root, ignore_errors=True)
    tmp_root.mkdir()
    out_dir = tmp_root / mcap.stem
    schemas: dict[int, tuple[str, str]] = {}
    channels: dict[int, tuple[int, str, bytes]] = {}
    conns: dict[int, Connection] = {}
    counts: dict[str, int] = {}
    good_end = len(_MAGIC)
    writer = Writer(out_dir, version=8, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    total = n_chunks = 0
    dropped: list[tuple[int, str]] = []
    for ev in _summary_definitions(data):
        if isinstance(ev, _Schema):
            schemas[ev.sid] = (ev.name, ev.text)
        elif isinstance(ev, _Channel):
            channels[ev.cid] = (ev.sid, ev.topic, ev.meta)
    try:
        for op, content, end in _records(data, len(_MAGIC)):
            if op in (0x02, 0x0F):  # footer / data end: the summary follows, rebuilt anyway
                good_end = len(data)
                break
            n_chunks += op == 0x06
            try:
                events = list(_inner(op, content))
            except (InflateError, ValueError, struct.error) as e:  # UnicodeDecodeError too
                if op == 0x06:  # a bad chunk: its framing holds, so the next ones are read
                    dropped.append((end - 9 - len(content), str(e).removeprefix("chunk: ")))
                    good_end = end
                    continue
                break  # a corrupt record of another kind: recovery stops here
            for ev in events:
                if isinstance(ev, _Schema):
                    schemas[ev.sid] = (ev.name, ev.text)
                elif isinstance(ev, _Channel):
                    channels[ev.cid] = (ev.sid, ev.topic, ev.meta)
                else:
                    cid = ev.cid
                    if cid not in conns:
                        if cid not in channels or channels[cid][0] not in schemas:
                            continue  # a message whose channel was lost with the tail
                        sid, topic, meta = channels[cid]
                        msgtype, msgdef = schemas[sid]
                        conns[cid] = writer.add_connection(
                            topic,
                            msgtype,
                            msgdef=msgdef,
                            rihs01=_rihs01(msgtype, msgdef),
                            offered_qos_profiles=get_qos(meta),
                        )
                    conn = conns[cid]
                    writer.write(conn, ev.log_time, ev.payload)
                    topic = channels[cid][1]
                    counts[topic] = counts.get(topic, 0) + 1
                    total += 1
            good_end = end
        writer.close()
        if total == 0 and (dropped or good_end < len(data)):
            what = f"{len(dropped)} of {n_chunks} chunks unreadable" if dropped else "nothing"
            raise BagError(
                f"{mcap}: no message could be kept ({what}; {len(data) - good_end} bytes of a"
                f" cut-off tail); the file is left as it was"
                + (f"; first bad chunk at byte {dropped[0][0]}: {dropped[0][1]}" if dropped else "")
            )
    except BaseException:
        shutil.rmtree(tmp_root, ignore_errors=True)
        raise
    backup = mcap.with_name(mcap.name + ".orig")
    n = 1
    while backup.exists():  # an earlier reindex's original stays too
        backup, n = mcap.with_name(f"{mcap.name}.orig.{n}"), n + 1
    mcap.replace(backup)
    (out_dir / f"{mcap.stem}.mcap").replace(mcap)
    (out_dir / "metadata.yaml").replace(bag / "metadata.yaml")
    shutil.rmtree(tmp_root, ignore_errors=True)
    return ReindexSummary(bag, "mcap", total, counts, len(data) - good_end, n_chunks, dropped)


def _sqlite_metadata(db: Path) -> tuple[str, int, dict[str, int]]:
    """metadata.yaml (rosbag2 version 8) for what ``db`` has committed.

    The connection may write: a recorder killed inside a transaction leaves a hot journal,
    which SQLite rolls back (keeping exactly what was committed) when the file is next opened,
    and a read-only connection cannot ("attempt to write a readonly database")."""
    con = sqlite3.connect(db)
    try:
        topics = con.execute(
            "SELECT id, name, type, serialization_format, offered_qos_profiles,"
            " type_description_hash FROM topics ORDER BY id"
        ).fetchall()
        stats = {
            int(tid): (int(n), int(lo), int(hi))
            for tid, n, lo, hi in con.execute(
                "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages"
                " GROUP BY topic_id"
            )
        }
    finally:
        con.close()
    total = sum(n for n, _, _ in stats.values())
    start = min((lo for _, lo, _ in stats.values()), default=0)
    end = max((hi for _, _, hi in stats.values()), default=0)
    counts = {str(name): stats.get(int(tid), (0, 0, 0))[0] for tid, name, *_ in topics}
    info = {
        "version": 8,
        "storage_identifier": "sqlite3",
        "relative_file_paths": [db.name],
        "duration": {"nanoseconds": max(0, end - start)},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": name,
                    "type": mtype,
                    "serialization_format": fmt,
                    "offered_qos_profiles": qos,
                    "type_description_hash": digest,
                },
                "message_count": stats.get(int(tid), (0, 0, 0))[0],
            }
            for tid, name, mtype, fmt, qos, digest in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": db.name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": max(0, end - start)},
                "message_count": total,
            }
        ],
        "custom_data": None,
        "ros_distro": "rosbags",
    }
    text = yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False)
    return text, total, counts


def _reindex_sqlite(bag: Path, db: Path) -> ReindexSummary:
    try:
        text, total, counts = _sqlite_metadata(db)
    except sqlite3.DatabaseError as e:
        raise BagError(f"{db}: not a readable sqlite3 bag: {e}") from None
    tmp = bag / "metadata.yaml.tmp"
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(bag / "metadata.yaml")
    return ReindexSummary(bag, "sqlite3", total, counts)


def reindex(bag: Path | str) -> ReindexSummary:
    """Rebuild the metadata (and the MCAP summary) of the bag directory ``bag``."""
    p = Path(bag)
    if not p.is_dir():
        raise BagError(f"{p}: not a bag directory")
    mcaps = sorted(p.glob("*.mcap"))
    dbs = sorted(p.glob("*.db3"))
    if len(mcaps) + len(dbs) != 1:
        found = ", ".join(f.name for f in [*mcaps, *dbs]) or "none"
        raise BagError(f"{p}: reindex needs exactly one .mcap or .db3 file, found {found}")
    if mcaps:
        return _reindex_mcap(p, mcaps[0])
    return _reindex_sqlite(p, dbs[0])
