"""Domain claims are exclusive while held, within a process and across processes."""

from __future__ import annotations

import os
import subprocess
import sys

from pcrc_nodes.tools.domains import DOMAIN_IDS, claim_domain
from tests.helpers.dds import ros_domain


def test_nested_claims_get_different_domains() -> None:
    """Two claims held at once never share an id."""
    with claim_domain() as a, claim_domain() as b:
        assert a != b and a in DOMAIN_IDS and b in DOMAIN_IDS


def test_a_claim_excludes_other_processes() -> None:
    """Another process trying the held id first is moved to a different one."""
    with claim_domain() as held:
        code = (
            "from pcrc_nodes.tools import domains\n"
            f"domains.DOMAIN_IDS = range({held}, {held} + 2)\n"
            "with domains.claim_domain() as d: print(d)\n"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
        )
        assert int(out.stdout) == held + 1


def test_ros_domain_sets_and_restores_the_environment() -> None:
    """ros_domain puts the id and localhost discovery in os.environ and restores them."""
    before = os.environ.get("ROS_DOMAIN_ID")
    with ros_domain() as d:
        assert os.environ["ROS_DOMAIN_ID"] == str(d)
        assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert os.environ.get("ROS_DOMAIN_ID") == before
