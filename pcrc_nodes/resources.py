"""Where pcrc's shipped files are: cells, case studies, parameter files, driver profiles,
Foxglove layouts and URDFs (the repository's ``config/``), and, in a source checkout only, the
shipped bags and the benchmarks.

pcrc is installed three ways and finds its files the same way in each, by the ROS convention of
a package share folder holding ``config/``:

* a source checkout (``make``, ``pip install -e .``): the checkout itself, so that edits to
  ``config/`` take effect at once;
* a wheel (``pip install pcrc-*.whl``): ``<prefix>/share/pcrc/``, installed with the wheel's
  data files beside an ament resource marker (``share/ament_index/resource_index/packages/pcrc``);
* a colcon workspace: ``install/pcrc/share/pcrc/``, found through ``ament_index_python`` on
  ``AMENT_PREFIX_PATH`` (what sourcing ``install/setup.bash`` sets).

``PCRC_SHARE`` (a folder holding ``config/``) overrides all three.
"""

from __future__ import annotations

import os
import sys
from functools import cache
from pathlib import Path

__all__ = [
    "PACKAGE",
    "SHIPPED_KINDS",
    "bags_dir",
    "checkout",
    "config_dir",
    "find",
    "share_dir",
    "shipped",
    "shipped_names",
    "where",
]

#: The package name under which the files are installed (``share/<PACKAGE>``) and indexed
PACKAGE = "pcrc"
_MARKER = Path("share") / "ament_index" / "resource_index" / "packages" / PACKAGE


def _is_share(p: Path) -> bool:
    return (p / "config" / "cells").is_dir()


@cache
def checkout() -> Path | None:
    """The source checkout this code runs from (it has ``config/`` and ``pyproject.toml`` beside
    the package), or None for a wheel or colcon install."""
    root = Path(__file__).resolve().parents[1]
    if _is_share(root) and (root / "pyproject.toml").is_file():
        return root
    return None


def _ament_share() -> Path | None:
    """``share/pcrc`` of the first prefix on ``AMENT_PREFIX_PATH`` that indexes pcrc."""
    if not os.environ.get("AMENT_PREFIX_PATH"):
        return None
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory(PACKAGE))
    except (PackageNotFoundError, ValueError):
        return None


def _prefix_share() -> Path | None:
    """``<prefix>/share/pcrc`` of the running interpreter's prefix (a wheel in a venv), when
    the ament marker is there."""
    for prefix in dict.fromkeys((sys.prefix, sys.base_prefix)):
        if (Path(prefix) / _MARKER).is_file():
            return Path(prefix) / "share" / PACKAGE
    return None


@cache
def share_dir() -> Path:
    """The folder holding pcrc's ``config/`` (see the module docstring for the search order).

    When no place has it, the folder above the package (where a checkout would have it): a
    command that then needs a shipped file names the missing path, and `where` says why."""
    env = os.environ.get("PCRC_SHARE")
    if env:
        return Path(env).resolve()
    for found in (checkout(), _ament_share(), _prefix_share()):
        if found is not None and _is_share(found):
            return found
    return Path(__file__).resolve().parents[1]


def where() -> list[tuple[str, Path | None, bool]]:
    """Each place looked at, in order: (what, path or None, whether it holds ``config/``)."""
    env = os.environ.get("PCRC_SHARE")
    places: list[tuple[str, Path | None]] = [
        ("PCRC_SHARE", Path(env) if env else None),
        ("source checkout", checkout()),
        ("AMENT_PREFIX_PATH", _ament_share()),
        (f"{sys.prefix}/share", _prefix_share()),
    ]
    return [(what, p, p is not None and _is_share(p)) for what, p in places]


def config_dir() -> Path:
    """The shipped ``config/`` folder."""
    return share_dir() / "config"


def shipped(*parts: str) -> Path:
    """A shipped file or folder under ``config/`` (``shipped("cells", "x.yaml")``)."""
    return config_dir().joinpath(*parts)


def bags_dir() -> Path | None:
    """The shipped bags (too large for the wheel: they live in the repository's ``bags/``), or
    None outside a checkout."""
    root = checkout()
    return None if root is None else root / "bags"


#: kind of shipped file -> (folder under config/, suffix)
SHIPPED_KINDS: dict[str, tuple[str, str]] = {
    "case-study": ("", ".yaml"),
    "cell": ("cells", ".yaml"),
    "driver": ("drivers", ".yaml"),
    "params": ("params", ".yaml"),
    "layout": ("foxglove", ".json"),
    "urdf": ("urdf", ".urdf"),
}


def shipped_names(kind: str) -> list[str]:
    """The names of the shipped files of ``kind`` (``pcrc config path`` lists them)."""
    folder, suffix = SHIPPED_KINDS[kind]
    return sorted(p.stem for p in config_dir().joinpath(folder).glob(f"*{suffix}") if p.is_file())


def find(name_or_path: str | Path, kind: str) -> Path:
    """A file of ``kind`` named by the user: an existing path as given, else a shipped name
    (``anbot_role_change`` -> ``config/cells/anbot_role_change.yaml`` for a cell).

    Raises `~pcrc_nodes.errors.ConfigError` naming the shipped ones when it is neither."""
    from pcrc_nodes.errors import ConfigError

    p = Path(name_or_path)
    if p.exists():
        return p
    folder, suffix = SHIPPED_KINDS[kind]
    if len(p.parts) == 1:
        candidate = config_dir().joinpath(folder, p.name if p.suffix else p.name + suffix)
        if candidate.is_file():
            return candidate
    known = ", ".join(shipped_names(kind)) or f"none found under {config_dir()}"
    raise ConfigError(f"{name_or_path}: no such file, nor a shipped {kind}; shipped: {known}")
