"""The wheel carries everything it runs: built from a copy of the source tree, installed with
its dependencies (at the lock's versions) into a fresh venv outside the checkout, and run from
an empty folder: a shipped case study evaluates, a shipped cell checks, and the C4 cell comes
up fed by the simulator until its chain matches."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.helpers.dds import ros_domain, subprocess_env
from tests.helpers.processes import child
from tests.install.common import REPO, clean_env, copy_source, tool

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def _run(argv: list[str], cwd: Path, env: dict[str, str], timeout: float = 300.0) -> str:
    p = subprocess.run(
        argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert p.returncode == 0, f"{' '.join(argv)} -> {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout + p.stderr


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, Path]]:
    """(venv, an empty working folder): pcrc's wheel installed in a venv of its own."""
    root = tmp_path_factory.mktemp("wheel")
    src = copy_source(root / "src")
    env = clean_env(dict(os.environ))
    # sdist first, then the wheel from it (what `python -m build` does): MANIFEST.in is tested too
    _run(
        [tool("python"), "-m", "build", "--no-isolation", "-o", str(root / "dist"), str(src)],
        root,
        env,
    )
    (wheel,) = (root / "dist").glob("pcrc-*.whl")
    venv = root / "venv"
    uv = tool("uv")
    _run([uv, "venv", "-q", "--python", tool("python"), str(venv)], root, env)
    _run(
        [
            uv,
            "pip",
            "install",
            "-q",
            "--python",
            str(venv / "bin" / "python"),
            "-c",
            str(REPO / "requirements" / "lock.txt"),
            str(wheel),
        ],
        root,
        env,
    )
    work = root / "work"
    work.mkdir()
    yield venv, work


def test_the_wheel_ships_the_configs_as_a_ros_share_folder(installed: tuple[Path, Path]) -> None:
    venv, work = installed
    share = venv / "share" / "pcrc"
    assert (venv / "share" / "ament_index" / "resource_index" / "packages" / "pcrc").is_file()
    for rel in (
        "package.xml",
        "config/cells/anbot_role_change.yaml",
        "config/anbot_role_change.yaml",
        "config/params/anbot.yaml",
        "config/drivers/ur_robot_driver.yaml",
        "config/foxglove/anbot_role_change.json",
        "config/urdf/jexo.urdf",
        "bags/anbot_exp2.expect.yaml",
    ):
        assert (share / rel).is_file(), rel
    env = clean_env(dict(os.environ))
    where = _run(
        [str(venv / "bin" / "python"), "-c", "import pcrc_nodes; print(pcrc_nodes.__file__)"],
        work,
        env,
    )
    assert where.strip().startswith(str(venv)), where
    out = _run([str(venv / "bin" / "pcrc"), "config", "path"], work, env)
    assert out.splitlines()[0] == str(share / "config"), out


def test_evaluate_and_config_check_take_shipped_names(installed: tuple[Path, Path]) -> None:
    venv, work = installed
    env = clean_env(dict(os.environ))
    out = _run([str(venv / "bin" / "pcrc"), "config", "check", "anbot_role_change"], work, env)
    assert "anbot_role_change: ok (cell" in out, out
    out = _run(
        [
            str(venv / "bin" / "pcrc"),
            "evaluate",
            "anbot_role_change",
            str(REPO / "bags" / "anbot_exp2"),
            "-o",
            "exp2.csv",
        ],
        work,
        env,
    )
    assert "ticks -> exp2.csv" in out and (work / "exp2.csv").stat().st_size > 0, out


def test_pcrc_up_of_the_c4_cell_fed_by_pcrc_sim_matches_its_chain(
    installed: tuple[Path, Path],
) -> None:
    venv, work = installed
    pcrc = str(venv / "bin" / "pcrc")
    with ros_domain():
        env = clean_env(subprocess_env())
        up = [pcrc, "up", "anbot_role_change", "--duration", "120", "--log-dir", str(work / "logs")]
        sim = [pcrc, "sim", "anbot", "-s", "exp2", "-n", "/anbot", "--stay"]
        with (
            child(up, env=env, cwd=str(work)) as cell,
            child(sim, env=env, cwd=str(work)) as player,
        ):
            assert cell.wait_for_line(r"chain matched", 90.0, stream="stdout"), (
                cell.out + cell.err + player.err
            )
            assert cell.proc.poll() is None and player.proc.poll() is None
        assert "stopped" in cell.out or cell.proc.returncode == 0, cell.out + cell.err
