"""The throughput measurement runs end to end (its figures are reported, not asserted)."""

from __future__ import annotations

from pathlib import Path

import pytest
from rclpy.context import Context

from pcrc_nodes.tools.bag_record import Storage
from pcrc_nodes.tools.throughput import measure

pytestmark = pytest.mark.dds


@pytest.mark.parametrize("storage", list(Storage))
def test_measure_moves_every_message(ros_ctx: Context, tmp_path: Path, storage: Storage) -> None:
    """All three paths deliver the burst, so every rate is positive."""
    r = measure(200, storage, ros_ctx, tmp_path)
    assert r.storage == storage.value and r.messages == 200
    assert min(r.bare, r.record, r.play) > 0
