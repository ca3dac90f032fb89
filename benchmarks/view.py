"""CPU of ``pcrc view`` beside the live ANBOT suite (C1 cell, ``anbot_normal``, real rate)
and beside the live Jexo exoskeleton cell (``jexo_assist`` as shipped: simulator, rules, mux).

Per cell, four windows in one run, side by side: the cell alone; the cell with the bridge and no
client; with a client subscribed to what the shipped layout shows (ANBOT: confidence, control
value, authority, lock, diagnostics, frame transforms and scene; Jexo: authority, F_H, F_R,
F_G, raw grip frames, diagnostics, frame transforms and scene, and the chain's topics once the
cell has them); and with a client subscribed to every channel. Each window samples every
process's CPU (% of one core) with psutil. The bridge is its own process, so what it costs
shows in its own row and the cell's figure says whether it slowed the cell. The simulators are
not counted in the cell's figure. The stage has a deadline of its own: whatever happens, it
stops its processes within it.
"""

from __future__ import annotations

import re
import subprocess
import sys
import threading
import time
from typing import Any

from benchmarks.dds import logs_dir, ros_env
from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "view"
GOAL_CPU = 10.0
KEY = "anbot_normal"
NS = "/anbot"
#: the channels the shipped ANBOT layout subscribes (config/foxglove/anbot_grit_blasting.json)
LAYOUT_TOPICS = (
    f"{NS}/pcrc/confidence",
    f"{NS}/pcrc/control_value",
    f"{NS}/pcrc/authority",
    f"{NS}/pcrc/robot_in_control",
    "/diagnostics",
    f"{NS}/view/tf",
    f"{NS}/view/scene",
)
JEXO_NS = "/jexo"
#: the channels the shipped Jexo layout subscribes (config/foxglove/jexo_assist.json); the
#: chain's (confidence, control value, lock) only where the cell publishes them
JEXO_LAYOUT_TOPICS = (
    f"{JEXO_NS}/pcrc/confidence",
    f"{JEXO_NS}/pcrc/control_value",
    f"{JEXO_NS}/pcrc/authority",
    f"{JEXO_NS}/pcrc/robot_in_control",
    f"{JEXO_NS}/handlebar/wrench",
    f"{JEXO_NS}/jexo/guidance/applied",
    f"{JEXO_NS}/grip/frame",
    "/diagnostics",
    f"{JEXO_NS}/view/tf",
    f"{JEXO_NS}/view/scene",
    f"{JEXO_NS}/view/grip_force",
)
#: the layout's topics every version of the Jexo cell publishes (waited for)
JEXO_REQUIRED = tuple(t for t in JEXO_LAYOUT_TOPICS if "/pcrc/" not in t or "authority" in t)
_SIMS = ("pcrc-sim", "pcrc-jexo-sim")
_VIEW = [sys.executable, "-c", "import sys; from pcrc_nodes.cli.main import main; sys.exit(main())"]


class _StopError(Exception):
    """Raised from run_live's tick callback to end the session early."""


class _Sampler:
    """psutil CPU of this process's descendants, averaged over a window, per pid."""

    def __init__(self) -> None:
        import psutil

        self._me = psutil.Process()
        self._procs: dict[int, Any] = {}
        self.names: dict[int, str] = {}

    def window(self, seconds: float, alive: threading.Event) -> dict[int, float]:
        import psutil

        samples: dict[int, list[float]] = {}
        end = time.monotonic() + seconds
        primed: set[int] = set()
        while time.monotonic() < end and not alive.is_set():
            for p in self._me.children(recursive=True):
                if p.pid not in self._procs:
                    try:
                        self.names[p.pid] = _label(" ".join(p.cmdline()))
                    except psutil.Error:
                        continue
                    self._procs[p.pid] = p
            for pid, p in list(self._procs.items()):
                try:
                    c = p.cpu_percent(None)
                except psutil.Error:
                    self._procs.pop(pid)
                    continue
                if pid in primed:  # the first reading covers the time before this window
                    samples.setdefault(pid, []).append(c)
                primed.add(pid)
            time.sleep(1.0)
        return {pid: sum(v) / len(v) for pid, v in samples.items() if v}


def _label(cmd: str) -> str:
    if " view " in f" {cmd} " and "pcrc_nodes.cli.main" in cmd:
        return "pcrc view"
    for part in cmd.split():
        base = part.rsplit("/", 1)[-1]
        if base.startswith("pcrc-"):
            return base
    return cmd.split()[0].rsplit("/", 1)[-1] if cmd else "?"


#: s of an ANBOT session outside the four windows: the bridge's start-up and the client's
#: subscribing between windows
_ANBOT_SPARE_S = 12.0


def run(level: Level, command: str) -> list[Row]:
    """Measure the windows beside each cell within the stage's deadline."""
    window = pick(level, 3.0, 12.0, 30.0)
    deadline = time.monotonic() + pick(level, 150.0, 240.0, 360.0)
    rows = _anbot(window, time.monotonic() + (deadline - time.monotonic()) / 2, command)
    rows += _jexo(window, deadline, command)
    return rows


class _Windows:
    """The bridge's windows beside a running cell: idle, layout, all."""

    def __init__(self, sampler: _Sampler, failed: threading.Event, window: float) -> None:
        self.sampler, self.failed, self.window = sampler, failed, window
        self.results: dict[str, dict[int, float]] = {}
        self.received: dict[str, float] = {}
        self.error: list[BaseException] = []

    def measure(
        self, ns: str, layout: tuple[str, ...], required: tuple[str, ...], deadline: float
    ) -> None:
        """Start ``pcrc view ns``, sample the three windows, stop it (errors are kept)."""
        import os

        from pcrc_nodes.view.client import FoxgloveClient

        view: subprocess.Popen[str] | None = None
        client: FoxgloveClient | None = None
        try:
            view = subprocess.Popen(
                [*_VIEW, "view", ns, "--port", "0"],
                env=dict(os.environ),
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
            )
            port = _read_port(view, deadline)
            self.results["idle"] = self.sampler.window(self.window, self.failed)
            self.received["idle"] = 0.0  # no client is connected in this window
            client = FoxgloveClient(f"ws://127.0.0.1:{port}")
            c = client
            c.poll_until(
                lambda: all(c.channel(t) for t in required),
                max(1.0, min(60.0, deadline - time.monotonic())),
            )
            pumping = threading.Event()
            pump = threading.Thread(target=_pump, args=(c, pumping), daemon=True)
            c.subscribe(ch["id"] for t in layout if (ch := c.channel(t)))
            pump.start()
            n0 = _count(c)
            self.results["layout"] = self.sampler.window(self.window, self.failed)
            self.received["layout"] = (_count(c) - n0) / self.window
            c.subscribe(list(c.channels))
            n0 = _count(c)
            self.results["all"] = self.sampler.window(self.window, self.failed)
            self.received["all"] = (_count(c) - n0) / self.window
            pumping.set()
            pump.join(5.0)
        except BaseException as e:  # a failed stage is a row, never a crash
            self.error.append(e)
        finally:
            if client is not None:
                try:
                    client.close()
                except Exception as e:  # already gone
                    self.error.append(e)
            if view is not None:
                view.terminate()
                try:
                    view.wait(10.0)
                except subprocess.TimeoutExpired:
                    view.kill()
                    view.wait(5.0)


def _anbot(window: float, deadline: float, command: str) -> list[Row]:
    """The ANBOT suite (run_live of anbot_normal) alone, then beside the bridge; the windows
    are shortened to fit the scenario (its four windows and the bridge's start-up inside it:
    the full level's 30 s windows outlast anbot_normal's 63 s)."""
    from pcrc_nodes.bags.live import SCENARIO_CELLS, SCENARIO_MODES, run_live
    from pcrc_nodes.nodes.sim_node import streams

    _cell, sim_cell, scenario = SCENARIO_CELLS[KEY]
    duration, _ = streams(sim_cell, scenario, 0, SCENARIO_MODES.get(KEY, "open_loop"))
    window = min(window, (duration - _ANBOT_SPARE_S) / 4)
    logs = logs_dir("pcrc-bench-view-")
    stop, started, failed = threading.Event(), threading.Event(), threading.Event()
    sampler = _Sampler()
    w = _Windows(sampler, failed, window)

    def on_tick(_st: Any, _frac: float) -> None:
        started.set()
        if stop.is_set():
            raise _StopError

    def live() -> None:
        try:
            run_live(KEY, bag=None, logs=logs, rate=1.0, on_tick=on_tick, timeout=300.0)
        except _StopError:
            pass
        except BaseException as e:  # reported in the rows
            w.error.append(e)
            failed.set()
        finally:
            started.set()
            if not stop.is_set():  # the session ended by itself: later windows measure nothing
                w.error.append(RuntimeError("the ANBOT session ended before the last window"))
                failed.set()

    with ros_env():
        th = threading.Thread(target=live, name="bench-view-live", daemon=True)
        th.start()
        try:
            started.wait(max(1.0, deadline - time.monotonic()))
            w.results["suite"] = sampler.window(window, failed)
            w.measure(NS, LAYOUT_TOPICS, LAYOUT_TOPICS, deadline)
        finally:
            stop.set()
            th.join(max(1.0, min(60.0, deadline - time.monotonic())))
    note = f"run_live({KEY!r}, rate=1.0) + pcrc view {NS}; windows of {window:g} s in one run"
    return _rows("", w, sampler.names, note, command)


def _jexo(window: float, deadline: float, command: str) -> list[Row]:
    """The shipped Jexo cell (Supervisor, real rate) alone, then beside the bridge; the cell
    counts as running once this process has received its joint states and authority."""
    import os

    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from benchmarks.dds import context, spin_until
    from pcrc_msgs_py.contract import qos_profile, topic
    from pcrc_nodes.launch.cell import load_cell
    from pcrc_nodes.launch.supervisor import Supervisor

    sampler = _Sampler()
    failed = threading.Event()
    w = _Windows(sampler, failed, window)
    cell, path = load_cell("jexo_assist")
    duration = 4 * window + 90.0  # the session outlasts the four windows and the start-up
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, "duration": duration}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes})
    logs = logs_dir("pcrc-bench-view-jexo-")
    with ros_env() as domain, context(domain) as ctx:
        node = Node("bench_view_jexo", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        got: list[Any] = []
        node.create_subscription(
            JointState,
            f"{JEXO_NS}/joint_states",
            got.append,
            qos_profile(topic("joint_states").qos),
        )
        sup = Supervisor(cell, path.parent, logs, env=dict(os.environ))
        sup.start()
        try:
            if not spin_until(ex, lambda: len(got) >= 100, max(1.0, deadline - time.monotonic())):
                raise TimeoutError(f"no joint states from the Jexo cell: {sup.poll()}")
            ex.remove_node(node)  # this process's DDS reader is not part of what is measured
            node.destroy_node()
            w.results["suite"] = sampler.window(window, failed)
            w.measure(JEXO_NS, JEXO_LAYOUT_TOPICS, JEXO_REQUIRED, deadline)
        except BaseException as e:  # a failed stage is a row, never a crash
            w.error.append(e)
        finally:
            sup.stop()
            ex.shutdown()
    note = (
        f"Supervisor(jexo_assist as shipped, sim duration {duration:g} s, rate 1.0) + pcrc view"
        f" {JEXO_NS}; windows of {window:g} s in one run"
    )
    return _rows("jexo: ", w, sampler.names, note, command)


def _read_port(view: subprocess.Popen[str], deadline: float) -> int:
    assert view.stderr is not None
    while time.monotonic() < deadline:
        line = view.stderr.readline()
        if not line:
            raise RuntimeError(f"pcrc view exited with {view.wait(5.0)} before serving")
        m = re.search(r"ws://127\.0\.0\.1:(\d+)", line)
        if m:
            threading.Thread(target=view.stderr.read, daemon=True).start()  # keep the pipe open
            return int(m[1])
    raise TimeoutError("pcrc view did not start serving before the stage's deadline")


def _pump(client: Any, done: threading.Event) -> None:
    while not done.is_set():
        try:
            client.poll(0.1)
        except Exception:
            return


def _count(client: Any) -> int:
    return sum(len(v) for v in client.messages.values())


def _rows(prefix: str, w: _Windows, names: dict[int, str], note: str, command: str) -> list[Row]:
    def split(cpu: dict[int, float]) -> tuple[float, float]:
        mine = [c for p, c in cpu.items() if names.get(p) == "pcrc view"]
        view = sum(mine) if mine else float("nan")  # not found is not zero
        suite = sum(c for p, c in cpu.items() if names.get(p) not in ("pcrc view", *_SIMS))
        return view, suite

    nan = float("nan")
    results, received, error = w.results, w.received, w.error
    _, alone = split(results["suite"]) if "suite" in results else (nan, nan)
    if error:
        note += f"; error: {error[0]!r}"
    rows = []
    for key, title, goal in (
        ("idle", "view bridge CPU, no client", "report"),
        ("layout", "view bridge CPU, layout subscriptions", f"<= {GOAL_CPU:g} % of one core"),
        ("all", "view bridge CPU, every channel", "report"),
    ):
        view_cpu, suite = split(results[key]) if key in results else (nan, nan)
        rows.append(
            Row(
                name=prefix + title,
                values={
                    "view_cpu_pct": view_cpu,
                    "suite_cpu_pct_alone": alone,
                    "suite_cpu_pct_beside_view": suite,
                    "client_msgs_per_s": received.get(key, nan),
                },
                unit="% of one core, msgs/s",
                goal=goal,
                met=(not error and bool(view_cpu <= GOAL_CPU)) if key == "layout" else None,
                command=command,
                note=note,
            )
        )
    return rows
