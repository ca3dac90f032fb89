"""``topic echo``: print the messages of any topic as YAML, type discovered from the graph."""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any, NamedTuple

from pcrc_nodes.tools.errors import TopicNotFoundError
from pcrc_nodes.tools.graph import RosSession, adapted_qos, spin_until, wait_for_topic
from pcrc_nodes.tools.types import get_message
from pcrc_nodes.tools.yamlfmt import get_field, message_to_yaml

__all__ = ["EchoOptions", "echo"]


class EchoOptions(NamedTuple):
    """What ``echo`` subscribes to and how it prints."""

    topic: str
    #: stop after this many messages (``--once`` is 1); None echoes until stopped
    limit: int | None = None
    #: dotted path of the field to print instead of the whole message
    field: str | None = None
    #: seconds to wait for the topic to appear and, with ``limit``, for the messages
    timeout: float | None = 10.0
    reliability: str = "auto"
    durability: str = "auto"
    depth: int = 10
    #: strings and arrays longer than this are cut (None prints them whole)
    truncate_length: int | None = 128
    no_arr: bool = False


def echo(
    session: RosSession,
    options: EchoOptions,
    write: Callable[[str], None],
    stop: threading.Event | None = None,
) -> int:
    """Subscribe to ``options.topic`` with a QoS matching its publishers and ``write`` each
    message as YAML followed by ``---``; return how many were printed.

    Raises `TopicNotFoundError` if the topic has no publisher within the timeout, or if
    ``limit`` messages do not arrive within it; `FieldError` for a bad ``field``.
    """
    stop = stop if stop is not None else threading.Event()
    found = wait_for_topic(session, options.topic, options.timeout, stop=stop)
    node = session.node
    qos = adapted_qos(
        node.get_publishers_info_by_topic(found.name),
        reliability=options.reliability,
        durability=options.durability,
        depth=options.depth,
    )
    inbox: deque[Any] = deque()
    sub = node.create_subscription(
        get_message(found.type), found.name, lambda m: inbox.append(m), qos
    )
    printed = 0
    deadline = (
        time.monotonic() + options.timeout
        if options.limit is not None and options.timeout is not None
        else None
    )
    try:
        while not stop.is_set() and (options.limit is None or printed < options.limit):
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise TopicNotFoundError(
                    f"no message on {found.name!r} within {options.timeout:g} s "
                    f"({printed} of {options.limit} received)"
                )
            spin_until(session.executor, lambda: bool(inbox), left, stop=stop)
            while inbox and (options.limit is None or printed < options.limit):
                msg = inbox.popleft()
                value = get_field(msg, options.field) if options.field else msg
                text = message_to_yaml(
                    value, truncate_length=options.truncate_length, no_arr=options.no_arr
                )
                write(text + "---\n")
                printed += 1
    finally:
        node.destroy_subscription(sub)
    return printed
