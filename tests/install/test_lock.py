"""The lock file (requirements/lock.txt, `make lock`) pins every package CI installs, each
with hashes, and satisfies pyproject's ranges; the linters are pinned exactly."""

from __future__ import annotations

import re
import tomllib

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

from tests.install.common import REPO

LOCK = REPO / "requirements" / "lock.txt"
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)(\[[^\]]*\])?==([^\s\\;]+)")


def _pins() -> dict[str, Version]:
    pins: dict[str, Version] = {}
    for line in LOCK.read_text().splitlines():
        m = _PIN.match(line)
        if m:
            pins[canonicalize_name(m.group(1))] = Version(m.group(3))
    return pins


def _requirements() -> list[Requirement]:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in project["optional-dependencies"].values():
        reqs += [Requirement(r) for r in extra]
    return reqs


def test_every_pyproject_requirement_is_locked_within_its_range() -> None:
    pins = _pins()
    bad = []
    for req in _requirements():
        name = canonicalize_name(req.name)
        if name not in pins:
            bad.append(f"{req}: not in the lock (run make lock)")
        elif not req.specifier.contains(pins[name], prereleases=True):
            bad.append(f"{req}: locked at {pins[name]}")
    assert not bad, bad


def test_every_locked_package_has_hashes() -> None:
    text = LOCK.read_text()
    blocks = [b for b in re.split(r"\n(?=[A-Za-z0-9])", text) if _PIN.match(b)]
    assert len(blocks) == len(_pins()) > 50
    assert all("--hash=sha256:" in b for b in blocks), [
        b.split()[0] for b in blocks if "--hash" not in b
    ]


def test_the_linters_are_pinned_exactly() -> None:
    pinned = {canonicalize_name(r.name): str(r.specifier) for r in _requirements()}
    assert pinned["ruff"].startswith("==") and pinned["mypy"].startswith("=="), pinned
