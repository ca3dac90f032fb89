"""The raw MCAP reader: read by message indexes or by walking every record, it gives rosbags'
raw messages, in rosbags' order, on every shipped bag; damaged indexes fall back to the walk."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from pcrc_nodes.bags.io import rawmcap
from pcrc_nodes.bags.io.rawmcap import RawBag, read_mcap
from pcrc_nodes.bags.scenarios import BAGS

SHIPPED = sorted(p.parent.name for p in BAGS.glob("*/metadata.yaml"))


def _messages(raw: RawBag) -> dict[str, list[tuple[int, bytes]]]:
    return {
        topic: [
            (int(t), raw.data[s:e])
            for t, s, e in zip(rt.log_times, rt.starts, rt.ends, strict=True)
        ]
        for topic, rt in raw.topics.items()
    }


@pytest.mark.parametrize("key", SHIPPED)
def test_both_ways_give_rosbags_messages(key: str) -> None:
    """Indexed and walked reads give every topic's messages (log time, bytes) exactly as
    rosbags' reader yields them, and the same first and last log times."""
    files = sorted((BAGS / key).glob("*.mcap"))
    indexed = rawmcap._read(files, lambda t: True, indexed=True)
    walked = rawmcap._read(files, lambda t: True, indexed=False)
    with Reader(BAGS / key) as r:
        ref: dict[str, list[tuple[int, bytes]]] = {}
        for c, t, data in r.messages():
            ref.setdefault(c.topic, []).append((t, bytes(data)))
    assert _messages(indexed) == ref == _messages(walked)
    assert (indexed.start_ns, indexed.end_ns) == (walked.start_ns, walked.end_ns)


def _with_damaged_index(src: Path, dst: Path) -> int:
    """Copy ``src`` with the first message index's first offset pointing one byte off."""
    blob = bytearray(src.read_bytes())
    pos = 8
    while pos < len(blob):
        op, length = struct.unpack_from("<BQ", blob, pos)
        if op == 0x07:
            entry = pos + 9 + 6  # channel id, byte length, then (log time, offset) pairs
            (off,) = struct.unpack_from("<Q", blob, entry + 8)
            struct.pack_into("<Q", blob, entry + 8, off + 1)
            dst.write_bytes(bytes(blob))
            return pos
        pos += 9 + length
    raise AssertionError("no message index")


def test_a_wrong_index_or_no_summary_falls_back_to_the_walk(tmp_path: Path) -> None:
    """An index entry pointing off its record, or a file cut before its summary, still reads
    every message right (by walking); a cut file reads what it holds."""
    src = next((BAGS / "hoist_hurried").glob("*.mcap"))
    ref = _messages(rawmcap._read([src], lambda t: True, indexed=False))
    bad = tmp_path / "bad.mcap"
    _with_damaged_index(src, bad)
    assert _messages(read_mcap([bad], lambda t: True)) == ref
    blob = src.read_bytes()
    data_end = blob.rfind(b"\x0f" + (4).to_bytes(8, "little"))  # DataEnd: a 4-byte CRC
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(blob[: data_end + 13])
    got = read_mcap([cut], lambda t: True)
    assert _messages(got) == ref
    assert sum(len(v) for v in ref.values()) == sum(len(rt.starts) for rt in got.topics.values())
    assert np.all([len(rt.starts) for rt in got.topics.values()])
