"""Bounded decompression of MCAP chunks (issue 22, finding 4): the chunk's own stated size is
the bound, whatever the zstd or lz4 frame claims; the record headers alone refuse a chunk over
the cap or a file that claims too much in all."""

from __future__ import annotations

import resource
from pathlib import Path

import lz4.frame
import pytest
import zstandard

from pcrc_nodes.bags import inflate as inf
from pcrc_nodes.bags.inflate import MAX_CHUNK_BYTES, InflateError, check_chunks, inflate
from tests.helpers.crafted import GIB, chunks, rle_zstd, skippable_zstd

EXP2 = Path(__file__).resolve().parents[2] / "bags" / "anbot_exp2" / "anbot_exp2.mcap"


def test_genuine_data_of_every_kind_comes_back() -> None:
    """zstd (several frames, a skippable one among them), lz4 and none: exactly the bytes."""
    data = bytes(range(256)) * 1000
    z = zstandard.ZstdCompressor().compress(data)
    assert inflate(z + skippable_zstd(64) + z, "zstd", 2 * len(data)) == data + data
    assert inflate(lz4.frame.compress(data) * 2, "lz4", 2 * len(data)) == data + data
    assert inflate(data, "", len(data)) == data


@pytest.mark.parametrize("declare", [True, False])
def test_a_zstd_bomb_stops_one_byte_past_the_stated_size(declare: bool) -> None:
    """3 GiB of zeros in 98 KB of zstd, in a chunk stating 1 MiB: refused with the address
    space capped at 1 GiB above what is in use (nothing near 3 GiB is ever allocated)."""
    bomb = rle_zstd(3 * GIB, 3 * GIB if declare else None)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    in_use = int(Path("/proc/self/statm").read_text().split()[0]) * resource.getpagesize()
    resource.setrlimit(resource.RLIMIT_AS, (in_use + GIB, hard))
    try:
        with pytest.raises(InflateError, match="decompresses to more than the 1048576 bytes"):
            inflate(bomb, "zstd", 2**20)
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def test_an_lz4_bomb_and_short_or_broken_data_are_refused() -> None:
    """lz4 giving more than stated, data giving less, and bytes that are no frame."""
    data = bytes(8 * 2**20)
    with pytest.raises(InflateError, match="more than the 1000 bytes"):
        inflate(lz4.frame.compress(data), "lz4", 1000)
    with pytest.raises(InflateError, match="decompresses to 100 bytes, it claims 200"):
        inflate(zstandard.ZstdCompressor().compress(bytes(100)), "zstd", 200)
    with pytest.raises(InflateError, match="not valid zstd data"):
        inflate(b"garbage!", "zstd", 10)
    with pytest.raises(InflateError, match="lz4"):
        inflate(b"garbage!", "lz4", 10)
    with pytest.raises(InflateError, match="unsupported chunk compression 'bz2'"):
        inflate(b"", "bz2", 0)


def test_a_chunk_stating_more_than_the_cap_is_refused_before_decompressing() -> None:
    """The stated size itself is capped (the bound would otherwise be the liar's number)."""
    with pytest.raises(InflateError, match=f"more than the limit of {MAX_CHUNK_BYTES}"):
        inflate(b"", "zstd", MAX_CHUNK_BYTES + 1)


def test_the_record_headers_refuse_a_file_that_claims_too_much() -> None:
    """The shipped bag passes; the same bag with a chunk claiming 3 GiB, or with six chunks
    claiming 200 MiB each (500 times its size), is refused."""
    from tests.helpers.crafted import bomb_mcap

    blob = EXP2.read_bytes()
    check_chunks(blob, "exp2")
    with pytest.raises(InflateError, match="claims 3221225472 bytes decompressed"):
        check_chunks(bomb_mcap(blob, 3 * GIB, claim=3 * GIB), "liar")
    filler = bomb_mcap(blob, 200 * 2**20, claim=200 * 2**20, which=tuple(range(len(chunks(blob)))))
    with pytest.raises(InflateError, match="refused as a decompression bomb"):
        check_chunks(filler, "filler")


def test_rosbags_decompresses_through_inflate() -> None:
    """After check_bag, rosbags' own chunk decompressors are the bounded ones."""
    from rosbags.rosbag2 import storage_mcap

    inf.check_bag(EXP2.parent)
    with pytest.raises(InflateError, match="more than the 1048576 bytes"):
        storage_mcap.DECOMPRESSORS["zstd"](rle_zstd(3 * GIB), 2**20)
