"""`pcrc up`: separate processes, a dying node is named, restart by policy, clean stop."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray

from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_nodes.launch.cell import ROOT, load_cell
from pcrc_nodes.launch.errors import NodeDiedError
from pcrc_nodes.launch.supervisor import Supervisor
from tests.nodes.graph import collector, isolated_env

pytestmark = pytest.mark.dds

C4 = str(ROOT / "config" / "anbot_role_change.yaml")


def _cell(
    tmp: Path, nodes: list[dict], policy: str = "never", restarts: int = 0, **extra: object
) -> Path:
    p = tmp / "cell.yaml"
    p.write_text(
        yaml.safe_dump(
            {
                "cell": "t",
                "namespace": "/t",
                "case_study": C4,
                "restart": {"policy": policy, "max_restarts": restarts},
                "nodes": nodes,
                **extra,
            }
        )
    )
    return p


def _wait(sup: Supervisor, timeout: float) -> NodeDiedError | None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            sup.poll()
        except NodeDiedError as e:
            return e
        sup.wait_any(0.05)  # every exit is restarted or raised by the next poll
    return None


BAD = {"name": "tracker_x", "executable": "pcrc-tracker", "parameters": {"component": "x"}}
GOOD = {"name": "arbiter", "executable": "pcrc-arbiter"}


def _first_death(tmp_path: Path, nodes: list[dict], **env: str) -> NodeDiedError | None:
    """Start a cell of ``nodes`` (extra environment ``env``); the first node death, if any."""
    cell, path = load_cell(str(_cell(tmp_path, nodes)))
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env={**isolated_env(), **env})
    sup.start()
    try:
        return _wait(sup, 30.0)
    finally:
        sup.stop()


def test_dead_node_is_named_with_its_log(tmp_path: Path) -> None:
    """A node that exits (bad parameter) raises NodeDiedError naming it and quoting its log."""
    err = _first_death(tmp_path, [GOOD, BAD])
    assert err is not None and err.name == "tracker_x" and err.code == 2
    assert "component = 'x'" in str(err)


def test_unknown_executor_is_a_named_configuration_error(tmp_path: Path) -> None:
    """PCRC_EXECUTOR must be events or single: anything else stops the node with exit 2."""
    err = _first_death(tmp_path, [GOOD], PCRC_EXECUTOR="multi")
    assert err is not None and err.name == "arbiter" and err.code == 2
    assert "PCRC_EXECUTOR = 'multi': expected one of events, single" in str(err)


def _crasher(tmp: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    """A node executable on PATH that dies at once with exit code 3 (a crash, not a
    configuration error)."""
    bin_dir = tmp / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "pcrc-test-crasher"
    exe.write_text("#!/bin/sh\necho crashing >&2\nexit 3\n")
    exe.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    return {"name": "crasher", "executable": "pcrc-test-crasher", "case_study": False}


def test_restart_policy_restarts_then_gives_up(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """on-failure with max_restarts 2: a crashing node is restarted twice, the third death is
    fatal."""
    cell, path = load_cell(str(_cell(tmp_path, [_crasher(tmp_path, monkeypatch)], "on-failure", 2)))
    sup = Supervisor(
        cell, path.parent, tmp_path / "logs", env={**isolated_env(), "PATH": os.environ["PATH"]}
    )
    sup.start()
    try:
        err = _wait(sup, 60.0)
    finally:
        sup.stop()
    assert err is not None and err.name == "crasher" and err.code == 3
    assert [e for e in sup.events if "restart" in e] == [
        "node crasher exited with 3; restart 1/2",
        "node crasher exited with 3; restart 2/2",
    ]


def test_configuration_error_is_never_restarted(tmp_path: Path) -> None:
    """on-failure with restarts left: a node that exited 2 (bad configuration) is not
    restarted; the error says so."""
    cell, path = load_cell(str(_cell(tmp_path, [BAD], "on-failure", 3)))
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=isolated_env())
    sup.start()
    try:
        err = _wait(sup, 60.0)
    finally:
        sup.stop()
    assert err is not None and err.name == "tracker_x" and err.config_error
    assert sup.events == []
    assert sup.procs[0].history == [2]
    assert "a configuration error (not restarted)" in str(err)


def test_dead_group_is_restarted_whole_by_its_policy(tmp_path: Path) -> None:
    """A composed group killed (SIGKILL) is restarted as one process with all its nodes, by
    the group's own restart policy; the supervisor reports it as a group."""
    two = [GOOD, {"name": "aggregator", "executable": "pcrc-aggregator"}]
    group = {"name": "core", "nodes": ["arbiter", "aggregator"]}
    group["restart"] = {"policy": "on-failure", "max_restarts": 1}
    cell, path = load_cell(str(_cell(tmp_path, two, compose=[group])))
    env = isolated_env()
    sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
    assert [p.nodes for p in sup.procs] == [("arbiter", "aggregator")]
    with collector(env) as col:
        diags = col.listen(DiagnosticArray, "/diagnostics", qos_profile(QosKind.STREAM))
        both = {"/t/arbiter", "/t/aggregator"}

        def reporting() -> set[str]:
            return {st.name for m in diags for st in m.status}

        sup.start()
        try:
            assert col.spin_until(lambda: both <= reporting(), 60.0), reporting()
            old = sup.pid("aggregator")
            assert sup.pid("arbiter") == old == sup.pid("core")
            os.kill(old, signal.SIGKILL)
            assert col.spin_until(lambda: bool(sup.poll() or sup.events), 30.0)
            assert sup.events == ["group core exited with -9; restart 1/1"]
            assert sup.pid("core") != old
            diags.clear()  # from here on, only the restarted process reports
            assert col.spin_until(lambda: both <= reporting(), 60.0), reporting()
            sup.poll()
        finally:
            sup.stop()


def _up_command(cell: Path, logs: Path, *extra: str) -> list[str]:
    """`pcrc up CELL --no-status --log-dir LOGS ...` as a subprocess command."""
    up = [sys.executable, "-m", "pcrc_nodes.cli.main", "up"]
    return [*up, str(cell), "--no-status", "--log-dir", str(logs), *extra]


def test_pcrc_up_cli_exits_nonzero_naming_the_node(tmp_path: Path) -> None:
    """The CLI reports the dead node and exits 2."""
    p = _cell(tmp_path, [GOOD, BAD])
    r = subprocess.run(
        _up_command(p, tmp_path / "logs", "--duration", "60"),
        capture_output=True,
        text=True,
        timeout=90,
        env=isolated_env(),
    )
    assert r.returncode == 2
    assert "stopping the cell: node tracker_x exited for a configuration error" in r.stderr
    assert "Traceback" not in r.stderr


def test_pcrc_up_out_of_range_parameter_stops_the_cell_once(tmp_path: Path) -> None:
    """An out-of-range parameter: the node exits 2 with one line naming the parameter, its
    range and the value; `pcrc up` (restart policy on-failure) does not restart it."""
    bad = {"name": "tracker_a", "executable": "pcrc-tracker"}
    bad["parameters"] = {"component": "a", "tick_delay": 50.0}
    p = _cell(tmp_path, [GOOD, bad], "on-failure", 3)
    r = subprocess.run(
        _up_command(p, tmp_path / "logs", "--duration", "60"),
        capture_output=True,
        text=True,
        timeout=90,
        env=isolated_env(),
    )
    assert r.returncode == 2
    assert "restart" not in r.stdout
    assert "stopping the cell: node tracker_a exited for a configuration error" in r.stderr
    log = (tmp_path / "logs" / "tracker_a.log").read_text()
    errors = [line for line in log.splitlines() if "error" in line.lower()]
    assert errors == [
        "pcrc node: error: parameter /t/tracker_a.tick_delay = 50.0: expected a float in [0, 10]"
    ]
    assert "Traceback" not in log


def _up_two_nodes(tmp_path: Path, out: int, **extra: object) -> subprocess.Popen[str]:
    """`pcrc up` of an arbiter + aggregator cell, returned once both nodes are in the graph."""
    p = _cell(tmp_path, [GOOD, {"name": "aggregator", "executable": "pcrc-aggregator"}], **extra)
    env = isolated_env()
    proc = subprocess.Popen(
        _up_command(p, tmp_path / "logs"), stdout=out, stderr=out, text=True, env=env
    )
    with collector(env) as col:
        up = col.spin_until(
            lambda: {"arbiter", "aggregator"} <= set(col.node.get_node_names()), 60.0
        )
    if not up:
        proc.kill()
        proc.wait(30)
        raise AssertionError("nodes did not come up")
    return proc


def test_pcrc_up_stops_every_node_on_sigint(tmp_path: Path) -> None:
    """Ctrl-C stops all nodes cleanly (exit codes 0) and the launcher exits 0."""
    proc = _up_two_nodes(tmp_path, subprocess.PIPE)
    try:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=90)  # generous: a loaded 2-core machine is slow
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, err
    assert "arbiter=0" in out and "aggregator=0" in out


def test_pcrc_up_runs_a_cell_group_in_one_process(tmp_path: Path) -> None:
    """A cell file's compose group: both nodes in the graph from one process, and Ctrl-C
    stops it cleanly."""
    proc = _up_two_nodes(tmp_path, subprocess.PIPE, compose=[["arbiter", "aggregator"]])
    try:
        import psutil

        cmds = [" ".join(k.cmdline()) for k in psutil.Process(proc.pid).children()]
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
    assert len(cmds) == 1 and "pcrc-container --group group1" in cmds[0], cmds
    assert "2 nodes in 1 processes" in out and "composed: group1 (arbiter, aggregator)" in out
    assert proc.returncode == 0, err
    assert "stopped: group1=0" in out


def test_killed_launcher_leaves_no_orphan_nodes(tmp_path: Path) -> None:
    """SIGKILL of `pcrc up` takes its node processes down with it (parent-death signal)."""
    import psutil

    proc = _up_two_nodes(tmp_path, subprocess.DEVNULL)
    try:
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 2
    finally:
        proc.kill()
        proc.wait(30)
    _gone, alive = psutil.wait_procs(children, timeout=30)

    def running(c: psutil.Process) -> bool:
        # a dead grandchild stays a zombie until the machine's init reaps it, which it may
        # be slow to do (this VM's PID 1): dead either way, no orphan node
        try:
            return c.status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    alive = [c for c in alive if running(c)]
    for c in alive:
        c.kill()
    assert not alive, f"orphans left: {[c.pid for c in alive]}"
