"""`pcrc bag reindex` on recordings cut short: an MCAP file truncated anywhere gives back every
message of its complete chunks, byte for byte and in order; a sqlite3 bag its committed rows;
an earlier original is never overwritten."""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader

from pcrc_nodes.tools.bag_reindex import reindex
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
