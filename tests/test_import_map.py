"""The import map of pcrc's own packages: no module imports another's private names, no import
circles, and no import that runs back up a floor (core < msgs < nodes < launch, as ARCHITECTURE
lays them out)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("pcrc_nodes", "pcrc_msgs_py", "benchmarks")
#: (importer prefix, imported prefix) pairs that run back up a floor
UPWARD = (
    ("pcrc_nodes.core", "pcrc_nodes.nodes"),
    ("pcrc_nodes.core", "pcrc_nodes.launch"),
    ("pcrc_nodes.core", "pcrc_nodes.bags"),
    ("pcrc_msgs_py", "pcrc_nodes"),
    ("pcrc_nodes.nodes", "pcrc_nodes.launch"),
    ("pcrc_nodes.nodes", "pcrc_nodes.bags"),
    ("pcrc_nodes.nodes", "pcrc_nodes.cli"),
)


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = p.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = p
    return out


MODULES = _modules()


def _imports(path: Path) -> list[tuple[str, list[str], bool]]:
    """(module, names, at module level) of every ``from pcrc... import`` and ``import pcrc...``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top = set(map(id, tree.body))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] in PACKAGES:
                out.append((node.module, [a.name for a in node.names], id(node) in top))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in PACKAGES:
                    out.append((a.name, [], id(node) in top))
    return out


def test_no_module_imports_another_modules_private_names() -> None:
    """``from pcrc_x.y import _name`` never appears (ruff's PLC2701 sees only other packages)."""
    bad = [
        f"{name}: {module} {n}"
        for name, path in MODULES.items()
        for module, names, _ in _imports(path)
        for n in names
        if n.startswith("_") and not n.startswith("__")
    ]
    assert bad == []


def _target(module: str, names: list[str]) -> list[str]:
    """The pcrc modules an import statement loads (a submodule for ``from pkg import mod``)."""
    subs = [f"{module}.{n}" for n in names if f"{module}.{n}" in MODULES]
    return subs or ([module] if module in MODULES else [])


def test_no_import_circles() -> None:
    """The import graph of pcrc's packages (imports inside functions included) has no cycle."""
    graph = {
        name: {t for m, ns, _top in _imports(path) for t in _target(m, ns) if t != name}
        for name, path in MODULES.items()
    }
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(n: str, stack: list[str]) -> None:
        state[n] = 1
        for m in sorted(graph.get(n, ())):
            if m.startswith(n + "."):  # a package's __init__ importing its own submodule
                continue
            if state.get(m) == 1:
                cycles.append([*stack[stack.index(m) :], m] if m in stack else [n, m])
            elif m not in state:
                visit(m, [*stack, m])
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [n])
    assert cycles == []


@pytest.mark.parametrize(("low", "high"), UPWARD)
def test_no_import_runs_back_up_a_floor(low: str, high: str) -> None:
    """No module of a lower floor imports one of a higher floor, even inside a function."""
    bad = [
        f"{name} -> {module}"
        for name, path in MODULES.items()
        if name == low or name.startswith(low + ".")
        for module, _names, _top in _imports(path)
        if module == high or module.startswith(high + ".")
    ]
    assert bad == []


#: the one module that opens a bag for reading (rosbags' readers or pcrc's MCAP reader)
OPENER = "pcrc_nodes.bags.io.opener"
#: ... and the one deliberate exception, beside it in bag I/O: the repair reads the raw records
#: of a recording that no reader can open (a cut-off file, a hot SQLite journal) to rebuild its
#: index
REPAIR = "pcrc_nodes.bags.io.reindex"


def test_exactly_one_module_opens_bags() -> None:
    """No module but the opener builds a rosbags ``Reader`` / ``AnyReader`` or calls pcrc's
    MCAP reader (``read_mcap``); every other reader of a bag goes through the opener, so its
    checks (bounded decompression, one line for a damaged file) cannot be skipped."""
    readers = {"Reader", "AnyReader", "read_mcap"}
    found = []
    for name, path in _modules().items():
        if name in (OPENER, REPAIR) or name.startswith("pcrc_nodes.bags.io.rawmcap"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                f = node.func
                called = (
                    f.id
                    if isinstance(f, ast.Name)
                    else f.attr
                    if isinstance(f, ast.Attribute)
                    else ""
                )
                if called in readers:
                    found.append(f"{name}:{node.lineno} {called}(...)")
    assert found == []
