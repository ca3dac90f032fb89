"""A live session that runs over its deadline raises the launcher's CellTimeoutError (a pcrc
error the CLI prints in one line), not the builtin TimeoutError, and stops every process."""

from __future__ import annotations

from pathlib import Path

import psutil
import pytest

from pcrc_nodes.bags.live import run_live
from pcrc_nodes.errors import PcrcError
from pcrc_nodes.launch.errors import CellTimeoutError
from tests.nodes.graph import isolated_env

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def test_scenario_over_its_deadline_is_a_cell_timeout(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """run_live with a 0.5 s budget for a 30 s scenario: CellTimeoutError naming it."""
    env = isolated_env()
    for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
        monkeypatch.setenv(k, env[k])
    with pytest.raises(CellTimeoutError, match=r"scenario anbot_exp1 did not finish within 0\.5 s"):
        run_live("anbot_exp1", bag=None, logs=tmp_path / "logs", rate=1.0, timeout=0.5)
    assert issubclass(CellTimeoutError, PcrcError) and not issubclass(
        CellTimeoutError, TimeoutError
    )
    assert psutil.Process().children(recursive=True) == []
