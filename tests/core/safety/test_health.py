"""HealthCounts: what a node's /diagnostics status lists."""

from __future__ import annotations

from pcrc_nodes.core.safety.health import HealthCounts


def test_gauges_are_published_like_the_state_strings_they_replace() -> None:
    """A gauge set every tick appears as the '%.6f' string, sorted among the state keys."""
    h = HealthCounts()
    h.state["state"] = "tracking"
    h.state["component"] = "a"
    h.gauges["phi"] = 0.123456789
    h.gauges["phi"] = 0.95  # only the last value is formatted, at publish time
    assert h.state_items() == [("component", "a"), ("phi", "0.950000"), ("state", "tracking")]
