"""Every pcrc node subscribes through ``subscribe()`` (pcrc_nodes/nodes/common.py): no other
module under pcrc_nodes/nodes/ creates a subscription itself, so decoding, stamp checks,
arrival times and rejection counts have one home."""

from __future__ import annotations

import ast
from pathlib import Path

from pcrc_nodes.nodes import common

NODES = Path(common.__file__).parent


def _creates_subscriptions(path: str) -> list[int]:
    tree = ast.parse((NODES / path).read_text(encoding="utf-8"))
    return [
        n.lineno
        for n in ast.walk(tree)
        if isinstance(n, ast.Attribute) and n.attr == "create_subscription"
    ]


def test_only_subscribe_creates_subscriptions() -> None:
    found = {
        p.name: lines
        for p in sorted(NODES.glob("*.py"))
        if p.name != "common.py" and (lines := _creates_subscriptions(p.name))
    }
    assert found == {}, f"subscribe through pcrc_nodes.nodes.common.subscribe(): {found}"
    assert _creates_subscriptions("common.py")  # the one place (the test would pass vacuously)
    assert callable(common.subscribe)
