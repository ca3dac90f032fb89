"""Base of the nodes that play a time-stamped stream with its own ``/clock`` (the signal player
and the cell simulator): wait for subscribers, then publish each sample when due, waking only
when a sample or a ``/clock`` is due (the rules: :class:`pcrc_nodes.core.stream.pacing.PlayLoop`).

The playing runs in a thread of its own that sleeps until the next wake, not in an executor
timer: an events-executor timer re-armed for each wake costs a hand-over between its timer
thread and the executor thread per wake, about three times the CPU of a thread's own sleep
(1.4 against 0.5 % of a core at 60 Hz). The executor still serves the node's services and
parameters; what a subclass shares between its callbacks and :meth:`PacedPlayer.emit` it
guards itself (:class:`pcrc_nodes.nodes.sim_node.ClosedLoop`)."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Unpack

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from pcrc_msgs_py.values import ns_to_stamp
from pcrc_nodes.core.stream.pacing import Pacer, PlayLoop
from pcrc_nodes.nodes.common import NodeOptions, declare, steady_ns

__all__ = ["PacedPlayer"]

_NS = 1_000_000_000
#: s to wait for the player thread when the node is destroyed
_JOIN_S = 5.0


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
        self.start_paused = declare(
            self, "start_paused", False, "wait for a call of the ~/start service before playing"
        )
        self._go = not self.start_paused
        self.create_service(Trigger, "~/start", self._on_start)
        self.clock_pub = self.create_publisher(
            ClockMsg, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        )
        self.done = False
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._pacer: Pacer | None = None
        self._loop: PlayLoop | None = None
        self._matched: int | None = None
        self._t0: int | None = None

    def start_playing(self, stamps_ns: Sequence[int], streams: Sequence[int] | None = None) -> None:
        """Begin (after the subscriber wait) playing samples with these stamps (of these
        streams: see :meth:`unheard_streams`)."""
        self._pacer = Pacer(stamps_ns, self.rate, round(self.tail * _NS))
        self._loop = PlayLoop(self._pacer, self.clock_period, streams=streams)
        self._thread = threading.Thread(
            target=self._play, name=f"{self.get_name()} player", daemon=True
        )
        self._thread.start()

    def stop_playing(self) -> None:
        """Stop the player thread (at once, wherever it is) and wait for it."""
        self._stop.set()
        th = self._thread
        if th is not None and th is not threading.current_thread():
            th.join(_JOIN_S)

    def destroy_node(self) -> None:
        """Stop playing, then destroy the node (no publish on a destroyed publisher)."""
        self.stop_playing()
        super().destroy_node()  # type: ignore[no-untyped-call]  # rclpy ships no hints here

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

    def unheard_streams(self) -> set[int]:
        """Streams (numbers given to :meth:`start_playing`) that nobody subscribes now: the
        player need not wake for their samples (see :class:`PlayLoop`)."""
        return set()

    def send_clock(self, sim_ns: int) -> None:
        """Publish ``/clock`` (the :class:`PlayLoop` output)."""
        self.clock_pub.publish(ClockMsg(clock=ns_to_stamp(sim_ns)))

    def _play(self) -> None:
        """The player thread: step, sleep until the next wake, until done or stopped."""
        try:
            while not self._stop.is_set():
                ns = self._step()
                if ns is None:
                    return
                if ns > 0:
                    self._stop.wait(ns / _NS)
        except Exception as e:  # the thread's last word: one line, never a traceback
            if self._stop.is_set() or not self.context.ok():
                return  # shutting down while a publish was under way: a clean stop
            self.get_logger().error(f"player stopped: {type(e).__name__}: {e}")
            self.context.try_shutdown()

    def _step(self) -> int | None:
        """One wake: send what is due; ns until the next wake, None once finished."""
        loop = self._loop
        assert loop is not None
        now = steady_ns()
        if self._t0 is None:
            # waiting: sim time stands just before the first sample, repeated each clock
            # period for nodes that join late
            self.send_clock(loop.waiting_clock())
            if self._matched is None:
                if not self._go or self.subscribers() < self.min_subscribers:
                    return self.clock_period
                self._matched = now
            left = self._matched + round(self.start_delay * _NS) - now
            if left > 0:
                return min(left, self.clock_period)
            self._t0 = now
        if loop.step(now - self._t0, self):
            # the end: the last /clock was sent, then silence (an idle cell must not wake
            # for a clock that no longer moves), or exit when asked to
            self.done = True
            self.finished()
            if self.exit_when_done:
                self.context.try_shutdown()
            return None
        loop.unheard = self.unheard_streams()
        return self._t0 + loop.next_wake() - steady_ns()
