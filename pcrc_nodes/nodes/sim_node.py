"""cell_simulator: plays a seeded simulated scenario as the real drivers would publish it,
with ``/clock``, paced at ``rate`` x real time (`pcrc sim CELL --scenario NAME`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from pcrc_msgs_py import drivers
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.values import NamedValues, to_named_values
from pcrc_nodes.core.sim.common import Scenario
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import declare, run_node
from pcrc_nodes.nodes.paced import PacedPlayer

__all__ = ["CELLS", "SimNode", "encoders", "main", "simulate"]

_NS = 1_000_000_000

#: cell name -> module with simulate(name, seed)
CELLS = {
    "anbot": "pcrc_nodes.core.sim.anbot",
    "hoist": "pcrc_nodes.core.sim.hoist",
    "maze": "pcrc_nodes.core.sim.maze",
}

Encoder = Callable[[int, dict[str, Any]], Any]


def simulate(cell: str, scenario: str, seed: int) -> Scenario:
    """Run the pure simulator of ``cell``."""
    import importlib

    if cell not in CELLS:
        raise ValueError(f"unknown cell {cell!r}; expected one of {sorted(CELLS)}")
    mod = importlib.import_module(CELLS[cell])
    result: Scenario = mod.simulate(scenario, seed)
    return result


def encoders(scenario: Scenario) -> dict[str, tuple[str, type, Encoder]]:
    """track name -> (contract topic, message type, encoder(stamp_ns, sample fields))."""
    from geometry_msgs.msg import PoseStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState, Joy, Range

    from pcrc_nodes.core.kinematics import JOINT_NAMES

    def signals(stamp: int, v: dict[str, Any]) -> Any:
        names = tuple(sorted(v))
        return to_named_values(NamedValues(stamp, names, tuple(float(v[n]) for n in names)))

    table: dict[str, tuple[str, type, Encoder]] = {
        "joint_states": (
            "joint_states",
            JointState,
            lambda s, v: drivers.joint_state_msg(s, JOINT_NAMES, v["position"], v["velocity"]),
        ),
        "nozzle_pose": (
            "nozzle/pose",
            PoseStamped,
            lambda s, v: drivers.pose_msg(s, "wall", v["position"], v["orientation"]),
        ),
        "handlebar_wrench": (
            "handlebar/wrench",
            WrenchStamped,
            lambda s, v: drivers.wrench_msg(s, "nozzle", v["force"], v["torque"]),
        ),
        "switches": (
            "switches",
            Joy,
            lambda s, v: drivers.joy_msg(s, drivers.switch_buttons([int(v["bm"]), int(v["bb"])])),
        ),
        "odom": (
            "hoist/odom",
            Odometry,
            lambda s, v: drivers.odometry_msg(s, v["x"], v["y"], v["yaw"], v["vx"], v["vy"]),
        ),
        "range_left": (
            "hoist/range_left",
            Range,
            lambda s, v: drivers.range_msg(s, "leg_left", v["range"]),
        ),
        "range_right": (
            "hoist/range_right",
            Range,
            lambda s, v: drivers.range_msg(s, "leg_right", v["range"]),
        ),
        "impact": ("hoist/impact", Joy, lambda s, v: drivers.joy_msg(s, [int(v["impact"])])),
        "handle_wrench": (
            "hoist/handle_wrench",
            WrenchStamped,
            lambda s, v: drivers.wrench_msg(s, "handle", v["force"]),
        ),
        "signals": ("pcrc/signals", JointState, signals),
    }
    missing = sorted(set(scenario.tracks) - set(table))
    if missing:
        raise ValueError(f"no encoder for tracks {missing} of {scenario.cell}/{scenario.name}")
    return {k: table[k] for k in scenario.tracks}


class SimNode(PacedPlayer):
    """Publishes every track of a scenario in stamp order with /clock."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("cell_simulator", **kwargs)
        cell = declare(self, "cell", "anbot", f"simulated cell: {', '.join(sorted(CELLS))}")
        name = declare(self, "scenario", "exp2", "scenario of that cell")
        seed = declare(
            self,
            "seed",
            0,
            "random seed (scenarios are deterministic in it)",
            low=0,
            high=2**31 - 1,
        )
        try:
            scen = simulate(cell, name, seed)
            self.enc = encoders(scen)
        except ValueError as e:
            raise ConfigError(f"cell_simulator: {e}") from None
        off = round(self.time_offset * _NS)
        events: list[tuple[int, int, str, int]] = []
        for order, (track_name, track) in enumerate(scen.tracks.items()):
            stamps = np.round(track.times * _NS).astype(np.int64) + off
            events += [(int(s), order, track_name, i) for i, s in enumerate(stamps)]
        events.sort()
        self.events = events
        self.scenario = scen
        self.pubs = {
            k: self.create_publisher(mtype, topic(tname).name, qos_profile(topic(tname).qos))
            for k, (tname, mtype, _) in self.enc.items()
        }
        self.get_logger().info(
            f"{cell}/{name} seed {seed}: {scen.duration:.1f} s, {len(events)} messages"
        )
        self.start_playing([e[0] for e in events])

    def emit(self, i: int, stamp_ns: int) -> None:
        _, _, track_name, j = self.events[i]
        track = self.scenario.tracks[track_name]
        sample = {k: v[j] for k, v in track.values.items()}
        self.pubs[track_name].publish(self.enc[track_name][2](stamp_ns, sample))

    def subscribers(self) -> int:
        # every track's topic must be heard (e.g. by a recorder) before the scenario starts
        return min(int(p.get_subscription_count()) for p in self.pubs.values())

    def finished(self) -> None:
        self.get_logger().info("scenario finished")


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-sim``."""
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
