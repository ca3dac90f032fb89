"""A minimal Foxglove WebSocket client (protocol v1), enough to test and measure the bridge.

It offers the subprotocols ``foxglove.websocket.v1`` and ``foxglove.sdk.v1``: the Foxglove SDK
server (0.30) names the same v1 message set ``foxglove.sdk.v1`` and refuses a client that offers
only the old name. It reads ``serverInfo``, ``advertise`` and ``unadvertise``, sends
``subscribe``, and collects the binary message-data frames (opcode 1: subscription id, log
time, payload). Payloads are decoded with the schema each channel was advertised with:
ros2msg + CDR through Foxglove's own ``mcap_ros2`` parser, protobuf through the advertised
file descriptor set (both optional packages, imported only to decode).
"""

from __future__ import annotations

import base64
import json
import struct
import time
from collections.abc import Callable, Iterable
from contextlib import ExitStack
from typing import Any, NamedTuple

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect
from websockets.typing import Subprotocol

__all__ = ["SUBPROTOCOLS", "FoxgloveClient", "Message", "decoder_for"]

SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")
_MESSAGE_DATA = 0x01
#: frames read at most between two checks of a poll_until condition
_BATCH = 50


class Message(NamedTuple):
    """One message-data frame: the channel it belongs to, its log time (ns) and payload."""

    channel_id: int
    log_time: int
    payload: bytes


class FoxgloveClient:
    """Connect to ``url``; `poll` reads frames into `channels` and `messages`."""

    def __init__(self, url: str, timeout: float = 10.0) -> None:
        self._stack = ExitStack()
        self.ws: ClientConnection = self._stack.enter_context(
            connect(
                url,
                subprotocols=[Subprotocol(p) for p in SUBPROTOCOLS],
                open_timeout=timeout,
                max_size=None,
                # No keepalive pings, and a deep receive queue: a test's reader that falls
                # behind on a full machine let websockets' 16-frame queue fill, which stops its
                # reading thread, so the server's pong sat unread and the ping timeout closed the
                # connection ("keepalive ping failed"). The server is local; a dead one closes
                # the socket.
                ping_interval=None,
                max_queue=4096,
            )
        )
        self.subprotocol = self.ws.subprotocol
        self.server_info: dict[str, Any] = {}
        self.channels: dict[int, dict[str, Any]] = {}
        self.messages: dict[int, list[Message]] = {}
        self._subs: dict[int, int] = {}  # subscription id -> channel id
        self._next_sub = 1
        #: why the connection closed, once it has
        self.closed: ConnectionClosed | None = None

    def poll(self, timeout: float = 0.1) -> bool:
        """Read one frame if any arrives within ``timeout``; False on timeout."""
        try:
            frame = self.ws.recv(timeout=timeout)
        except TimeoutError:
            return False
        if isinstance(frame, str):
            self._on_text(json.loads(frame))
        elif frame and frame[0] == _MESSAGE_DATA:
            sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
            ch = self._subs.get(sub_id)
            if ch is not None:
                self.messages.setdefault(ch, []).append(Message(ch, log_time, bytes(frame[13:])))
        return True

    def _on_text(self, msg: dict[str, Any]) -> None:
        op = msg.get("op")
        if op == "serverInfo":
            self.server_info = msg
        elif op == "advertise":
            for ch in msg["channels"]:
                self.channels[int(ch["id"])] = ch
        elif op == "unadvertise":
            for cid in msg["channelIds"]:
                self.channels.pop(int(cid), None)

    def poll_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Poll until ``done()`` or the deadline; True if done."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if done():
                return True
            try:
                # every frame already here, then ``done()`` again: a check per frame let a
                # reader on a full machine fall behind the server for good
                if self.poll(min(0.1, max(0.0, deadline - time.monotonic()))):
                    for _ in range(_BATCH):
                        if not self.poll(0.0):
                            break
            except ConnectionClosed as e:
                self.closed = e
                return done()
        return done()

    def channel(self, topic: str) -> dict[str, Any] | None:
        """The advertised channel of ``topic``, if any."""
        return next((c for c in self.channels.values() if c["topic"] == topic), None)

    def subscribe(self, channel_ids: Iterable[int]) -> None:
        """Subscribe to channels (one subscription each)."""
        subs = []
        for cid in channel_ids:
            if cid in self._subs.values():
                continue
            self._subs[self._next_sub] = cid
            subs.append({"id": self._next_sub, "channelId": cid})
            self._next_sub += 1
        if subs:
            self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def close(self) -> None:
        """Close the connection cleanly."""
        self._stack.close()


def decoder_for(channel: dict[str, Any]) -> Callable[[bytes], Any]:
    """A function decoding this channel's payloads with the schema it was advertised with."""
    encoding, schema_encoding = channel["encoding"], channel.get("schemaEncoding")
    if encoding == "cdr" and schema_encoding == "ros2msg":
        from mcap.records import Schema
        from mcap_ros2.decoder import DecoderFactory

        text = str(channel["schema"]).encode()
        schema = Schema(id=1, name=channel["schemaName"], encoding="ros2msg", data=text)
        decode = DecoderFactory().decoder_for("cdr", schema)
        if decode is None:
            raise ValueError(f"no ROS 2 decoder for schema {channel['schemaName']!r}")
        return decode
    if encoding == "protobuf" and schema_encoding == "protobuf":
        from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

        fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
        pool = descriptor_pool.DescriptorPool()
        for f in fds.file:
            pool.Add(f)
        cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))
        return lambda data: cls.FromString(data)
    raise ValueError(f"cannot decode {encoding!r} with a {schema_encoding!r} schema")
