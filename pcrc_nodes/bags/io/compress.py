"""Write bags with MCAP chunk compression (zstd), so recordings stay small enough to ship."""

from __future__ import annotations

import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

from pcrc_nodes.bags.io.opener import open_reader

if TYPE_CHECKING:
    from rosbags.rosbag2 import Reader

__all__ = ["compress_bag", "write_rows"]


def write_rows(r: Reader, dst: Path, rows: Iterable[tuple[int, int, bytes]]) -> int:
    """Write ``(log time ns, connection id of r, serialized message)`` rows to a new bag at
    ``dst`` (MCAP, zstd chunks) with ``r``'s connections; returns the messages written."""
    if dst.exists():
        shutil.rmtree(dst)
    w = Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP)
    w.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    w.open()
    n = 0
    try:
        conns = {
            c.id: w.add_connection(
                c.topic,
                c.msgtype,
                msgdef=c.msgdef.data,
                rihs01=c.digest,
                offered_qos_profiles=getattr(c.ext, "offered_qos_profiles", []),
            )
            for c in r.connections
        }
        for t, cid, raw in rows:
            w.write(conns[cid], t, raw)
            n += 1
    finally:
        w.close()
    return n


def compress_bag(src: Path, dst: Path) -> int:
    """Copy bag ``src`` to ``dst`` (MCAP, zstd-compressed chunks); returns messages copied."""
    with open_reader(src) as r:
        return write_rows(r, dst, ((t, c.id, raw) for c, t, raw in r.messages()))
