"""Recording compatibility: Foxglove's own MCAP reader (``mcap`` + ``mcap-ros2-support``, not
written here) opens every shipped bag (written live by `BagRecorder`, the code of ``pcrc bag
record``), finds the ros2 profile, a ros2msg schema per channel, the
metadata rosbag2 writes, and decodes every message; per-topic counts equal metadata.yaml."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

ROOT = Path(__file__).resolve().parents[2]
BAGS = sorted(p for p in (ROOT / "bags").iterdir() if p.is_dir())


@pytest.mark.parametrize("bag", BAGS, ids=[b.name for b in BAGS])
def test_foxglove_reader_opens_shipped_bag(bag: Path) -> None:
    """Every message decodes through the bag's own schemas; counts match metadata.yaml."""
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    expected = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    (mcap_file,) = bag.glob("*.mcap")
    counts: Counter[str] = Counter()
    with mcap_file.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        records = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "serialized_metadata" in records["rosbag2"]
        # the bag's metadata, as rosbag2's MCAP storage embeds it (metadata.yaml's inner map)
        embedded = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
        assert embedded["message_count"] == meta["message_count"]
        assert embedded["storage_identifier"] == "mcap"
        summary = reader.get_summary()
        assert summary is not None
        for ch in summary.channels.values():
            schema = summary.schemas[ch.schema_id]
            assert (ch.message_encoding, schema.encoding) == ("cdr", "ros2msg"), ch.topic
            assert "offered_qos_profiles" in ch.metadata, ch.topic
            assert schema.name == meta_type(meta, ch.topic)
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            assert decoded is not None
            counts[channel.topic] += 1
    # a topic recorded without a message (e.g. no grip reaction in a session) has no record
    assert dict(counts) == {name: n for name, n in expected.items() if n}


def meta_type(meta: dict, topic: str) -> str:
    """The type metadata.yaml gives a topic."""
    return next(
        t["topic_metadata"]["type"]
        for t in meta["topics_with_message_count"]
        if t["topic_metadata"]["name"] == topic
    )
