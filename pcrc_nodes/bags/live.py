"""A live session: a cell's node suite as processes, driven by its simulator, recorded to a
bag. The main job (`pcrc demo`) and the shipped recordings (`pcrc scenarios record`) use it."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from pcrc_nodes.launch.cell import NodeSpec, ParamValue, load_cell, node_command
from pcrc_nodes.launch.errors import CellTimeoutError
from pcrc_nodes.launch.ready import ChainReadiness
from pcrc_nodes.launch.status import CellStatus, StatusListener
from pcrc_nodes.launch.supervisor import Supervisor
from pcrc_nodes.tools.domains import claim_domain

if TYPE_CHECKING:
    from pcrc_nodes.tools.bag_record import BagRecorder

__all__ = ["SCENARIO_CELLS", "SCENARIO_MODES", "LiveResult", "run_live", "scenario_table"]

#: scenario key -> (pcrc cell, simulator cell, scenario)
SCENARIO_CELLS: dict[str, tuple[str, str, str]] = {
    "anbot_exp1": ("anbot_role_change", "anbot", "exp1"),
    "anbot_exp2": ("anbot_role_change", "anbot", "exp2"),
    "anbot_normal": ("anbot_grit_blasting", "anbot", "normal"),
    "anbot_singularity": ("anbot_grit_blasting", "anbot", "singularity"),
    "hoist_normal": ("smart_hoist", "hoist", "normal"),
    "hoist_hurried": ("smart_hoist", "hoist", "hurried"),
    "hoist_collision": ("smart_hoist", "hoist", "collision"),
    "maze_expert": ("teleop_maze", "maze", "expert"),
    "maze_novice": ("teleop_maze", "maze", "novice"),
    "anbot_closed_loop": ("anbot_closed_loop", "anbot", "exp2"),
}

#: scenario key -> simulator mode (default open_loop: the scripted scenario)
SCENARIO_MODES: dict[str, str] = {"anbot_closed_loop": "closed_loop"}


def scenario_table() -> dict[str, str]:
    """The role-change scenarios (`pcrc_nodes.cell_kinds.ROLE_CHANGE`): key -> cell and simulator."""
    out = {}
    for key, (cell, sim, name) in SCENARIO_CELLS.items():
        mode = f" ({SCENARIO_MODES[key]})" if key in SCENARIO_MODES else ""
        out[key] = f"cell {cell:22s} simulator {sim}/{name}{mode}"
    return out


@dataclass
class LiveResult:
    """What a live session produced."""

    bag: Path | None
    status: CellStatus
    changes: list[tuple[float, str, str]] = field(default_factory=list)
    wall_seconds: float = 0.0
    messages: int = 0
    logs: Path | None = None


#: the domain claim of this process (held until it exits)
_CLAIM: list[ExitStack] = []


def isolate_domain() -> str:
    """Use a DDS domain of our own (unless ROS_DOMAIN_ID is set) and localhost discovery; the
    domain is claimed with the lock files tests and benchmarks use, so runs never cross."""
    if "ROS_DOMAIN_ID" not in os.environ:
        stack = ExitStack()
        os.environ["ROS_DOMAIN_ID"] = str(stack.enter_context(claim_domain()))
        _CLAIM.append(stack)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return os.environ["ROS_DOMAIN_ID"]


def _start_when_recorded(
    listener: StatusListener,
    recorder: BagRecorder,
    namespace: str,
    published: list[str],
    logs: Path,
) -> None:
    from std_srvs.srv import Trigger

    from pcrc_msgs_py.contract import topic

    ns = namespace.rstrip("/")
    wanted = {f"{ns}/{topic(t).name}" for t in published}
    client = listener.node.create_client(Trigger, f"{ns}/simulator/start")
    deadline = time.monotonic() + 60.0
    while not (wanted <= set(recorder.recording) and client.service_is_ready()):
        if time.monotonic() > deadline:
            raise CellTimeoutError(f"recorder/simulator not ready within 60 s; logs in {logs}")
        listener.spin_once(0.05)
    future = client.call_async(Trigger.Request())
    while not future.done():
        if time.monotonic() > deadline:
            raise CellTimeoutError("simulator did not answer ~/start")
        listener.spin_once(0.05)


def run_live(
    key: str,
    *,
    bag: Path | None,
    logs: Path,
    rate: float = 2.0,
    seed: int = 0,
    storage: str = "mcap",
    on_change: Callable[[float, str, str], None] | None = None,
    on_tick: Callable[[CellStatus, float], None] | None = None,
    timeout: float = 600.0,
    sim_parameters: dict[str, ParamValue] | None = None,
    compose: bool | None = None,
) -> LiveResult:
    """Run scenario ``key`` (see SCENARIO_CELLS) live; record to ``bag`` if given;
    ``sim_parameters`` are added to the simulator's (e.g. ``duration`` of a closed loop);
    ``compose`` as for :class:`Supervisor` (None: as the cell file says)."""
    from pcrc_nodes.nodes.sim_node import streams

    cell_name, sim_cell, scenario = SCENARIO_CELLS[key]
    mode = SCENARIO_MODES.get(key, "open_loop")
    isolate_domain()
    cell, path = load_cell(cell_name)
    duration, published = streams(sim_cell, scenario, seed, mode)
    sim = NodeSpec(
        name="simulator",
        executable="pcrc-sim",
        case_study=False,
        parameters={
            "cell": sim_cell,
            "scenario": scenario,
            "mode": mode,
            "seed": seed,
            "rate": rate,
            "min_subscribers": 0,
            "start_paused": bag is not None,
            "start_delay": 1.0,
            "exit_when_done": True,
            "tail": 1.5,
            "use_sim_time": False,
            **(sim_parameters or {}),
        },
    )
    result = LiveResult(bag=bag, status=CellStatus(), logs=logs)

    def changed(t: float, authority: str, reason: str) -> None:
        result.changes.append((t, authority, reason))
        if on_change is not None:
            on_change(t, authority, reason)

    sup = Supervisor(cell, path.parent, logs, compose=compose)
    feeder = Supervisor(
        cell.model_copy(update={"nodes": []}),
        path.parent,
        logs,
        extra=[("simulator", node_command(cell, sim, path.parent))],
    )
    listener = StatusListener(cell.namespace, on_change=changed)
    ready = ChainReadiness.for_cell(listener.node, cell)
    recorder = None
    t_wall = time.monotonic()
    sup.start()
    try:
        if bag is not None:
            from pcrc_nodes.tools.bag_record import BagRecorder

            recorder = BagRecorder(
                bag,
                all_topics=True,
                exclude=r"^/clock$|/rosout$|/parameter_events$",
                storage=storage,
                use_sim_time=True,
            ).start()
        deadline = time.monotonic() + 60.0
        names = {n.name for n in cell.nodes}
        while not (ready.ready() and names <= set(listener.node.get_node_names())):
            if time.monotonic() > deadline:
                raise CellTimeoutError(
                    f"cell {cell.cell} did not come up within 60 s ({'; '.join(ready.pending())});"
                    f" logs in {logs}"
                )
            sup.poll()
            listener.spin_once(0.1)
        feeder.start()
        if recorder is not None:  # start the scenario once the recorder hears every stream
            _start_when_recorded(listener, recorder, cell.namespace, published, logs)
        t_start = None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            sup.poll()
            listener.spin_once(0.05)
            st = listener.status
            if t_start is None and st.t == st.t:  # first control value: sim time origin
                t_start = st.t
            if on_tick is not None and t_start is not None:
                on_tick(st, min(1.0, (st.t - t_start) / duration))
            if feeder.running() == 0:
                break
        else:
            raise CellTimeoutError(f"scenario {key} did not finish within {timeout} s")
        # let the last ticks through the chain
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            listener.spin_once(0.05)
    finally:
        feeder.stop()
        if recorder is not None:
            result.messages = recorder.stop().messages
        sup.stop()
        result.status = listener.status
        listener.close()
    result.wall_seconds = time.monotonic() - t_wall
    return result
