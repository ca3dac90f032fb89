"""The mux in blend mode in a live C4 cell (real processes): while it blends (alpha strictly
between 0 and 1, from an arbiter with a shared-control ramp), a SIGKILL of the arbiter gives a
stop on its output within the authority timeout plus one output period of the arbiter's last
message. A smoke test of the wiring: the bound itself is pinned tick by tick on the core
(tests/core/act/test_blend.py)."""

from __future__ import annotations

import os
import signal
from collections.abc import Mapping
from pathlib import Path
from typing import Any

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
from pcrc_nodes.nodes.common import arrival_ns, steady_ns, with_info
from pcrc_nodes.nodes.mux_node import OUTPUT_QOS
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector
from tests.safety.test_mux_kill import MUX, PERIOD_NS, PLANNER, SLACK_NS, Commands
from tests.safety.test_restart import MS, TIMEOUT_NS, Feed, _cell

# solo: `make test` runs this file alone, not beside other live tests:
# it measures the blend's stop after a kill on the wall clock
pytestmark = pytest.mark.solo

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


#: trials at most: the cell restarts the arbiter 3 times; a trial is void when this process
#: stalled while it measured (its spin did not run: the lapse is the machine's, not the mux's)
TRIALS = 3


@pytest.mark.dds
@pytest.mark.slow
def test_killed_arbiter_stops_the_blending_mux_within_budget(tmp_path: Path) -> None:
    """Blended outputs (between the two sources) flow; SIGKILL the arbiter: the first stop
    comes within 0.5 s + one period (+ this process's slack) of its last message. Every time
    is the middleware's receive time in this process (not when its spin got to it)."""
    cell, path = _blend_cell(tmp_path)
    ns = cell.namespace
    void: list[str] = []
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
        with collector(env) as col:
            consumer = AuthorityConsumer(source=f"{ns}/arbiter", timeout_ns=TIMEOUT_NS)
            feed = Feed(col, ns, False, consumer)
            cmds = Commands()
            node = col.node
            shares: list[tuple[int, float, int]] = []  # (rx, alpha, epoch)

            def on_share(a: DiagnosticArray, info: Mapping[str, Any] | None = None) -> None:
                m = share_from_diagnostic_array(a)
                shares.append((arrival_ns(info, steady_ns()), m.alpha, m.epoch))

            node.create_subscription(
                DiagnosticArray,
                f"{ns}/pcrc/robot_share",
                with_info(on_share),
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
                Float64MultiArray, f"{ns}/cmd_out", with_info(cmds.on_out), OUTPUT_QOS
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
                for trial in range(1, TRIALS + 1):
                    feed.signals_paused = False
                    assert feed.until_human(30.0, sup), feed.auth[-3:]
                    t_human = steady_ns()
                    # blending: alpha strictly between 0 and 1, blended commands on the output
                    assert feed.spin_until(
                        lambda t0=t_human: (
                            len(blended_since(t0)) >= 5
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
                        lambda t0=t_kill: bool(cmds.stops_between(t0, steady_ns())), 5.0, sup
                    ), cmds.out[-5:]
                    feed.spin_until(lambda: False, 0.2, sup)
                    last_msg = max(
                        [t for t, m in feed.auth if m.epoch == old_epoch]
                        + [t for t, _, e in shares if e == old_epoch]
                    )
                    assert last_msg <= t_kill + 20 * MS  # messages in flight at the kill
                    # the lapse: the first stop after the last blended output (a stop before
                    # it, e.g. for a source this loaded process sent late, is not the lapse)
                    end = t_kill + 5_000 * MS
                    last_blend = max(
                        (t for t in blended_since(last_msg) if t < end), default=last_msg
                    )
                    stops = cmds.stops_between(last_blend, end)
                    assert stops, cmds.out[-5:]
                    lapse = stops[0] - last_msg
                    gap = feed.stalled(last_msg, stops[0])
                    if lapse > TIMEOUT_NS + PERIOD_NS + SLACK_NS and gap:
                        void.append(
                            f"trial {trial}: {lapse / MS:.0f} ms, stalled {gap / MS:.0f} ms"
                        )
                        # the restarted arbiter's first message before the next trial
                        assert feed.spin_until(
                            lambda e=old_epoch: any(m.epoch > e for _, m in feed.auth), 20.0, sup
                        ), sup.events
                        continue
                    break
                else:
                    pytest.fail(f"every trial void, this process stalled: {void}")
            finally:
                codes = sup.stop()
    assert lapse <= TIMEOUT_NS + PERIOD_NS + SLACK_NS, (
        f"{lapse / MS:.1f} ms (this process's longest stall then: {gap / MS:.0f} ms)"
    )
    # nothing blended from the old arbiter's alpha after the lapse (by the choice of the
    # first stop above: the last blend came before it, within the budget)
    assert last_blend < stops[0]
    print(
        f"blend: alpha {alpha_at_kill:.2f} at the kill; last authority/share"
        f" {(last_msg - t_kill) / MS:+.0f} ms from it; first stop {lapse / MS:.1f} ms after it"
        f" (timeout {TIMEOUT_NS / MS:.0f} ms + period {PERIOD_NS / MS:.0f} ms); trial {trial},"
        f" void before it: {void or 'none'}; exit codes {codes}"
    )
