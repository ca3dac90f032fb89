"""Rewrite a bag with MCAP chunk compression (zstd), so recordings stay small enough to ship."""

from __future__ import annotations

import shutil
from pathlib import Path

from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer

__all__ = ["compress_bag"]


def compress_bag(src: Path, dst: Path) -> int:
    """Copy bag ``src`` to ``dst`` (MCAP, zstd-compressed chunks); returns messages copied."""
    if dst.exists():
        shutil.rmtree(dst)
    n = 0
    with Reader(src) as r:
        w = Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP)
        w.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        w.open()
        try:
            conns = {
                c.id: w.add_connection(
                    c.topic,
                    c.msgtype,
                    msgdef=c.msgdef.data,
                    rihs01=c.digest,
                    offered_qos_profiles=c.ext.offered_qos_profiles,
                )
                for c in r.connections
            }
            for c, t, raw in r.messages():
                w.write(conns[c.id], t, raw)
                n += 1
        finally:
            w.close()
    return n
