"""Is a cell's graph ready? Every link of the chain has its subscribers matched.

The ROS graph a third party sees (``count_subscribers``) says a subscription exists, not that
the publisher in another process has matched it: under load the trackers' writers can still be
unmatched to the aggregator when the first samples flow, and a volatile stream loses those
ticks. So readiness also reads what the chain's own writers report on ``/diagnostics``
(``matched:<topic>``, see :class:`pcrc_nodes.nodes.common.Health`): each hop is ready when as
many reporting publishers as the chain needs (and every other reporting publisher in the
namespace, e.g. the extractors on ``pcrc/signals``) have matched every subscription the graph
has.
"""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from pcrc_msgs_py.contract import MATCHED_KEY, QosKind, qos_profile
from pcrc_nodes.launch.cell import Cell

__all__ = ["ChainReadiness", "expected_publishers", "expected_subscriptions"]


def expected_subscriptions(namespace: str, components: int) -> dict[str, int]:
    """topic -> subscriptions the model chain needs: every tracker on signals, the aggregator
    on performance, the arbiter on confidence."""
    ns = namespace.rstrip("/")
    return {
        f"{ns}/pcrc/signals": components,
        f"{ns}/pcrc/performance": 1,
        f"{ns}/pcrc/confidence": 1,
    }


def expected_publishers(namespace: str, components: int) -> dict[str, int]:
    """topic -> pcrc publishers whose matches must be complete: every tracker's performance,
    the aggregator's confidence, the arbiter's control value."""
    ns = namespace.rstrip("/")
    return {
        f"{ns}/pcrc/performance": components,
        f"{ns}/pcrc/confidence": 1,
        f"{ns}/pcrc/control_value": 1,
    }


class ChainReadiness:
    """Listens to ``/diagnostics`` on ``node`` and answers whether a cell's chain is matched.

    The answer needs the node to be spun (the caller's spin loop delivers diagnostics).
    """

    #: a report older than this (s, steady) no longer counts: every node re-reports each second,
    #: so an old one is from a node that died (its name may still be in the graph until its
    #: DDS lease runs out)
    max_age_s: float = 3.0

    def __init__(self, node: Node, namespaces: str | list[str], components: int) -> None:
        self.node = node
        self.namespaces = [namespaces] if isinstance(namespaces, str) else list(namespaces)
        self.components = components
        #: reporting node -> topic -> matched subscriptions (latest diagnostics)
        self.matched: dict[str, dict[str, int]] = {}
        self._heard: dict[str, float] = {}  # reporting node -> time.monotonic() of its report
        self._sub = node.create_subscription(
            DiagnosticArray, "/diagnostics", self._on_diagnostics, qos_profile(QosKind.STREAM)
        )

    @classmethod
    def for_cell(cls, node: Node, cell: Cell) -> ChainReadiness:
        """Readiness of ``cell``'s chain (one component per tracker node)."""
        trackers = sum(1 for n in cell.nodes if n.executable == "pcrc-tracker")
        return cls(node, cell.namespace, trackers)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            got = {
                kv.key[len(MATCHED_KEY) :]: int(kv.value)
                for kv in st.values
                if kv.key.startswith(MATCHED_KEY) and kv.value.isdigit() and len(kv.value) < 19
            }
            if got:
                self.matched[st.name] = got
                self._heard[st.name] = time.monotonic()

    def pending(self) -> list[str]:
        """What is not matched yet (empty when ready), one line per hop."""
        alive = set(self.node.get_fully_qualified_node_names())
        recent = time.monotonic() - self.max_age_s
        reports = {n: m for n, m in self.matched.items() if n in alive and self._heard[n] >= recent}
        out: list[str] = []
        for ns in self.namespaces:
            prefix = ns.rstrip("/") + "/"
            for t, n in expected_subscriptions(ns, self.components).items():
                have = self.node.count_subscribers(t)
                if have < n:
                    out.append(f"{t}: {have} of {n} subscriptions in the graph")
            need = expected_publishers(ns, self.components)
            topics = {t for m in reports.values() for t in m if t.startswith(prefix)} | set(need)
            for t in sorted(topics):
                subs = self.node.count_subscribers(t)
                done = sum(1 for m in reports.values() if m.get(t, -1) >= subs)
                behind = sum(1 for m in reports.values() if 0 <= m.get(t, -1) < subs)
                if done < need.get(t, 0) or behind:
                    out.append(
                        f"{t}: {done} of {max(need.get(t, 0), done + behind)} publishers"
                        f" matched all {subs} subscriptions"
                    )
        return out

    def ready(self) -> bool:
        """True once every hop of every watched namespace is matched."""
        return not self.pending()

    def destroy(self) -> None:
        """Drop the diagnostics subscription."""
        self.node.destroy_subscription(self._sub)
