"""Is a cell's graph ready? Every link of the chain has its subscribers matched."""

from __future__ import annotations

from rclpy.node import Node

__all__ = ["chain_ready", "expected_subscriptions"]


def expected_subscriptions(namespace: str, components: int) -> dict[str, int]:
    """topic -> subscriptions the model chain needs: every tracker on signals, the aggregator
    on performance, the arbiter on confidence."""
    ns = namespace.rstrip("/")
    return {
        f"{ns}/pcrc/signals": components,
        f"{ns}/pcrc/performance": 1,
        f"{ns}/pcrc/confidence": 1,
    }


def chain_ready(node: Node, namespace: str, components: int) -> bool:
    """True once the graph seen by ``node`` has every subscription of the chain."""
    return all(
        node.count_subscribers(t) >= n
        for t, n in expected_subscriptions(namespace, components).items()
    )
