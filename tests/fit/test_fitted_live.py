"""The fitted case study runs unchanged in a cell (what `pcrc up` starts), and live over DDS
equals offline for it: the pattern of tests/nodes/test_live_equals_offline.py, on the shipped
config/fit/c4_study/fitted.yaml."""

from __future__ import annotations

from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import from_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.stream.evaluate import evaluate_samples, read_signals_csv
from pcrc_nodes.launch.cell import ROOT, load_cell, node_command
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from tests.nodes.graph import collector, isolated_env
from tests.nodes.test_live_equals_offline import (
    OFFSET,
    _assert_live_equals_offline,
    _c4_csv,
    _cell,
    _player,
)

pytestmark = [pytest.mark.dds, pytest.mark.slow]

FITTED = ROOT / "config" / "fit" / "c4_study" / "fitted.yaml"


def test_fitted_case_study_live_equals_offline(tmp_path: Path) -> None:
    """Every tick's Omega and authority from the live C4 processes running the fitted YAML
    equals pcrc evaluate's on it, and differs from the original's somewhere (it was fitted)."""
    csv = tmp_path / "signals.csv"
    _c4_csv(csv)
    case = load_case_study(FITTED)
    offline = evaluate_samples(case, read_signals_csv(csv, Pipeline(case).signals))
    assert {r.authority.value for r in offline} == {"HUMAN", "ROBOT"}
    original = load_case_study(ROOT / "config" / "anbot_role_change.yaml")
    before = evaluate_samples(original, read_signals_csv(csv, Pipeline(original).signals))
    assert [r.state.Omega for r in before] != [r.state.Omega for r in offline]

    cell, path = load_cell(str(_cell(tmp_path, str(FITTED))))
    env = isolated_env()
    player = ("player", node_command(cell, _player(csv, len(case.components)), path.parent))
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    feed = Supervisor(
        cell.model_copy(update={"nodes": []}),
        path.parent,
        tmp_path / "logs",
        extra=[player],
        env=env,
    )
    with collector(env) as col:
        col.node.get_logger()
        cv = col.listen(
            JointState, "/live/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
        )
        auth = col.listen(
            DiagnosticArray, "/live/pcrc/authority", qos_profile(topic("pcrc/authority").qos)
        )
        ready = ChainReadiness(col.node, "/live", len(case.components))
        sup.start()
        try:
            assert col.spin_until(ready.ready, 30.0), ready.pending()
            feed.start()
            last_ns = round((offline[-1].t + OFFSET) * 1e9)

            def finished() -> bool:
                sup.poll()
                feed.poll()
                return bool(cv) and from_named_values(cv[-1]).stamp_ns >= last_ns

            assert col.spin_until(finished, timeout=90.0), f"logs in {tmp_path / 'logs'}"
        finally:
            feed.stop()
            sup.stop()
    _assert_live_equals_offline(offline, cv, auth)
