"""Chain readiness waits for the writers' own matches, reported on /diagnostics."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from tests.nodes.graph import collector, isolated_env
from tests.nodes.test_live_equals_offline import _cell


class _Graph:
    """A stand-in for the listening node: the graph counts and node names ChainReadiness asks."""

    def __init__(self) -> None:
        self.subs: dict[str, int] = {}
        self.nodes: list[str] = []
        self.callback: Any = None

    def create_subscription(
        self, _type: object, _topic: str, callback: Any, _qos: object
    ) -> object:
        self.callback = callback
        return object()

    def count_subscribers(self, t: str) -> int:
        return self.subs.get(t, 0)

    def get_fully_qualified_node_names(self) -> list[str]:
        return self.nodes


def _report(graph: _Graph, node: str, **matched: int) -> None:
    st = DiagnosticStatus(name=node)
    st.values = [KeyValue(key="accepted.x", value="3")] + [
        KeyValue(key=f"matched:/c/pcrc/{t}", value=str(n)) for t, n in matched.items()
    ]
    graph.callback(DiagnosticArray(status=[st]))


def test_readiness_rules_without_dds() -> None:
    """Graph subscriptions, enough reporting writers, each matched to every subscription; dead
    or silent reporters do not count."""
    g = _Graph()
    ready = ChainReadiness(g, "/c", 1)  # type: ignore[arg-type]
    g.subs = {"/c/pcrc/signals": 1, "/c/pcrc/performance": 1, "/c/pcrc/confidence": 1}
    g.nodes = ["/c/tracker", "/c/aggregator", "/c/arbiter", "/c/force"]
    assert "/c/pcrc/performance: 0 of 1 publishers matched all 1 subscriptions" in ready.pending()
    _report(g, "/c/tracker", performance=1)
    _report(g, "/c/aggregator", confidence=1)
    _report(g, "/c/arbiter", control_value=0)  # nobody listens to the control value yet
    assert ready.ready(), ready.pending()
    _report(g, "/c/force", signals=0)  # an extractor whose writer lags behind the graph
    assert ready.pending() == ["/c/pcrc/signals: 0 of 1 publishers matched all 1 subscriptions"]
    _report(g, "/c/force", signals=1)
    assert ready.ready()
    g.nodes.remove("/c/aggregator")  # gone from the graph: its report no longer counts
    assert not ready.ready()
    g.nodes.append("/c/aggregator")
    assert ready.ready()
    ready.max_age_s = 0.0  # every report too old: a dead node's last word is not readiness
    assert not ready.ready()


@pytest.mark.dds
@pytest.mark.slow
def test_readiness_follows_every_writers_matches(tmp_path: Path) -> None:
    cell, path = load_cell(str(_cell(tmp_path, "config/anbot_role_change.yaml", "/ready")))
    env = isolated_env()
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    with collector(env) as col:
        ready = ChainReadiness(col.node, "/ready", 1)
        before = ready.pending()
        assert any("/ready/pcrc/performance: 0 of 1 publishers" in p for p in before), before
        assert any("/ready/pcrc/signals: 0 of 1 subscriptions" in p for p in before), before
        sup.start()
        try:
            assert col.spin_until(ready.ready, 30.0), ready.pending()
            # the tracker reported its performance writer matched to the aggregator
            reports = [m for m in ready.matched.values() if "/ready/pcrc/performance" in m]
            assert len(reports) == 1
            assert all(m["/ready/pcrc/performance"] == 1 for m in reports)

            # a new listener on the control value: not ready until the arbiter's writer has
            # matched it too (the graph alone would already count it)
            col.listen(
                JointState,
                "/ready/pcrc/control_value",
                qos_profile(topic("pcrc/control_value").qos),
            )
            assert col.spin_until(
                lambda: col.node.count_subscribers("/ready/pcrc/control_value") == 1, 10.0
            )
            assert col.spin_until(ready.ready, 10.0), ready.pending()
            arbiter = ready.matched["/ready/arbiter"]
            assert arbiter["/ready/pcrc/control_value"] == 1
        finally:
            sup.stop()
