"""``bag play``: republish a bag's serialized messages with their original timing scaled by a
rate, optionally driving ``/clock``; pausable and steppable through std_srvs/Trigger services
(``~/pause``, ``~/resume``, ``~/toggle_paused``, ``~/step``) or the `BagPlayer` methods."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from pathlib import Path
from types import TracebackType
from typing import Any, Self

from rclpy.context import Context
from rclpy.publisher import Publisher
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Connection
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from pcrc_nodes.tools.bag_info import open_bag
from pcrc_nodes.tools.errors import BagError
from pcrc_nodes.tools.graph import RosSession, ros_session
from pcrc_nodes.tools.types import get_message, qos_from_bag

__all__ = ["DEFAULT_CLOCK_HZ", "BagPlayer"]

#: ``ros2 bag play --clock`` publishes at 40 Hz unless told otherwise.
DEFAULT_CLOCK_HZ = 40.0
#: reliable keep-last 10 reaches both the best-effort /clock readers of use_sim_time nodes and
#: reliable ones (a test or a recorder that wants every tick).
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE
)


class BagPlayer:
    """Play the bag at ``bag`` onto the graph.

    Messages are published as recorded bytes (no decoding) on publishers created with each
    topic's recorded QoS (reliable keep-last 10 when the bag has none). Bag time advances at
    ``rate`` times wall time; with ``clock_hz`` the current bag time is published on ``/clock``
    at that wall rate (and at the first and last message), so use_sim_time nodes follow.
    `start` runs the node and the playback in background threads.
    """

    def __init__(
        self,
        bag: Path | str,
        *,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        clock_hz: float | None = None,
        start_paused: bool = False,
        loop: bool = False,
        context: Context | None = None,
        node_name: str = "pcrc_bag_player",
        on_event: Callable[[str], None] | None = None,
    ) -> None:
        if not (math.isfinite(rate) and rate > 0):
            raise BagError(f"--rate must be a positive finite number, got {rate}")
        if clock_hz is not None and not (math.isfinite(clock_hz) and clock_hz > 0):
            raise BagError(f"--clock must be a positive finite rate in Hz, got {clock_hz}")
        self.bag = Path(bag)
        self.rate = rate
        self.topics = None if topics is None else tuple(topics)
        self.clock_hz = clock_hz
        self.loop = loop
        self._context = context
        self._node_name = node_name
        self._on_event = on_event or (lambda _text: None)
        #: set when the last message has been published (or playback was stopped)
        self.finished = threading.Event()
        #: what stopped playback early (the CLI exits non-zero with it), or None
        self.error: str | None = None
        self.published: dict[str, int] = {}
        self._cond = threading.Condition()
        self._paused = start_paused
        self._steps = 0
        self._stepped = 0
        self._halt = False
        self._bag_now = 0
        self._wall_anchor = 0
        self._last_clock_wall = 0
        self._last_clock_stamp = 0  # bag time of the last /clock published
        self._reader: Any = None  # the bag's rosbags Reader, open while playing
        self._stack: ExitStack | None = None
        self._session: RosSession | None = None
        self._publishers: dict[str, Publisher] = {}
        self._clock_pub: Publisher | None = None
        self._threads: list[threading.Thread] = []
        self._connections: list[Connection] = []

    # ---- life cycle ----
    def start(self) -> Self:
        """Open the bag, create the publishers and services, and begin (or wait, if paused)."""
        if self._threads:
            raise BagError("player already started")
        self._stack = ExitStack()
        self._reader = self._stack.enter_context(open_bag(self.bag))
        names = {c.topic for c in self._reader.connections}
        wanted = names if self.topics is None else {self._norm(t) for t in self.topics}
        unknown = sorted(wanted - names)
        if unknown:
            self._stack.close()
            raise BagError(
                f"{self.bag}: no topic {', '.join(unknown)} in the bag; it has"
                f" {', '.join(sorted(names)) or 'no topics'}"
            )
        self._connections = [c for c in self._reader.connections if c.topic in wanted]
        self._session = self._stack.enter_context(
            ros_session(self._node_name, context=self._context)
        )
        node = self._session.node
        for topic in sorted({c.topic for c in self._connections}):
            conns = [c for c in self._connections if c.topic == topic]
            types = {c.msgtype for c in conns}
            if len(types) != 1:
                raise BagError(f"{self.bag}: topic {topic} has several types {sorted(types)}")
            offers = [q for c in conns for q in getattr(c.ext, "offered_qos_profiles", [])]
            self._publishers[topic] = node.create_publisher(
                get_message(types.pop()), topic, qos_from_bag(offers)
            )
            self.published[topic] = 0
        if self.clock_hz is not None:
            self._clock_pub = node.create_publisher(Clock, "/clock", CLOCK_QOS)
        for name, handler in (
            ("~/pause", self._srv_pause),
            ("~/resume", self._srv_resume),
            ("~/toggle_paused", self._srv_toggle),
            ("~/step", self._srv_step),
        ):
            node.create_service(Trigger, name, handler)
        self._bag_now = self._reader.start_time if self._reader.message_count else 0
        self._threads = [
            threading.Thread(target=self._spin, name="bag-play-spin", daemon=True),
            threading.Thread(target=self._play, name="bag-play", daemon=True),
        ]
        for t in self._threads:
            t.start()
        return self

    def stop(self) -> None:
        """Stop playback and destroy the node; safe to call twice."""
        with self._cond:
            self._halt = True
            self._cond.notify_all()
        for t in self._threads:
            t.join()
        self._threads = []
        if self._stack is not None:
            self._stack.close()
            self._stack = None
        self.finished.set()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait until playback has finished; False if ``timeout`` passed first."""
        return self.finished.wait(timeout)

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    # ---- control (thread-safe) ----
    @property
    def paused(self) -> bool:
        """Whether playback is paused."""
        return self._paused

    @property
    def bag_time(self) -> int:
        """The current bag time, ns (what ``/clock`` shows)."""
        with self._cond:
            return self._now()

    def pause(self) -> None:
        """Freeze bag time (``/clock`` keeps being published at the frozen time)."""
        with self._cond:
            if not self._paused:
                self._bag_now = self._now()
                self._paused = True
            self._cond.notify_all()

    def resume(self) -> None:
        """Continue from the current bag time."""
        with self._cond:
            if self._paused:
                self._wall_anchor = time.monotonic_ns()
                self._paused = False
            self._cond.notify_all()

    def step(self, timeout: float = 5.0) -> bool:
        """While paused, publish the next message at once; True if one was published."""
        with self._cond:
            if not self._paused or self.finished.is_set():
                return False
            target = self._stepped + 1
            self._steps += 1
            self._cond.notify_all()
            return self._cond.wait_for(
                lambda: self._stepped >= target or self.finished.is_set(), timeout
            ) and (self._stepped >= target)

    def publisher(self, topic: str) -> Publisher:
        """The publisher of a played topic or of ``/clock`` (e.g. to check matched readers)."""
        name = self._norm(topic)
        if name == "/clock" and self._clock_pub is not None:
            return self._clock_pub
        return self._publishers[name]

    def wait_for_subscribers(
        self, count: int = 1, timeout: float = 10.0, topics: Sequence[str] | None = None
    ) -> bool:
        """Wait until each of ``topics`` (default: every played topic) has ``count`` matched
        subscriptions; False on timeout."""
        deadline = time.monotonic() + timeout
        names = self._publishers if topics is None else topics
        pubs = [self.publisher(t) for t in names]
        while not all(p.get_subscription_count() >= count for p in pubs):
            if time.monotonic() >= deadline:
                return False
            self.finished.wait(0.02)
        return True

    # ---- services (executor thread) ----
    def _srv_pause(self, _req: Any, res: Any) -> Any:
        self.pause()
        res.success, res.message = True, "paused"
        return res

    def _srv_resume(self, _req: Any, res: Any) -> Any:
        self.resume()
        res.success, res.message = True, "playing"
        return res

    def _srv_toggle(self, _req: Any, res: Any) -> Any:
        if self._paused:
            self.resume()
        else:
            self.pause()
        res.success, res.message = True, "paused" if self._paused else "playing"
        return res

    def _srv_step(self, _req: Any, res: Any) -> Any:
        res.success = self.step()
        res.message = "stepped" if res.success else "not paused, or no message left"
        return res

    # ---- playback thread ----
    def _norm(self, topic: str) -> str:
        return topic if topic.startswith("/") else f"/{topic}"

    def _spin(self) -> None:
        assert self._session is not None
        while not self._halt and self._session.context.ok():
            self._session.executor.spin_once(timeout_sec=0.05)

    def _now(self) -> int:
        """Bag time now (call with the condition held)."""
        if self._paused:
            return self._bag_now
        return self._bag_now + int((time.monotonic_ns() - self._wall_anchor) * self.rate)

    def _play(self) -> None:
        assert self._reader is not None
        reader = self._reader
        with self._cond:
            self._wall_anchor = time.monotonic_ns()
            self._publish_clock(self._bag_now)
        last = self._bag_now
        try:
            passes = 0
            while passes == 0 or (self.loop and self._connections):
                if passes > 0:  # looping: the bag's time starts again (at least 0.1 s apart)
                    with self._cond:
                        if reader.duration <= 1:
                            self._cond.wait_for(lambda: self._halt, 0.1)
                        self._bag_now, self._wall_anchor = reader.start_time, time.monotonic_ns()
                passes += 1
                for conn, stamp, raw in reader.messages(self._connections):
                    last = stamp
                    if not self._wait_until(stamp):
                        return
                    self._publishers[conn.topic].publish(bytes(raw))
                    self.published[conn.topic] += 1
                    with self._cond:
                        self._stepped += 1
                        self._cond.notify_all()
            with self._cond:
                self._publish_clock(last)
        except Exception as e:  # a bad message or a closed context: reported, not swallowed
            self.error = f"{self.bag}: playback stopped: {type(e).__name__}: {e}"
        finally:
            self.finished.set()
            with self._cond:
                self._cond.notify_all()
            self._on_event(f"played {sum(self.published.values())} messages")

    def _wait_until(self, stamp: int) -> bool:
        """Block until bag time reaches ``stamp`` (or a step is asked); False if halted."""
        period_ns = int(1e9 / self.clock_hz) if self.clock_hz else None
        with self._cond:
            while True:
                if self._halt:
                    return False
                if self._paused and self._steps > 0:
                    self._steps -= 1
                    self._bag_now = max(self._bag_now, stamp)
                    self._publish_clock(self._bag_now)
                    return True
                # /clock never runs ahead of the message about to be published, so it stays
                # monotonic and ends exactly at the last message's stamp
                now = min(self._now(), stamp)
                if not self._paused and now >= stamp:
                    if period_ns is not None:
                        self._tick_clock(now, period_ns)
                        # behind (a stall, then a burst of what fell due): /clock is brought
                        # up to this message first, so no message goes out more than one clock
                        # period of bag time ahead of the last /clock (its consumers reject a
                        # stamp too far in their future)
                        if stamp - self._last_clock_stamp > period_ns * self.rate:
                            self._publish_clock(stamp)
                    return True
                wait_ns = 100_000_000 if self._paused else int((stamp - now) / self.rate)
                if period_ns is not None:
                    self._tick_clock(now, period_ns)
                    since = time.monotonic_ns() - self._last_clock_wall
                    wait_ns = min(wait_ns, max(0, period_ns - since))
                self._cond.wait(max(wait_ns, 100_000) / 1e9)

    def _tick_clock(self, now: int, period_ns: int) -> None:
        if time.monotonic_ns() - self._last_clock_wall >= period_ns:
            self._publish_clock(now)

    def _publish_clock(self, stamp: int) -> None:
        if self._clock_pub is None:
            return
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(stamp, 1_000_000_000)
        self._clock_pub.publish(msg)
        self._last_clock_wall = time.monotonic_ns()
        self._last_clock_stamp = stamp
