"""The mux in blend mode in a live C4 cell (real processes): while it blends (alpha strictly
between 0 and 1, from an arbiter with a shared-control ramp), a SIGKILL of the arbiter gives a
stop on its output within the authority timeout plus one output period of the arbiter's last
message. A smoke test of the wiring: the bound itself is pinned tick by tick on the core
(tests/core/act/test_blend.py)."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py.authority import AuthorityConsumer
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.share import share_from_diagnostic_array
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.nodes.common import steady_ns
from pcrc_nodes.nodes.mux_node import OUTPUT_QOS
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector
from tests.safety.test_mux_kill import MUX, PERIOD_NS, PLANNER, SLACK_NS, Commands
from tests.safety.test_restart import MS, TIMEOUT_NS, Feed, _cell

OPERATOR = 1.0


def _blend_cell(tmp_path: Path):  # type: ignore[no-untyped-def]
    """The C4 cell with the mux in blend mode, and an arbiter whose alpha ramps slowly (band
    100, at most 0.2 / s: from the start-up's 1 to 0 over 5 s once the human is granted)."""
    cell, path = _cell(switch=False)
    case = yaml.safe_load((ROOT / "config" / "anbot_role_change.yaml").read_text())
    case["shared_control"] = {"band": 100.0, "max_rate": 0.2}
    case_file = tmp_path / "c4_blend.yaml"
    case_file.write_text(yaml.safe_dump(case), encoding="utf-8")
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, "case_study": str(case_file)}})
        if n.name == "arbiter"
        else n
        for n in cell.nodes
    ]
    mux = MUX.model_copy(update={"parameters": {**MUX.parameters, "mode": "blend"}})
    return cell.model_copy(update={"nodes": [*nodes, mux]}), path


@pytest.mark.dds
@pytest.mark.slow
def test_killed_arbiter_stops_the_blending_mux_within_budget(tmp_path: Path) -> None:
    """Blended outputs (between the two sources) flow; SIGKILL the arbiter: the first stop
    comes within 0.5 s + one period (+ this process's slack) of its last message."""
    cell, path = _blend_cell(tmp_path)
    ns = cell.namespace
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=TIMEOUT_NS)
            feed = Feed(col, ns, False, consumer)
            cmds = Commands()
            node = col.node
            shares: list[tuple[int, float, int]] = []  # (rx, alpha, epoch)
            node.create_subscription(
                DiagnosticArray,
                f"{ns}/pcrc/robot_share",
                lambda a: shares.append(
                    (steady_ns(), (m := share_from_diagnostic_array(a)).alpha, m.epoch)
                ),
                qos_profile(topic("pcrc/robot_share").qos),
            )
            pubs = {
                src: node.create_publisher(Float64MultiArray, f"{ns}/cmd/{name}", OUTPUT_QOS)
                for src, name in ((OPERATOR, "operator"), (PLANNER, "planner"))
            }

            def send() -> None:
                cmds.sent += 1
                for src, pub in pubs.items():
                    pub.publish(Float64MultiArray(data=[src, float(cmds.sent), 0.0]))

            node.create_timer(PERIOD_NS / 1e9, send)
            node.create_subscription(
                Float64MultiArray,
                f"{ns}/cmd_out",
                lambda m: cmds.out.append((steady_ns(), m.data[0], m.data[1])),
                OUTPUT_QOS,
            )
            ready = ChainReadiness(col.node, ns, 1)

            def blended_since(t0: int) -> list[int]:
                return [t for t, src, _ in cmds.out if t >= t0 and OPERATOR < src < PLANNER]

            sup.start()
            try:
                names = {n.name for n in cell.nodes}
                assert feed.spin_until(
                    lambda: (
                        ready.ready()
                        and names <= set(col.node.get_node_names())
                        and node.count_subscribers(f"{ns}/cmd/planner") > 0
                        and bool(cmds.out)
                    ),
                    60.0,
                    sup,
                ), f"cell not up; logs {tmp_path / 'logs'}"
                assert feed.until_human(30.0, sup), feed.auth[-3:]
                t_human = steady_ns()
                # blending: alpha strictly between 0 and 1 and blended commands on the output
                assert feed.spin_until(
                    lambda: (
                        len(blended_since(t_human)) >= 5
                        and bool(shares)
                        and 0.0 < shares[-1][1] < 1.0
                    ),
                    10.0,
                    sup,
                ), (shares[-3:], cmds.out[-3:])
                old_pid, old_epoch = sup.pid("arbiter"), shares[-1][2]
                alpha_at_kill = shares[-1][1]
                feed.signals_paused = True
                t_kill = steady_ns()
                os.kill(old_pid, signal.SIGKILL)
                assert feed.spin_until(
                    lambda: bool(cmds.stops_between(t_kill, steady_ns())), 5.0, sup
                ), cmds.out[-5:]
                feed.spin_until(lambda: False, 0.2, sup)
            finally:
                codes = sup.stop()
    last_msg = max(
        [t for t, m in feed.auth if m.epoch == old_epoch]
        + [t for t, _, e in shares if e == old_epoch]
    )
    assert last_msg <= t_kill + 20 * MS  # messages in flight at the kill
    stops = cmds.stops_between(last_msg, t_kill + 5_000 * MS)
    assert stops
    lapse = stops[0] - last_msg
    assert lapse <= TIMEOUT_NS + PERIOD_NS + SLACK_NS, f"{lapse / MS:.1f} ms"
    # nothing blended from the old arbiter's alpha after the lapse
    assert not [t for t in blended_since(stops[0]) if t < stops[0] + 200 * MS]
    print(
        f"blend: alpha {alpha_at_kill:.2f} at the kill; last authority/share"
        f" {(last_msg - t_kill) / MS:+.0f} ms from it; first stop {lapse / MS:.1f} ms after it"
        f" (timeout {TIMEOUT_NS / MS:.0f} ms + period {PERIOD_NS / MS:.0f} ms); exit codes {codes}"
    )
