"""A listener for the launcher's live status line: authority, Omega, C of one cell."""

from __future__ import annotations

from dataclasses import dataclass, field

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.errors import MessageError
from pcrc_msgs_py.values import from_named_values
from pcrc_nodes.core.safety.health import LAST_REJECTED_KEY

__all__ = ["CellStatus", "RejectionWatch", "StatusListener"]


@dataclass
class CellStatus:
    """The latest of what the cell published."""

    t: float = float("nan")
    C: float = float("nan")
    Omega: float = float("nan")
    authority: str = "?"
    reason: str = ""
    changes: int = 0
    #: node -> its latest rejection, for nodes rejecting input since their previous report
    rejecting: dict[str, str] = field(default_factory=dict)

    def line(self) -> str:
        """One status line; streams being rejected come before the arbiter's reason, as
        ``node what.reason`` (the detail is on /diagnostics), so a cut line still shows them."""
        rejecting = ""
        if self.rejecting:
            rejecting = (
                "rejecting: "
                + ", ".join(
                    f"{n.rsplit('/', 1)[-1]} {r.split(': ', 1)[0]}"
                    for n, r in sorted(self.rejecting.items())
                )
                + " | "
            )
        return (
            f"t {self.t:8.1f} s | C {self.C:6.3f} | Omega {self.Omega:8.2f} | "
            f"{self.authority:5s} | changes {self.changes} | {rejecting}{self.reason}"
        )


class RejectionWatch:
    """Which nodes are rejecting input now, from their ``/diagnostics`` reports: a node whose
    rejection count rose since its previous report shows its latest rejection; one whose
    count stayed the same (genuine data flowing again) drops out."""

    def __init__(self, namespace: str) -> None:
        self.prefix = namespace.rstrip("/") + "/"
        self._totals: dict[str, int] = {}
        self.rejecting: dict[str, str] = {}

    def report(self, node: str, values: dict[str, str]) -> None:
        """One node's diagnostics values (key -> value)."""
        if not node.startswith(self.prefix):
            return
        total = 0
        for k, v in values.items():
            if k.startswith("rejected."):
                try:
                    total += int(v)
                except ValueError:
                    continue
        before = self._totals.get(node)
        self._totals[node] = total
        if total > (before if before is not None else 0):
            self.rejecting[node] = values.get(LAST_REJECTED_KEY, "rejecting input")
        else:
            self.rejecting.pop(node, None)


class StatusListener:
    """Subscribes a cell's authority and control value in its own rclpy context."""

    def __init__(self, namespace: str, on_change: object = None) -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = Node("pcrc_up_status", namespace=namespace or "/", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.status = CellStatus()
        self.on_change = on_change
        self._last_auth: str | None = None
        self.watch = RejectionWatch(namespace or "/")
        self.status.rejecting = self.watch.rejecting
        self.node.create_subscription(
            DiagnosticArray, "/diagnostics", self._diag, qos_profile(topic("/diagnostics").qos)
        )
        self.node.create_subscription(
            DiagnosticArray,
            topic("pcrc/authority").name,
            self._auth,
            qos_profile(topic("pcrc/authority").qos),
        )
        self.node.create_subscription(
            JointState,
            topic("pcrc/control_value").name,
            self._cv,
            qos_profile(topic("pcrc/control_value").qos),
        )

    def _auth(self, msg: DiagnosticArray) -> None:
        try:
            a = from_diagnostic_array(msg)
        except MessageError:
            return
        self.status.authority = a.authority
        self.status.reason = a.reason
        if self._last_auth is not None and a.authority != self._last_auth:
            self.status.changes += 1
            if callable(self.on_change):
                self.on_change(a.stamp_ns / 1e9, a.authority, a.reason)
        self._last_auth = a.authority

    def _diag(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            self.watch.report(str(st.name), {kv.key: kv.value for kv in st.values})

    def _cv(self, msg: JointState) -> None:
        try:
            nv = from_named_values(msg)
        except MessageError:
            return
        d = nv.as_dict()
        self.status.t = nv.stamp_ns / 1e9
        self.status.C = d.get("C", float("nan"))
        self.status.Omega = d.get("Omega", float("nan"))

    def spin_once(self, timeout: float) -> None:
        """Process what has arrived, waiting at most ``timeout`` s."""
        self.executor.spin_once(timeout_sec=timeout)

    def close(self) -> None:
        """Tear down the context."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
