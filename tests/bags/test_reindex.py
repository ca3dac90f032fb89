"""`pcrc bag reindex` on recordings cut short: an MCAP file truncated anywhere gives back every
message of its complete chunks, byte for byte and in order; a sqlite3 bag its committed rows;
an earlier original is never overwritten."""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from pcrc_nodes.bags.io.reindex import reindex
from pcrc_nodes.tools.errors import BagError

ROOT = Path(__file__).resolve().parents[2]
EXP2 = ROOT / "bags" / "anbot_exp2" / "anbot_exp2.mcap"


def _messages(bag: Path) -> list[tuple[str, int, bytes]]:
    with Reader(bag) as r:
        return [(c.topic, t, bytes(raw)) for c, t, raw in r.messages()]


@pytest.fixture(scope="module")
def original() -> list[tuple[str, int, bytes]]:
    """Every message of the shipped exp2 bag, in file order."""
    return _messages(EXP2.parent)


@pytest.mark.parametrize("fraction", [0.3, 0.62, 0.999])
def test_truncated_mcap_gives_back_its_complete_chunks(
    tmp_path: Path, original: list[tuple[str, int, bytes]], fraction: float
) -> None:
    """Cut the file at a fraction of its size (no footer, no summary, no metadata.yaml, as a
    SIGKILL leaves it): reindex recovers the messages of the complete chunks, byte for byte,
    and invents none."""
    bag = tmp_path / "cut"
    bag.mkdir()
    data = EXP2.read_bytes()
    (bag / "cut.mcap").write_bytes(data[: int(len(data) * fraction)])
    s = reindex(bag)
    got = _messages(bag)
    assert s.messages == len(got)
    assert not Counter(got) - Counter(original)  # nothing invented or altered
    assert got == sorted(got, key=lambda m: m[1])  # readable in time order
    if fraction > 0.5:
        assert len(got) > 0.4 * len(original)
    if fraction > 0.99:  # only the summary was cut off
        assert Counter(got) == Counter(original)
    print(f"cut at {fraction:.0%}: recovered {len(got)} of {len(original)} messages")


def test_a_second_reindex_keeps_the_first_original(tmp_path: Path) -> None:
    """The damaged file is kept as .orig, and a later reindex does not overwrite it."""
    bag = tmp_path / "b"
    bag.mkdir()
    cut = EXP2.read_bytes()[:500_000]
    (bag / "b.mcap").write_bytes(cut)
    reindex(bag)
    reindex(bag)
    assert (bag / "b.mcap.orig").read_bytes() == cut
    assert (bag / "b.mcap.orig.1").exists()


def test_sqlite_bag_keeps_its_committed_rows(tmp_path: Path) -> None:
    """A sqlite3 bag whose writer never closed (no metadata.yaml): reindex lists what was
    committed."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    Int64 = store.types["std_msgs/msg/Int64"]
    out = tmp_path / "sq"
    w = Writer(out, version=8, storage_plugin=StoragePlugin.SQLITE3)
    w.open()
    conn = w.add_connection("/n", "std_msgs/msg/Int64", typestore=store)
    for i in range(25):
        w.write(conn, 1000 + i, store.serialize_cdr(Int64(data=i), "std_msgs/msg/Int64"))
    w.storage.conn.commit()  # type: ignore[union-attr]  # what a flush period does
    w.storage.conn.close()  # type: ignore[union-attr]  # then the process dies
    assert not (out / "metadata.yaml").exists()
    s = reindex(out)
    assert s.messages == 25 and s.per_topic == {"/n": 25}
    assert [t for _, t, _ in _messages(out)] == list(range(1000, 1025))


def test_not_an_mcap_is_refused(tmp_path: Path) -> None:
    """A file that is no MCAP, or a directory without a bag file, is a BagError."""
    (tmp_path / "x.mcap").write_text("t,x\n")
    with pytest.raises(BagError, match="bad magic"):
        reindex(tmp_path)
    shutil.rmtree(tmp_path)
    tmp_path.mkdir()
    with pytest.raises(BagError, match="found none"):
        reindex(tmp_path)


def test_a_bad_chunk_is_skipped_and_the_next_ones_kept(
    tmp_path: Path, original: list[tuple[str, int, bytes]]
) -> None:
    """The first of the six chunks is a bomb (3 GiB of zeros in a frame claiming its old
    size): reindex drops that chunk alone and keeps every message of the five after it, byte
    for byte (issue 22, finding 6; before, it kept none and reported success)."""
    from tests.helpers.crafted import GIB, bomb_mcap, chunks

    bag = tmp_path / "b"
    bag.mkdir()
    data = EXP2.read_bytes()
    (bag / "b.mcap").write_bytes(bomb_mcap(data, 3 * GIB))
    s = reindex(bag)
    assert s.chunks == len(chunks(data)) == 6
    assert [at for at, _ in s.dropped_chunks] == [chunks(data)[0].record]
    assert "decompresses to more than" in s.dropped_chunks[0][1]
    got = _messages(bag)
    first_chunk = _messages_of_chunk(data, 0)
    assert Counter(got) == Counter(original) - Counter(first_chunk)
    assert len(got) == s.messages > 0.6 * len(original)
    print(f"kept {s.messages} of {len(original)} messages; dropped {s.dropped_chunks}")


def _messages_of_chunk(data: bytes, k: int) -> list[tuple[str, int, bytes]]:
    """The messages of chunk ``k`` alone: the file cut right after that chunk and reindexed
    (chunk 0 holds the channels, so that is what a cut after it recovers)."""
    import tempfile

    from tests.helpers.crafted import chunks

    assert k == 0
    c = chunks(data)[0]
    with tempfile.TemporaryDirectory() as d:
        bag = Path(d) / "c"
        bag.mkdir()
        (bag / "c.mcap").write_bytes(data[: c.data + c.data_len + 1])
        reindex(bag)
        return _messages(bag)


def test_nothing_kept_is_an_error_and_the_file_stays(tmp_path: Path) -> None:
    """Every chunk a bomb: reindex keeps nothing, says so (BagError, exit 1) and leaves the
    file as it was, with no .orig and no half-written bag."""
    from tests.helpers.crafted import GIB, bomb_mcap

    bag = tmp_path / "b"
    bag.mkdir()
    bad = bomb_mcap(EXP2.read_bytes(), GIB, which=tuple(range(6)))
    (bag / "b.mcap").write_bytes(bad)
    with pytest.raises(BagError, match=r"no message could be kept \(6 of 6 chunks unreadable"):
        reindex(bag)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["b", "b.mcap"]
    assert (bag / "b.mcap").read_bytes() == bad


def test_reindex_of_a_bomb_stays_under_1_gib(tmp_path: Path) -> None:
    """`pcrc bag reindex` on the bomb bag, run under a 1 GiB address-space cap: exit 0, the
    kept and dropped chunks on one line, peak RSS under 1 GiB."""
    from tests.helpers.crafted import GIB, bomb_mcap, run_limited

    bag = tmp_path / "b"
    bag.mkdir()
    (bag / "b.mcap").write_bytes(bomb_mcap(EXP2.read_bytes(), 3 * GIB))
    o = run_limited(["bag", "reindex", str(bag)], address_space=GIB)
    print(f"exit {o.code}, peak RSS {o.max_rss / 2**20:.0f} MiB, {o.seconds:.1f} s: {o.stderr}")
    assert o.code == 0, o.stderr
    assert "1 of 6 chunks dropped, unreadable (first at byte" in o.stderr
    assert o.max_rss < GIB
