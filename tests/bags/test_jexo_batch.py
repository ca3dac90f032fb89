"""The Jexo replay computed at once (``run_batch``) gives the per-message reference's series
(``run_inputs``), float for float, on every shipped Jexo bag, read either way."""

from __future__ import annotations

from pathlib import Path

import pytest

from pcrc_nodes.bags.jexo import JEXO_SCENARIOS, read_inputs, run_batch, run_inputs

BAGS = Path(__file__).resolve().parents[2] / "bags"


@pytest.mark.parametrize("decoder", ["fast", "full"])
@pytest.mark.parametrize("key", sorted(JEXO_SCENARIOS))
def test_batch_series_is_the_per_message_series(key: str, decoder: str) -> None:
    """t, authority, reason, F_H and F_G equal per tick, floats by their bits (repr)."""
    events = read_inputs(BAGS / key, decoder=decoder).events  # type: ignore[arg-type]
    want = run_inputs(events)
    got = run_batch(events)
    assert got == want
    assert {k: [repr(x) for x in v] for k, v in got.items()} == {
        k: [repr(x) for x in v] for k, v in want.items()
    }
    assert len(want["t"]) > 1000
