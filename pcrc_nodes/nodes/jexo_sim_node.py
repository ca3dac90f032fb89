"""jexo_simulator (``pcrc sim jexo --scenario NAME``): the closed-loop Jexo exoskeleton as its
driver would appear, an extension beyond the thesis.

Steps :class:`pcrc_nodes.core.jexo.plant.JexoSim` every 10 ms of model time, paced at ``rate`` x
real time, and publishes ``/clock``, ``joint_states`` (the Jexo joints), ``handlebar/wrench``
(F_H), ``grip/tare_sum`` (the bare bar's tare, latched), ``jexo/laser/pose`` (the laser point on the wall), ``jexo/guidance/applied`` (the F_R it
applied) and ``jexo/grip/raw`` (raw TMMAS frames at 50 Hz, as a hardware driver delivers them). At most one step per
timer call: when the process is starved, model time slips behind the wall (``slip_steps`` on
``/diagnostics``) rather than jumping several steps on one command.
It subscribes ``guidance_topic`` (the mux's output, Float64MultiArray [Fx, Fy, Fz] N): a
command is applied until ``command_timeout`` (steady clock) passes without a newer one; an
all-zero command (the mux's stop), no command, or a stale one is transparent admittance, which
also cuts an injected disturbance.
"""

from __future__ import annotations

import math
from typing import Any, Unpack

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64MultiArray

from pcrc_msgs_py import drivers
from pcrc_msgs_py.contract import QosKind, qos_profile
from pcrc_msgs_py.grip import Reaction, Tare, frame_to_image, reaction_to_msg, tare_to_msg
from pcrc_msgs_py.values import ns_to_stamp
from pcrc_nodes.core.jexo.plant import SCENARIOS, TARE_FRAMES, JexoSim
from pcrc_nodes.core.jexo.pointing import JOINT_NAMES
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes.common import Health, NodeOptions, declare, run_node, steady_ns, subscribe

__all__ = ["JexoSimNode", "main", "parse_fault_plan"]

_NS = 1_000_000_000
_FAULTS = ("none", "dead", "saturated", "stop")
#: the largest guidance force component (N) the simulated actuators take. pcrc's guidance is
#: tens of newtons (5 N along the path, 120 N/m back onto it); a command past this is refused
#: and counted (``guidance.out_of_range``): applied, 1e300 N overflowed the admittance state to
#: inf for the rest of the session
MAX_COMMAND_N = 1000.0


class JexoSimNode(Node):
    """The Jexo exoskeleton's driver topics, closed over the forwarded guidance command."""

    def __init__(self, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__("jexo_simulator", **kwargs)
        scenario = declare(self, "scenario", "mixed", f"one of {', '.join(sorted(SCENARIOS))}")
        seed = declare(self, "seed", 0, "random seed", low=0, high=2**31 - 1)
        duration = declare(self, "duration", 60.0, "session length (s)", low=6.5, high=3600.0)
        self.rate = declare(self, "rate", 1.0, "x real time", low=0.01, high=100.0)
        self.guidance_topic = declare(
            self, "guidance_topic", "jexo/guidance", "the mux's forwarded guidance command"
        )
        self.command_timeout = declare(
            self,
            "command_timeout",
            0.1,
            "s (steady clock) a command is applied without a newer one",
            low=0.001,
            high=10.0,
        )
        self.min_subscribers = declare(
            self,
            "min_subscribers",
            0,
            "start once handlebar/wrench has this many matched readers",
            low=0,
            high=1000,
        )
        self.wait_guidance = declare(
            self,
            "wait_for_guidance",
            False,
            "start only once a publisher (the mux) is matched on guidance_topic",
        )
        self.start_paused = declare(
            self, "start_paused", False, "wait for a call of the ~/start service before stepping"
        )
        self._go = not self.start_paused
        self.grip_fault = declare(
            self,
            "grip_fault",
            "none",
            "inject a grip-driver fault: none, dead (all-zero frames), saturated, stop",
        )
        self.grip_fault_at = declare(
            self, "grip_fault_at", 0.0, "model time (s) the fault starts", low=0.0, high=3600.0
        )
        plan = declare(
            self,
            "grip_fault_plan",
            "",
            "faults in turn, 'KIND@START:SECONDS,...' (e.g. dead@6:2,stop@12:2); overrides"
            " grip_fault",
        )
        if self.grip_fault not in _FAULTS:
            raise ConfigError(
                f"parameter grip_fault: {self.grip_fault!r}, expected one of {_FAULTS}"
            )
        #: (kind, start s, end s) of each injected grip-driver fault
        self.faults: list[tuple[str, float, float]] = (
            parse_fault_plan(plan)
            if plan
            else ([] if self.grip_fault == "none" else [(self.grip_fault, self.grip_fault_at, 1e9)])
        )
        if scenario not in SCENARIOS:
            raise ConfigError(
                f"parameter scenario: {scenario!r}, expected one of {sorted(SCENARIOS)}"
            )
        self.sim = JexoSim(scenario, seed, duration)
        self.health = Health(self)
        h = self.health
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from sensor_msgs.msg import Image, JointState

        self.pub_clock = self.create_publisher(ClockMsg, "/clock", qos_profile(QosKind.STREAM))
        self.pub_joints = h.publisher(JointState, "joint_states")
        self.pub_wrench = h.publisher(WrenchStamped, "handlebar/wrench")
        self.pub_pose = h.publisher(PoseStamped, "jexo/laser/pose")
        self.pub_applied = h.publisher(WrenchStamped, "jexo/guidance/applied")
        self.pub_frame = h.publisher(Image, "jexo/grip/raw")
        self.pub_tare = h.publisher(JointState, "grip/tare_sum")
        # Simulation only: each injected event once it is injected (the truth for scoring).
        self.pub_truth = h.publisher(JointState, "jexo/sim/injected")
        self._told = 0
        # Taken on the bare bar before the session; stamped at the first step (stamps > 0).
        tare_stamp = round(self.sim.params.dt * _NS)
        self.pub_tare.publish(tare_to_msg(Tare(tare_stamp, self.sim.tare, TARE_FRAMES, "auto")))
        self.sub_cmd = subscribe(
            self,
            "jexo/guidance",
            self._on_command,
            h,
            arrival=True,
            what="guidance",
            name=self.guidance_topic,
            qos=qos_profile(QosKind.SENSOR),  # best effort: matches the mux's reliable writer
        )
        from std_srvs.srv import Trigger

        self.create_service(Trigger, "~/start", self._on_start)
        self._cmd: np.ndarray | None = None
        self._cmd_rx = 0
        self._started = False
        self._t0 = 0
        self._timer: Timer | None = self.create_timer(
            self.sim.params.dt / self.rate / 2,
            self._tick,
            clock=Clock(clock_type=ClockType.STEADY_TIME),
        )
        self.get_logger().info(
            f"jexo/{scenario} seed {seed}: {duration:.1f} s, {len(self.sim.events)} events"
        )

    def _on_start(self, _req: Any, response: Any) -> Any:
        self._go = True
        response.success = True
        response.message = "started"
        return response

    def _on_command(self, _arrival: int, msg: Float64MultiArray, now: int) -> None:
        v = list(msg.data)
        if len(v) != 3 or not all(math.isfinite(x) for x in v):
            self.health.reject("guidance", "bad_command", f"{len(v)} values")
            return
        if any(abs(x) > MAX_COMMAND_N for x in v):
            self.health.reject(
                "guidance", "out_of_range", f"|F_R| component over {MAX_COMMAND_N:g} N"
            )
            return
        self.health.accept("guidance")
        self._cmd = None if all(x == 0.0 for x in v) else np.array(v, dtype=float)
        self._cmd_rx = now

    def _tick(self) -> None:
        now = steady_ns()
        if not self._started:
            if not self._go:
                return
            if self.pub_wrench.get_subscription_count() < self.min_subscribers:
                return
            if self.wait_guidance and self.sub_cmd.get_publisher_count() < 1:
                return
            self._started = True
            self._t0 = now
        if self.sim.done:
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
                self.get_logger().info("session finished")
            return
        # One step per timer call at most: a starved process slows model time down (the slip
        # is reported) instead of stepping a burst on one stale command.
        dt = self.sim.params.dt
        due = round((now - self._t0) * self.rate / (dt * _NS))
        if self.sim.i < due:
            self._step(now)
            self.health.state["slip_steps"] = str(due - self.sim.i)

    def _step(self, now: int) -> None:
        fresh = self._cmd is not None and now - self._cmd_rx <= self.command_timeout * _NS
        st = self.sim.step(self._cmd if fresh else None)
        stamp = round(st.t * _NS)
        c = ClockMsg()
        c.clock = ns_to_stamp(stamp)
        self.pub_clock.publish(c)
        for k in self.sim.grip_due(st.t):
            tk = float(self.sim.t_grip[k])
            frame = self.sim.frames[k]
            fault = next((f for f, a, b in self.faults if a <= tk < b), "none")
            if fault != "none":
                if fault == "stop":
                    continue
                frame = np.zeros_like(frame) if fault == "dead" else frame.copy()
                if fault == "saturated":
                    frame.reshape(-1)[:60] = 127  # 60 cells at full scale, the rest live
            self.pub_frame.publish(frame_to_image(round(tk * _NS), frame))
        self.pub_joints.publish(
            drivers.joint_state_msg(stamp, JOINT_NAMES, st.joints, st.joint_velocity)
        )
        self.pub_pose.publish(
            drivers.pose_msg(stamp, "wall", (st.point[0], st.point[1], 0.0), (0.0, 0.0, 0.0, 1.0))
        )
        self.pub_wrench.publish(drivers.wrench_msg(stamp, "handlebar", st.f_h))
        self.pub_applied.publish(drivers.wrench_msg(stamp, "wall", st.f_r))
        self._tell_truth(st.t)

    def _tell_truth(self, t: float) -> None:
        """Publish the injected events whose start has passed (disturbances are filled in as
        they start, so the list grows in time order)."""
        done = [e for e in self.sim.events if e.t <= t]
        for e in done[self._told :]:
            self.pub_truth.publish(
                reaction_to_msg(
                    Reaction(round(e.t * _NS), e.kind.value, e.lead_s, e.increase_pct, 0.0, 0.0)
                )
            )
        self._told = len(done)


def parse_fault_plan(plan: str) -> list[tuple[str, float, float]]:
    """``'dead@6:2,stop@12:2'`` -> [("dead", 6, 8), ("stop", 12, 14)]; ConfigError names the
    bad item."""
    out = []
    for item in plan.split(","):
        kind, _, rest = item.strip().partition("@")
        start, _, length = rest.partition(":")
        try:
            a, n = float(start), float(length)
        except ValueError:
            raise ConfigError(
                f"parameter grip_fault_plan: {item!r}, expected KIND@START:SECONDS"
            ) from None
        if kind not in _FAULTS[1:] or not (a >= 0 and n > 0):
            raise ConfigError(
                f"parameter grip_fault_plan: {item!r}, expected a kind of {_FAULTS[1:]},"
                " START >= 0 and SECONDS > 0"
            )
        out.append((kind, a, a + n))
    return out


def main(args: list[str] | None = None) -> int:
    """Console script ``pcrc-jexo-sim``."""
    return run_node(JexoSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
