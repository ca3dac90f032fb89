"""The pure core never imports rclpy or ROS message packages (pure core, thin nodes)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

CORE = Path(__file__).resolve().parents[1] / "pcrc_nodes" / "core"
FORBIDDEN = (
    "rclpy",
    "rosidl_runtime_py",
    "std_msgs",
    "sensor_msgs",
    "geometry_msgs",
    "nav_msgs",
    "diagnostic_msgs",
    "std_srvs",
    "rosgraph_msgs",
    "pcrc_msgs_py",
)


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("path", sorted(CORE.rglob("*.py")), ids=lambda p: str(p.relative_to(CORE)))
def test_core_module_imports_no_ros(path: Path) -> None:
    """No module under pcrc_nodes/core imports ROS."""
    assert not (_imports(path) & set(FORBIDDEN)), f"{path} imports ROS"


def test_core_has_modules() -> None:
    """The check above actually looks at something."""
    assert len(list(CORE.rglob("*.py"))) >= 5
