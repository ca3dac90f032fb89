"""A message `pcrc topic echo --once` printed, also heard by a Foxglove client of `pcrc view`.

The SDK's WebSocket server keeps at most 1024 outgoing messages per client and drops the oldest
when a client falls behind (``message_backlog_size``, its default). On a full machine the test's
client can fall behind by that much, and in one clean run it skipped past the echoed seq. So the
tests echo, wait until the client has heard that seq or gone past it, and echo again if it went
past, three times at most. Each echoed message that arrives is compared field by field; a
client that misses all three fails."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import yaml

from pcrc_nodes.view.client import FoxgloveClient
from tests.helpers.processes import run_pcrc

__all__ = ["echo_heard_by_client"]


def _seq(values: Sequence[Any]) -> int:
    return int(next(kv.value for kv in values if kv.key == "seq"))


def echo_heard_by_client(
    topic: str,
    client: FoxgloveClient,
    channel_id: int,
    decode: Callable[[bytes], Any],
    env: dict[str, str],
    drain: Callable[[], None],
    tries: int = 3,
    timeout: float = 30.0,
) -> tuple[dict[str, Any], list[int]]:
    """The first status of the echoed DiagnosticArray that the client heard too (as YAML
    gives it), and the seqs echoed on the way; AssertionError if the client missed them all."""
    seen = [0]
    tried: list[int] = []
    for _ in range(tries):
        echo = run_pcrc(["topic", "echo", topic, "--once"], env=env)
        assert echo.returncode == 0, echo.stderr
        status = yaml.safe_load(echo.stdout.split("---")[0])["status"][0]
        want = int(next(kv["value"] for kv in status["values"] if kv["key"] == "seq"))
        tried.append(want)
        heard = [False]

        def heard_or_passed(want: int = want, heard: list[bool] = heard) -> bool:
            drain()
            new = client.messages.get(channel_id, [])[seen[0] :]
            seen[0] += len(new)
            seqs = [_seq(decode(m.payload).status[0].values) for m in new]
            heard[0] = heard[0] or want in seqs
            return heard[0] or any(s > want for s in seqs)

        assert client.poll_until(heard_or_passed, timeout), ("client silent", tried)
        if heard[0]:
            return status, tried
    raise AssertionError(f"the client missed every echoed seq {tried}")
