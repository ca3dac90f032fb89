"""Chain readiness waits for the writers' own matches, reported on /diagnostics."""

from __future__ import annotations

from pathlib import Path

import pytest
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from tests.nodes.graph import collector, isolated_env
from tests.nodes.test_live_equals_offline import _cell

pytestmark = [pytest.mark.dds, pytest.mark.slow]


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
