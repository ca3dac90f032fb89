"""The arbiter node applies the case study's minimum dwell exactly as the offline model does
(the same ControlValue on the same stamps): live decisions equal `pcrc evaluate`'s."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import pytest
import yaml
from rclpy.context import Context
from rclpy.parameter import Parameter

from pcrc_msgs_py.values import NamedValues, to_named_values
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import ControlValue
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.nodes.arbiter_node import ArbiterNode

pytestmark = pytest.mark.dds  # starts DDS participants (a node in an executor)

NS = 1_000_000_000


@pytest.mark.parametrize("dwell", [0.0, 1.5])
def test_arbiter_model_decisions_equal_the_offline_dwelled_model(
    context: Context, tmp_path: Path, dwell: float
) -> None:
    """Chattering confidence through the arbiter's callback: its model decision and published
    authority (no switch: the gate passes the model once fresh) equal ControlValue offline;
    with a dwell no two changes come closer than it, without one they do."""
    data = yaml.safe_load((ROOT / "config" / "anbot_role_change.yaml").read_text())
    data["role_change"]["min_dwell"] = dwell
    case_path = tmp_path / "c4_dwell.yaml"
    case_path.write_text(yaml.safe_dump(data))
    node = ArbiterNode(
        context=context,
        parameter_overrides=[
            Parameter("case_study", value=str(case_path)),
            Parameter("require_switch", value=False),
            Parameter("use_sim_time", value=False),
        ],
    )
    offline = ControlValue(load_case_study(case_path).role_change.params())
    rnd = random.Random(7)
    live, published, expected = [], [], []
    for k in range(300):
        t_ns = 100 * NS + k * NS // 10
        c = min(1.0, max(0.0, 0.7 + rnd.gauss(0.0, 0.08)))
        node._on_confidence(to_named_values(NamedValues(t_ns, ("C",), (c,))))
        live.append((t_ns / NS, node.core.model))
        published.append(node.published)
        expected.append(offline.update(t_ns / NS, c).authority)
    node.destroy_node()
    assert [a for _, a in live] == expected
    assert published == expected  # fresh input, no switch: the gate passes the model
    changes = [b[0] for a, b in itertools.pairwise(live) if a[1] is not b[1]]
    gaps = [t1 - t0 for t0, t1 in itertools.pairwise(changes)]
    assert len(changes) >= 3
    if dwell:
        assert min(gaps) >= dwell - 1e-9
    else:
        assert min(gaps) < 1.5  # the printed model chatters on this input
