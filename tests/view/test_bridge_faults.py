"""`pcrc view` failing around a live cell: a refused bind and a client that vanishes without a
close frame each give a clear message, and the cell's nodes keep running and publishing."""

from __future__ import annotations

import re
import socket
from pathlib import Path

import pytest
from sensor_msgs.msg import JointState

from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.view.client import FoxgloveClient
from tests.helpers.processes import PCRC, child, run_pcrc
from tests.nodes.graph import collector, isolated_env

pytestmark = [pytest.mark.dds, pytest.mark.slow]

NS = "/anbot"


def test_refused_bind_and_abrupt_client_leave_the_cell_running(tmp_path: Path) -> None:
    """A second view on a taken port exits 2 naming the address; a client killed mid-stream is
    reported and dropped; the bridge keeps serving a new client; no cell node dies and the
    control value keeps flowing throughout; the simulator's topics vanish from the channels
    when it stops."""
    env = isolated_env()
    cell, path = load_cell("anbot_role_change")
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    with collector(env) as col:
        cv = col.listen(
            JointState, f"{NS}/pcrc/control_value", qos_profile(topic("pcrc/control_value").qos)
        )
        sup.start()
        try:
            with (
                child([*PCRC, "view", NS, "--port", "0"], env=env) as view,
                child([*PCRC, "sim", "anbot", "--scenario", "exp2", "-n", NS], env=env) as sim,
            ):
                assert view.wait_for_line(r"ws://127\.0\.0\.1:\d+", 60.0), view.err
                m = re.search(r"ws://127\.0\.0\.1:(\d+)", view.err)
                assert m is not None
                port = int(m[1])
                assert col.spin_until(lambda: len(cv) >= 5, 90.0), "no control value"

                # 1. the port is taken (by the first view): a clear error, exit 2, no traceback
                refused = run_pcrc(["view", NS, "--port", str(port)], env=env, timeout=60.0)
                assert refused.returncode == 2, refused.stderr
                assert f"cannot serve Foxglove on 127.0.0.1:{port}" in refused.stderr
                assert "Address already in use" in refused.stderr
                assert "--port" in refused.stderr and "Traceback" not in refused.stderr

                # 2. a subscribed client disappears without a close frame
                client = FoxgloveClient(f"ws://127.0.0.1:{port}")
                cv_channel = f"{NS}/pcrc/control_value"
                joints = f"{NS}/joint_states"  # only the bridge subscribes it in this cell
                assert client.poll_until(
                    lambda: (
                        client.channel(cv_channel) is not None
                        and client.channel(joints) is not None
                    ),
                    60.0,
                )
                client.subscribe(c["id"] for c in list(client.channels.values()))
                assert client.poll_until(
                    lambda: bool(client.messages.get(client.channel(cv_channel)["id"])), 60.0
                )
                assert col.spin_until(
                    lambda: bool(col.node.get_subscriptions_info_by_topic(joints)), 30.0
                )
                sock = client.ws.socket
                sock.shutdown(socket.SHUT_RDWR)
                sock.close()
                assert view.wait_for_line(r"client \S+ left abruptly", 30.0), view.err
                # the ROS subscriptions only that client needed are released
                assert col.spin_until(
                    lambda: not col.node.get_subscriptions_info_by_topic(joints), 30.0
                )
                before = len(cv)

                # 3. the bridge serves the next client; the cell went on all along
                again = FoxgloveClient(f"ws://127.0.0.1:{port}")
                assert again.poll_until(lambda: again.channel(cv_channel) is not None, 60.0)
                again.subscribe([again.channel(cv_channel)["id"]])
                assert again.poll_until(
                    lambda: len(again.messages.get(again.channel(cv_channel)["id"], [])) >= 3, 60.0
                ), view.err
                assert col.spin_until(lambda: len(cv) >= before + 10, 60.0)

                # 4. the simulator stops: its topics and the derived frames are unadvertised
                assert again.channel(joints) is not None and again.channel(f"{NS}/view/tf")
                sim.stop()
                assert again.poll_until(
                    lambda: (
                        again.channel(joints) is None and again.channel(f"{NS}/view/tf") is None
                    ),
                    60.0,
                ), sorted(c["topic"] for c in again.channels.values())
                assert again.channel(cv_channel) is not None  # the cell's own topics stay
                again.close()
                assert view.proc.poll() is None, view.err
                assert "Traceback" not in view.err
            assert sup.poll() == [], "a cell node died"
            assert all(p.restarts == 0 for p in sup.procs)
        finally:
            sup.stop()
