"""pcrc as a ROS 2 package: `colcon build` of a copy of the source tree in a fresh workspace
installs every executable under ``install/pcrc/lib/pcrc/`` (where ``ros2 run pcrc <exe>`` looks)
and the configs under ``install/pcrc/share/pcrc/``, indexed for ``ament_index_python``; an
installed node given a bad parameter says so in one line.

Not tested here: ``ros2 run`` and ``ros2 launch`` themselves (they need a ROS 2 installation's
ros2cli, which PyPI does not carry); what they would run is what this test runs."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from pcrc_nodes.nodes.registry import COMPOSABLE
from tests.helpers.dds import ros_domain, subprocess_env
from tests.install.common import clean_env, copy_source, tool

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def _sourced(ws: Path, command: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """``command`` in a POSIX shell that sourced the workspace's ``install/setup.sh``."""
    return subprocess.run(
        ["sh", "-c", f". {ws}/install/setup.sh && {command}"],
        cwd=ws.parent,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    ws = tmp_path_factory.mktemp("colcon") / "ws"
    copy_source(ws / "src" / "pcrc")
    p = subprocess.run(
        [tool("colcon"), "build", "--base-paths", "src"],
        cwd=ws,
        env=clean_env(dict(os.environ)),
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-4000:]
    yield ws


def test_colcon_installs_the_executables_and_the_share_folder(workspace: Path) -> None:
    prefix = workspace / "install" / "pcrc"
    exes = {p.name for p in (prefix / "lib" / "pcrc").iterdir()}
    assert {"pcrc", "pcrc-mux", "pcrc-sim", "pcrc-container", *COMPOSABLE} <= exes, exes
    assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / "pcrc").is_file()
    assert (prefix / "share" / "pcrc" / "package.xml").is_file()
    assert (prefix / "share" / "pcrc" / "config" / "cells" / "anbot_role_change.yaml").is_file()
    env = clean_env(dict(os.environ))
    pcrc = prefix / "lib" / "pcrc" / "pcrc"  # as ros2 run finds it: lib/<package>/ is not on PATH
    p = _sourced(workspace, f"{pcrc} config path", env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[0] == str(prefix / "share" / "pcrc" / "config"), (
        p.stdout + p.stderr
    )
    p = _sourced(workspace, f"{pcrc} config check anbot_role_change", env)
    assert p.returncode == 0 and "ok (cell" in p.stdout, p.stdout + p.stderr


def test_an_installed_node_with_a_bad_parameter_gives_one_clear_line(workspace: Path) -> None:
    exe = workspace / "install" / "pcrc" / "lib" / "pcrc" / "pcrc-tracker"
    with ros_domain():
        env = clean_env(subprocess_env())
        p = _sourced(
            workspace,
            f"{exe} --ros-args -p case_study:=anbot_role_change -p component:=zz",
            env,
        )
    lines = [x for x in p.stderr.splitlines() if x.strip()]
    assert p.returncode == 2, p.stdout + p.stderr
    assert len(lines) == 1 and "zz" in lines[0] and "Traceback" not in p.stderr, p.stderr
