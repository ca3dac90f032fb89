"""`pcrc view` drains its subscriptions on a timer instead of waking per message: a 100 Hz
stream still reaches the client whole, every message once, in the order it was published."""

from __future__ import annotations

import re
import time
from typing import Any

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from pcrc_nodes.view.client import FoxgloveClient, decoder_for
from tests.helpers.processes import PCRC, child
from tests.nodes.graph import collector, isolated_env

# solo: `make test` runs this file alone, not beside other live tests:
# it counts every message of a burst through the bridge
pytestmark = [pytest.mark.dds, pytest.mark.slow, pytest.mark.solo]

NS = "/drain"
N = 300


def _subscribed(client: FoxgloveClient, col: Any, pub: Any, name: str, view: Any) -> Any:
    """Subscribe to ``name``'s channel until the bridge's reliable reader has matched ``pub``
    (from then on nothing published is missed); its channel. A channel the bridge closed and
    advertised again under a new id (it logs why) is subscribed again, as Foxglove does."""
    subscribed: dict[str, Any] = {}

    def matched() -> bool:
        client.poll(0.0)
        ch = client.channel(name)
        if ch is not None and ch["id"] != subscribed.get("id"):
            client.subscribe([ch["id"]])
            subscribed.update(ch)
        return bool(pub.get_subscription_count() > 0)

    assert col.spin_until(matched, 30.0), view.err
    return client.channel(name) or subscribed


def test_every_message_of_a_100_hz_stream_arrives_once_in_order() -> None:
    """300 reliable JointStates at 100 Hz (several per 25 ms drain) are all delivered over the
    WebSocket, each once, in publication order, with the bytes the publisher sent."""
    env = isolated_env()
    name = f"{NS}/seq"
    with collector(env) as col, child([*PCRC, "view", NS, "--port", "0"], env=env) as view:
        pub = col.node.create_publisher(
            JointState, name, QoSProfile(depth=N, reliability=ReliabilityPolicy.RELIABLE)
        )
        pub.publish(JointState(name=["seq"], position=[-1.0]))  # advertises the topic
        assert view.wait_for_line(r"ws://127\.0\.0\.1:\d+", 60.0), view.err
        m = re.search(r"ws://127\.0\.0\.1:(\d+)", view.err)
        assert m is not None
        client = FoxgloveClient(f"ws://127.0.0.1:{m[1]}")
        try:
            assert client.poll_until(lambda: client.channel(name) is not None, 30.0), view.err
            channel = _subscribed(client, col, pub, name, view)
            for i in range(N):
                pub.publish(JointState(name=["seq"], position=[float(i)]))
                client.poll(0.0)
                time.sleep(0.01)  # paces the stream at 100 Hz, the Jexo's rate
            decode = decoder_for(channel)

            def seqs() -> list[float]:
                msgs = client.messages.get(channel["id"], [])
                return [decode(x.payload).position[0] for x in msgs]

            assert client.poll_until(lambda: seqs().count(float(N - 1)) >= 1, 30.0), seqs()[-5:]
        finally:
            client.close()
    got = [s for s in seqs() if s >= 0]
    assert got == [float(i) for i in range(N)], (len(got), got[:5], got[-5:])
