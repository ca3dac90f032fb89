"""cell_simulator: plays a seeded simulated scenario as the real drivers would publish it,
with ``/clock``, paced at ``rate`` x real time (`pcrc sim CELL --scenario NAME`)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Unpack

import numpy as np

from pcrc_msgs_py import drivers
from pcrc_msgs_py.authority import load_key_from, sign_joy
from pcrc_msgs_py.contract import QosKind, qos_profile, topic
from pcrc_msgs_py.values import NamedValues, to_named_values
from pcrc_nodes.core.sim.common import Scenario
from pcrc_nodes.core.stream.pacing import merge_streams
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import NodeOptions, declare, run_node
from pcrc_nodes.nodes.paced import PacedPlayer

__all__ = [
    "CELLS",
    "ClosedLoop",
    "SimNode",
    "encoders",
    "main",
    "scenario_wire",
    "simulate",
    "streams",
]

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


def streams(
    cell: str, scenario: str, seed: int, mode: str = "open_loop"
) -> tuple[float, list[str]]:
    """(longest duration in s, contract topics published) of a simulator run."""
    if mode == "closed_loop":
        from pcrc_nodes.core.sim.closed_loop import ClosedLoopAnbot

        topics = [key for key, _ in _LOOP_STREAMS.values()] + ["commands/planner"]
        return ClosedLoopAnbot(scenario, seed).duration, topics
    from pcrc_nodes.core.stream.replay import STREAM_OF_TRACK

    scen = simulate(cell, scenario, seed)
    return scen.duration, [STREAM_OF_TRACK[t] for t in scen.tracks]


def encoders(scenario: Scenario) -> dict[str, tuple[str, type, Encoder]]:
    """track name -> (contract topic, message type, encoder(stamp_ns, sample fields))."""
    from geometry_msgs.msg import PoseStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState, Joy, Range

    from pcrc_nodes.core.observe.kinematics import JOINT_NAMES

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


def scenario_wire(
    scenario: Scenario,
    enc: dict[str, tuple[str, type, Encoder]],
    events: list[tuple[int, int, int]],
) -> list[bytes]:
    """The serialized message of every event ``(stamp, track number, sample)`` of a
    scenario, built by the track's encoder (``enc``, track name -> encoder) at that stamp."""
    from rclpy.serialization import serialize_message

    tracks = list(scenario.tracks.items())
    fields = [(name, list(track.values.items())) for name, track in tracks]
    out: list[bytes] = []
    for stamp, k, j in events:
        name, values = fields[k]
        sample = {f: v[j] for f, v in values}
        out.append(serialize_message(enc[name][2](stamp, sample)))
    return out


class SimNode(PacedPlayer):
    """Publishes every track of a scenario in stamp order with /clock; in ``closed_loop``
    mode (ANBOT only) the UR-10 moves by the commands a mux forwards (:class:`ClosedLoop`)."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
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
        sign = declare(
            self, "sign_switches", False, "sign the switches stream with the authority key"
        )
        key_file = declare(
            self,
            "authority_key_file",
            "",
            "HMAC key file (chmod 600) for sign_switches; empty: $PCRC_AUTHORITY_KEY_FILE",
        )
        mode = declare(
            self,
            "mode",
            "open_loop",
            "open_loop: play the scripted scenario; closed_loop (anbot): the robot moves only by"
            " the forwarded commands",
        )
        self.loop: ClosedLoop | None = None
        if mode == "closed_loop":
            if sign:
                raise ConfigError(
                    "cell_simulator: sign_switches is not supported in closed_loop mode"
                )
            if cell != "anbot":
                raise ConfigError(
                    f"cell_simulator: closed_loop mode needs cell anbot, got {cell!r}"
                )
            self.loop = ClosedLoop(self, name, seed)
            self.start_playing(self.loop.stamps)
            return
        if mode != "open_loop":
            raise ConfigError(
                f"cell_simulator: mode must be open_loop or closed_loop, got {mode!r}"
            )
        try:
            scen = simulate(cell, name, seed)
            self.enc = encoders(scen)
            key = load_key_from(key_file) if sign else None
        except ValueError as e:
            raise ConfigError(f"cell_simulator: {e}") from None
        if sign and key is None:
            raise ConfigError("cell_simulator: sign_switches needs authority_key_file (or the env)")
        if key is not None and "switches" in self.enc:
            tname, mtype, enc = self.enc["switches"]
            self.enc["switches"] = (tname, mtype, lambda s, v: sign_joy(enc(s, v), key))
        off = round(self.time_offset * _NS)
        tracks = list(scen.tracks.items())
        events = merge_streams(
            (np.round(track.times * _NS).astype(np.int64) + off).tolist() for _, track in tracks
        )
        self.scenario = scen
        self.pubs = {
            k: self.create_publisher(mtype, topic(tname).name, qos_profile(topic(tname).qos))
            for k, (tname, mtype, _) in self.enc.items()
        }
        # every message built and serialized now, once: playing is then a raw publish per
        # sample (the same bytes the encoders' messages serialize to)
        self.wire = scenario_wire(scen, self.enc, events)
        self.wire_pubs = [self.pubs[tracks[k][0]] for _, k, _ in events]
        self.track_pubs = [self.pubs[t] for t, _ in tracks]
        self.get_logger().info(
            f"{cell}/{name} seed {seed}: {scen.duration:.1f} s, {len(events)} messages"
        )
        self.start_playing([e[0] for e in events], [e[1] for e in events])

    def emit(self, i: int, stamp_ns: int) -> None:
        if self.loop is not None:
            self.loop.emit(i, stamp_ns)
            return
        self.wire_pubs[i].publish(self.wire[i])

    def subscribers(self) -> int:
        # every track's topic must be heard (e.g. by a recorder) before the scenario starts
        pubs = self.loop.pubs if self.loop is not None else self.pubs
        return min(int(p.get_subscription_count()) for p in pubs.values())

    def finished(self) -> None:
        self.get_logger().info("scenario finished")

    def unheard_streams(self) -> set[int]:
        # a track nobody subscribes (a C4 cell reads the pose and the switches, not the
        # joints or the wrench) needs no wake of its own: its samples go with the next one
        if self.loop is not None:
            return set()
        return {k for k, p in enumerate(self.track_pubs) if p.get_subscription_count() == 0}


#: the closed-loop event grid (s): every stream's period is a multiple
_GRID = 0.002
#: closed-loop stream -> (contract topic, period in grid steps of 2 ms)
_LOOP_STREAMS = {
    "joint_states": ("joint_states", 4),
    "commands": ("commands/operator", 4),
    "nozzle_pose": ("nozzle/pose", 10),
    "handlebar_wrench": ("handlebar/wrench", 5),
    "switches": ("switches", 25),
}


class ClosedLoop:
    """The closed-loop mode of the cell simulator: publishes the driver streams of the
    simulated UR-10 and both candidate commands (``commands/operator``, role HUMAN;
    ``commands/planner``, role ROBOT), and integrates only what arrives on ``command_topic``
    (the mux output). The pure model is :class:`pcrc_nodes.core.sim.closed_loop.ClosedLoopAnbot`.
    """

    def __init__(self, node: PacedPlayer, intent: str, seed: int) -> None:
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from sensor_msgs.msg import JointState, Joy
        from std_msgs.msg import Float64MultiArray

        from pcrc_nodes.core.sim.closed_loop import ClosedLoopAnbot, ClosedLoopConfig
        from pcrc_nodes.nodes.common import Health, subscribe

        self.node = node
        timeout = declare(
            node,
            "command_timeout",
            0.1,
            "s (sim time): a forwarded command older than this is not applied (robot holds still)",
            low=0.001,
            high=10.0,
        )
        cmd_topic = declare(
            node,
            "command_topic",
            "forward_velocity_controller/commands",
            "the mux output the robot obeys (6 joint velocities, Float64MultiArray)",
        )
        limit = declare(
            node,
            "duration",
            0.0,
            "s of the run to play (0: until the operator is done); a shorter run ends there",
            low=0.0,
            high=1e6,
        )
        try:
            self.sim = ClosedLoopAnbot(intent, seed, ClosedLoopConfig(command_timeout=timeout))
        except ValueError as e:
            raise ConfigError(f"cell_simulator: {e}") from None
        self.limit = limit if limit > 0 else self.sim.duration
        self.health = Health(node)
        self.off = round(node.time_offset * _NS)
        step_ns = round(_GRID * _NS)
        n = int(min(self.sim.duration, self.limit) / _GRID)
        events: list[tuple[int, int, str]] = []
        for order, (kind, (_, every)) in enumerate(_LOOP_STREAMS.items()):
            events += [(k * step_ns + self.off, order, kind) for k in range(0, n + 1, every)]
        events.sort()
        self.events = events
        self.stamps = [e[0] for e in events]
        self.types = {
            "joint_states": JointState,
            "commands": Float64MultiArray,
            "nozzle_pose": PoseStamped,
            "handlebar_wrench": WrenchStamped,
            "switches": Joy,
        }
        self.pubs = {
            kind: self._publisher(self.types[kind], key) for kind, (key, _) in _LOOP_STREAMS.items()
        }
        self.planner_pub = self._publisher(Float64MultiArray, "commands/planner")
        self.multi = Float64MultiArray
        # best effort: matches a mux publishing reliable or best effort, and a robot wants the
        # newest command, never a queue of old ones
        cmd_qos = qos_profile(QosKind.SENSOR)
        self.sub_cmd = subscribe(
            node,
            "forward_velocity_controller/commands",
            self._on_command,
            self.health,
            arrival=True,
            what="command",
            name=cmd_topic,
            qos=cmd_qos,
        )
        self.ended = False
        #: the model is advanced by the player thread and commanded by the executor's
        self.lock = threading.Lock()
        node.get_logger().info(
            f"anbot closed loop, operator intent {intent}, seed {seed}: at most"
            f" {self.sim.duration:.1f} s; obeying {node.resolve_topic_name(cmd_topic)}"
        )

    def _publisher(self, mtype: type, key: str) -> Any:
        t = topic(key)
        return self.node.create_publisher(mtype, t.name, qos_profile(t.qos))

    def _on_command(self, _arrival: int, msg: Any, _now: int) -> None:
        try:
            with self.lock:  # the player thread advances the same model (emit)
                self.sim.forwarded(self.sim.t, msg.data)
        except ValueError as e:
            self.health.reject("command", "bad_command", str(e))
            return
        self.health.accept("command")

    def emit(self, i: int, stamp_ns: int) -> None:
        with self.lock:
            msg = self._message(i, stamp_ns)
        self.pubs[self.events[i][2]].publish(msg)
        sim = self.sim
        if sim.finished and not self.ended:
            self.ended = True
            self.health.state["finished_at"] = f"{sim.t:.3f}"
            self.node.end_at(stamp_ns)

    def _message(self, i: int, stamp_ns: int) -> Any:
        """Advance the model to event ``i`` and build its message (and the planner's)."""
        from pcrc_nodes.core.observe.kinematics import JOINT_NAMES, quat_xyzw_from_matrix

        sim = self.sim
        sim.advance((stamp_ns - self.off) / _NS)
        kind = self.events[i][2]
        if kind == "joint_states":
            msg = drivers.joint_state_msg(stamp_ns, JOINT_NAMES, sim.q, sim.qdot)
        elif kind == "commands":
            self.planner_pub.publish(self.multi(data=[float(x) for x in sim.robot_command()]))
            msg = self.multi(data=[float(x) for x in sim.human_command()])
        elif kind == "nozzle_pose":
            pose = sim.pose
            msg = drivers.pose_msg(
                stamp_ns, "wall", pose[:3, 3], quat_xyzw_from_matrix(pose[:3, :3])
            )
        elif kind == "handlebar_wrench":
            force, torque = sim.handlebar_wrench()
            msg = drivers.wrench_msg(stamp_ns, "nozzle", force, torque)
        else:
            msg = drivers.joy_msg(stamp_ns, drivers.switch_buttons(list(sim.switches())))
        return msg


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-sim``."""
    return run_node(SimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
