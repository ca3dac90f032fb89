"""The package's data files: everything lives in pyproject.toml except these, which setuptools
takes only from here. They are pcrc's shipped files, installed as a ROS package's share folder
(``share/pcrc/``, with the ament index marker), so that a wheel and a colcon install find them
the same way (``pcrc_nodes.resources``). colcon reads this ``data_files`` list too."""

from pathlib import Path
from typing import Any

from setuptools import setup
from setuptools.dist import Distribution

HERE = Path(__file__).parent


def _tree(top: str, pattern: str = "*") -> list[tuple[str, list[str]]]:
    """``share/pcrc/<dir>`` -> its files, for every folder under ``top``."""
    out = []
    for d in sorted({p.parent for p in (HERE / top).rglob(pattern) if p.is_file()}):
        rel = d.relative_to(HERE).as_posix()
        files = sorted(p.relative_to(HERE).as_posix() for p in d.glob(pattern) if p.is_file())
        out.append((f"share/pcrc/{rel}", files))
    return out


def _expectations() -> list[Path]:
    return sorted((HERE / "bags").glob("*.expect.yaml"))


class _Distribution(Distribution):
    """colcon reads the options back as Python literals (``repr``), and pyproject's
    ``requires-python`` arrives as a ``SpecifierSet``, which it cannot read: keep it a string."""

    def parse_config_files(self, *args: Any, **kwargs: Any) -> None:
        super().parse_config_files(*args, **kwargs)
        for holder in (self, self.metadata):
            value = getattr(holder, "python_requires", None)
            if value is not None:
                holder.python_requires = str(value)


setup(
    distclass=_Distribution,
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/pcrc"]),
        ("share/pcrc", ["package.xml"]),
        *_tree("config"),
        # the shipped bags stay in the repository (too large); their expectations are small
        ("share/pcrc/bags", [p.relative_to(HERE).as_posix() for p in _expectations()]),
    ],
)
