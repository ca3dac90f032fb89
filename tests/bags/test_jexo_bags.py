"""The shipped Jexo bags (recorded through the whole live jexo_assist cell) replay to the
authority changes the live rules published, through the same pipeline the assist node runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from pcrc_nodes.bags.expect import load_authority_expectations
from pcrc_nodes.bags.jexo import JEXO_SCENARIOS, check, replay_series

BAGS = Path(__file__).resolve().parents[2] / "bags"
#: the event rules each scenario's live run must show (beyond start-up A4 and A1, the
#: confidence decisions)
RULES = {
    "jexo_guided": set(),
    "jexo_disturbance": {"A3"},
    "jexo_path_change": {"A2"},
    "jexo_mixed": {"A2", "A3"},
}


@pytest.mark.parametrize("key", sorted(JEXO_SCENARIOS))
def test_replay_reproduces_the_live_authority_changes(key: str) -> None:
    """Replay == live within the slack; the scenario's handover rules are the expected ones."""
    expected = load_authority_expectations(BAGS / f"{key}.expect.yaml")
    assert check(BAGS / key, expected) == []
    changes = expected["authority_changes"]
    assert changes[0]["rule"] == "A4" and changes[0]["to"] == "HUMAN"  # SAFE at start-up
    handovers = {c["rule"] for c in changes if c["to"] == "HUMAN"} - {"A4", "A1"}
    assert handovers == RULES[key]
    assert any(c["rule"] == "A1" and c["to"] == "ROBOT" for c in changes)  # it guided
    series = replay_series(BAGS / key)
    assert len(series["t"]) >= round(expected["duration"] / 0.01) - 1


def test_common_check_path_covers_the_jexo_bags() -> None:
    """`pcrc scenarios check` (check_bag, shipped_keys) replays the Jexo bags like the others."""
    from click.testing import CliRunner

    from pcrc_nodes.bags.scenarios import check_bag, shipped_keys
    from pcrc_nodes.cli.scenarios import scenarios

    assert set(JEXO_SCENARIOS) <= set(shipped_keys())
    for key in JEXO_SCENARIOS:
        r = check_bag(key)
        assert r.problems == [] and r.ticks >= 1000
    out = CliRunner().invoke(scenarios, ["check", *sorted(JEXO_SCENARIOS)])
    assert out.exit_code == 0, out.output
    assert out.output.count(" ok") == len(JEXO_SCENARIOS)
