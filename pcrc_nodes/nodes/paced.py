"""Base of the nodes that play a time-stamped stream with its own ``/clock`` (the signal player
and the cell simulator): wait for subscribers, then publish each sample when due."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Unpack

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from pcrc_msgs_py.values import ns_to_stamp
from pcrc_nodes.core.stream.pacing import Pacer
from pcrc_nodes.nodes.common import NodeOptions, declare, steady_ns

__all__ = ["PacedPlayer"]

_NS = 1_000_000_000


class PacedPlayer(Node):
    """Subclasses declare their data, then call :meth:`start_playing` with the stamps and
    implement :meth:`emit` (publish sample ``i``) and :meth:`subscribers`."""

    def __init__(self, name: str, **kwargs: Unpack[NodeOptions]) -> None:
        super().__init__(name, **kwargs)
        self.rate = declare(
            self, "rate", 1.0, "playback speed (x real time)", low=0.01, high=1000.0
        )
        self.time_offset = declare(
            self,
            "time_offset",
            10.0,
            "s added to the data's time for stamps and /clock",
            low=0.0,
            high=1e9,
        )
        self.tail = declare(
            self, "tail", 1.0, "s of /clock after the last sample", low=0.0, high=60.0
        )
        self.min_subscribers = declare(
            self, "min_subscribers", 0, "subscriptions to wait for before playing", low=0, high=1000
        )
        self.start_delay = declare(
            self,
            "start_delay",
            1.0,
            "s (wall) to wait after the subscribers matched",
            low=0.0,
            high=60.0,
        )
        self.exit_when_done = declare(
            self, "exit_when_done", False, "shut the process down once everything is played"
        )
        self.clock_period = round(
            1e9
            / declare(
                self,
                "clock_rate",
                25.0,
                "Hz (wall) of /clock messages (every node wakes for each one)",
                low=1.0,
                high=1000.0,
            )
        )
        self._last_clock = 0
        self._clock_ns = 0  # the last /clock sent (sim ns)
        self.start_paused = declare(
            self, "start_paused", False, "wait for a call of the ~/start service before playing"
        )
        self._go = not self.start_paused
        self.create_service(Trigger, "~/start", self._on_start)
        self.clock_pub = self.create_publisher(
            ClockMsg, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        self.done = False
        self._timer: Timer | None = None
        self._pacer: Pacer | None = None
        self._matched: int | None = None
        self._t0: int | None = None

    def start_playing(self, stamps_ns: Sequence[int]) -> None:
        """Begin (after the subscriber wait) playing samples with these stamps."""
        self._pacer = Pacer(stamps_ns, self.rate, round(self.tail * _NS))
        self._timer = self.create_timer(
            0.002, self._step, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = not self._go
        response.message = "playing" if response.success else "already playing"
        self._go = True
        return response

    def end_at(self, stamp_ns: int) -> None:
        """Play nothing stamped after ``stamp_ns`` (then the tail): a run that ended early."""
        assert self._pacer is not None
        self._pacer.end_at(stamp_ns)

    def emit(self, i: int, stamp_ns: int) -> None:
        """Publish sample ``i``."""
        raise NotImplementedError

    def subscribers(self) -> int:
        """How many subscriptions the data topics have (for the start gate)."""
        raise NotImplementedError

    def finished(self) -> None:
        """Called once when everything has been played."""

    def _send_clock(self, ns: int) -> None:
        self._clock_ns = ns
        self.clock_pub.publish(ClockMsg(clock=ns_to_stamp(ns)))

    def _step(self) -> None:
        pacer = self._pacer
        assert pacer is not None
        now = steady_ns()
        if self._t0 is None:
            self._send_clock(pacer.stamps[0] - 1)  # sim time starts just before the first sample
            if self._matched is None:
                if not self._go or self.subscribers() < self.min_subscribers:
                    return
                self._matched = now
            if now - self._matched < round(self.start_delay * _NS):
                return
            self._t0 = now
        elapsed = now - self._t0
        due = pacer.due(elapsed)
        if due and pacer.stamps[due[-1]] - self._clock_ns > self.clock_period * self.rate:
            # a burst (this process was descheduled): /clock first, or the receivers would see
            # a whole burst of samples stamped ahead of their clock and reject them as future
            self._last_clock = now
            self._send_clock(pacer.sim_time(elapsed))
        for i in due:
            self.emit(i, pacer.stamps[i])
        if now - self._last_clock >= self.clock_period:
            self._last_clock = now
            self._send_clock(pacer.sim_time(elapsed))
        if pacer.finished(elapsed):
            # the end: the last /clock, then silence (an idle cell must not wake for a clock
            # that no longer moves), or exit when asked to
            self.done = True
            self._send_clock(pacer.sim_time(elapsed))
            if self._timer is not None:
                self._timer.cancel()
            self.finished()
            if self.exit_when_done:
                self.context.try_shutdown()
