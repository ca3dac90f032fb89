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


def _at(msg: str, t: float, level: int = logging.ERROR) -> logging.LogRecord:
    r = _record(msg, level)
    r.created = t
    return r


def test_a_flood_from_one_client_writes_a_few_lines_and_counts_all() -> None:
    """127 failed sends to a vanished client (issue 22, finding 7: one line each before) give
    3 lines, then one line a period saying how many were held; all 127 are counted by reason,
    and its leave line says what was held back."""
    lines: list[str] = []
    log = ServerLog(lines.append)
    log.emit(_at("Registered client 127.0.0.1:5000", 0.0, logging.INFO))
    pipe = "Error sending to client 127.0.0.1:5000: Broken pipe (os error 32)"
    for k in range(127):  # within one second
        log.emit(_at(pipe, k / 127))
    assert len(lines) == 1 + 3
    assert all("Broken pipe" in x for x in lines[1:])
    log.emit(_at(pipe, 10.5))
    assert lines[-1].endswith("(124 more like it held back in the last 10 s)")
    for k in range(50):  # the next period: one line again at most
        log.emit(_at(pipe, 11 + k / 50))
    assert len(lines) == 5  # the period from 10.5 s has had its one line
    (c,) = log.limit.counts()
    assert (c.seen, c.held) == (178, 174)
    assert c.reason == "Error sending to client <client>: Broken pipe (os error #)"
    log.emit(_at("Unregistered client 127.0.0.1:5000", 12.0, logging.INFO))
    assert lines[-1] == "client 127.0.0.1:5000: 50 more server lines about it were held back"


def test_each_reason_and_each_client_has_its_own_budget_within_a_total() -> None:
    """A second reason from the same client gets its own few lines; many clients together
    write at most ``total`` lines a period."""
    lines: list[str] = []
    log = ServerLog(lines.append)
    for k in range(10):
        log.emit(_at("Invalid message from 127.0.0.1:5000: Unknown binary opcode 7", k * 0.01))
        log.emit(_at("Invalid message from 127.0.0.1:5000: expected ident at line 1", k * 0.01))
    assert len(lines) == 6
    lines.clear()
    for port in range(6000, 6100):  # 100 clients, 5 messages each, within one period
        for k in range(5):
            log.emit(_at(f"Invalid message from 127.0.0.1:{port}: Unknown binary opcode {k}", 1.0))
    assert len(lines) == log.limit.total - 6  # the budget the first client left
    seen = {c.reason: c.seen for c in log.limit.counts()}
    assert seen["Invalid message from <client>: Unknown binary opcode #"] == 510


def test_server_log_counts_go_to_diagnostics() -> None:
    """The bridge's /diagnostics status: WARN with the totals and the counts per reason."""
    from diagnostic_msgs.msg import DiagnosticStatus

    from pcrc_nodes.view.bridge import server_log_diagnostics
    from pcrc_nodes.view.loglimit import LogLimit

    limit = LogLimit()
    assert server_log_diagnostics(limit, "v", 0).status[0].level == DiagnosticStatus.OK
    for k in range(40):
        limit.offer(f"Invalid message from 127.0.0.1:5000: Unknown binary opcode {k}", 0.0)
    st = server_log_diagnostics(limit, "v", 1_500_000_000).status[0]
    values = {kv.key: kv.value for kv in st.values}
    assert st.level == DiagnosticStatus.WARN and st.name == "v: client messages"
    assert values["seen"] == "40" and values["held_back"] == "37"
    assert values["reason: Invalid message from <client>: Unknown binary opcode #"] == (
        "seen 40, held back 37"
    )
