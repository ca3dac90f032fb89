"""The SDK server's log lines become pcrc view's own: connected, left, left abruptly (why)."""

from __future__ import annotations

import logging

from pcrc_nodes.view.bridge import ServerLog


def _record(msg: str, level: int = logging.INFO) -> logging.LogRecord:
    return logging.LogRecord("foxglove.websocket.server", level, __file__, 1, msg, None, None)


def test_connect_abrupt_leave_and_clean_leave() -> None:
    """A reset without handshake is named on the leave line; a clean leave is plain; INFO noise
    is dropped and warnings pass through."""
    lines: list[str] = []
    log = ServerLog(lines.append)
    log.emit(_record("Registered client 127.0.0.1:5000"))
    log.emit(
        _record(
            "Error receiving from client 127.0.0.1:5000: WebSocket protocol error: Connection reset",
            logging.ERROR,
        )
    )
    log.emit(_record("Connection closed by client 127.0.0.1:5000"))
    log.emit(_record("Unregistered client 127.0.0.1:5000"))
    log.emit(_record("Registered client 127.0.0.1:6000"))
    log.emit(_record("Unregistered client 127.0.0.1:6000"))
    log.emit(_record("Slow client dropped messages", logging.WARNING))
    assert lines == [
        "client 127.0.0.1:5000 connected",
        "client 127.0.0.1:5000 left abruptly (WebSocket protocol error: Connection reset);"
        " its subscriptions are dropped, the cell is not affected",
        "client 127.0.0.1:6000 connected",
        "client 127.0.0.1:6000 left; its subscriptions are dropped, the cell is not affected",
        "server: Slow client dropped messages",
    ]
