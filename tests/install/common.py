"""What the install tests share: a copy of the source tree as a fresh clone has it, and the
tools (uv, colcon) of the environment the suite runs in."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

__all__ = ["REPO", "clean_env", "copy_source", "tool"]

REPO = Path(__file__).resolve().parents[2]


def tool(name: str) -> str:
    """An executable of the suite's environment (beside its interpreter), else on PATH."""
    here = Path(sys.executable).parent / name
    if here.is_file():
        return str(here)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f"{name} is not installed beside {sys.executable} nor on PATH")
    return found


def copy_source(dest: Path) -> Path:
    """The files git tracks (and new ones it does not ignore) copied to ``dest``, the shipped
    bags left out (they are not part of any install): what a fresh clone builds from."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO,
        capture_output=True,
        check=True,
    ).stdout.split(b"\0")
    for raw in listed:
        rel = raw.decode()
        src = REPO / rel
        if not rel or not src.is_file():
            continue
        if rel.startswith("bags/") and not rel.endswith(".expect.yaml"):
            continue
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dest / rel)
    return dest


def clean_env(base: dict[str, str]) -> dict[str, str]:
    """``base`` without what would let a child find this checkout or the suite's venv."""
    env = dict(base)
    for key in ("PYTHONPATH", "VIRTUAL_ENV", "PCRC_SHARE", "AMENT_PREFIX_PATH", "PYTHONHOME"):
        env.pop(key, None)
    venv_bin = str(Path(sys.executable).parent)
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep) if p != venv_bin)
    return env
