"""``bag record``: subscribe raw to topics over rclpy and write a standard rosbag2 bag with
rosbags (MCAP by default, sqlite3 on request), usable in-process through `BagRecorder`."""

from __future__ import annotations

import functools
import math
import re
import threading
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from datetime import datetime
from enum import StrEnum
from pathlib import Path
from types import TracebackType
from typing import Literal, NamedTuple, Self

from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile
from rclpy.topic_endpoint_info import TopicEndpointInfo
from rosbags.interfaces import Connection
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

from pcrc_nodes.tools.errors import BagError, UnknownTypeError
from pcrc_nodes.tools.graph import RosSession, adapted_qos, ros_session
from pcrc_nodes.tools.types import get_message, qos_to_bag, typestore_for

__all__ = ["BagRecorder", "RecordSummary", "Storage", "default_bag_name"]

#: rosbag2 metadata version written: 8 is what ROS 2 Jazzy's rosbag2 writes and reads.
BAG_VERSION: Literal[8] = 8


class Storage(StrEnum):
    """Storage plugins (rosbag2's storage identifiers)."""

    MCAP = "mcap"
    SQLITE3 = "sqlite3"


class RecordSummary(NamedTuple):
    """What a recording wrote."""

    path: Path
    storage: Storage
    messages: int
    per_topic: dict[str, int]


def default_bag_name(now: datetime | None = None) -> str:
    """rosbag2's default output name, ``rosbag2_YYYY_MM_DD-HH_MM_SS``."""
    return (now or datetime.now()).strftime("rosbag2_%Y_%m_%d-%H_%M_%S")


def _keep_all(qos: QoSProfile) -> QoSProfile:
    """Keep-all reader history: a full keep-last reader makes Fast DDS reject samples and repair
    them only at heartbeat pace, which stalls bursts (measured 55 of 3000 msg/s delivered)."""
    qos.history = HistoryPolicy.KEEP_ALL
    return qos


def _rihs01(info: TopicEndpointInfo) -> str | None:
    h = info.topic_type_hash
    return f"RIHS01_{h.value.hex()}" if h is not None and h.version == 1 else None


class BagRecorder:
    """Record ``topics`` (or every topic, ``all_topics``) into a new bag at ``output``.

    Topics are subscribed as soon as a publisher shows their type in the graph (polled every
    ``discovery_period`` s), with a QoS that hears all publishers; each message is written as
    received (serialized bytes, receive time in ns) and the publishers' offered QoS go into the
    metadata. `start` spins a private node in a background thread, which alone touches the
    writer; `stop` closes the bag, which is then valid for rosbag2 and rosbags alike.
    """

    def __init__(
        self,
        output: Path | str,
        topics: Sequence[str] = (),
        *,
        all_topics: bool = False,
        exclude: str | None = None,
        include_hidden: bool = False,
        storage: Storage | str = Storage.MCAP,
        max_messages: int | None = None,
        context: Context | None = None,
        node_name: str = "pcrc_bag_recorder",
        discovery_period: float = 0.1,
        on_event: Callable[[str], None] | None = None,
        use_sim_time: bool = False,
        flush_period: float = 1.0,
    ) -> None:
        if not topics and not all_topics:
            raise BagError("nothing to record: name topics or ask for all topics")
        if not (math.isfinite(flush_period) and flush_period >= 0):
            raise BagError(f"flush period must be >= 0 s, got {flush_period}")
        #: s between chunk flushes (MCAP) / commits (sqlite3): what a SIGKILL can lose; 0: only
        #: when a chunk fills (1 MiB) or at the end
        self.flush_period = flush_period
        self.output = Path(output)
        #: stamp messages with the ROS clock (/clock) instead of wall time, as
        #: ``ros2 bag record --use-sim-time`` does, so a replay's bag time is sim time
        self.use_sim_time = use_sim_time
        self.topics = tuple(topics)
        self.all_topics = all_topics
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as e:
            raise BagError(f"--exclude {exclude!r}: not a regular expression: {e}") from None
        self.include_hidden = include_hidden
        self.storage = Storage(storage)
        self.max_messages = max_messages
        self.discovery_period = discovery_period
        self._context = context
        self._node_name = node_name
        self._on_event = on_event or (lambda _text: None)
        #: set once ``max_messages`` messages are written (further ones are dropped)
        self.done = threading.Event()
        self._halt = threading.Event()
        self._stack: ExitStack | None = None
        self._session: RosSession | None = None
        self._writer: Writer | None = None
        self._thread: threading.Thread | None = None
        self._connections: dict[str, Connection] = {}
        self._skipped: set[str] = set()
        self._wanted: set[str] = set()
        self._counts: dict[str, int] = {}
        self._total = 0
        #: the exception that ended recording early, if any
        self.error: BaseException | None = None

    # ---- life cycle ----
    def start(self) -> Self:
        """Open the bag, create the node and start discovering and recording.

        The writer lives in the recording thread (sqlite3 objects are bound to their thread);
        `start` returns once the bag is open, or raises `BagError`.
        """
        if self._thread is not None:
            raise BagError("recorder already started")
        self._stack = ExitStack()
        self._session = self._stack.enter_context(
            ros_session(self._node_name, context=self._context)
        )
        node = self._session.node
        if self.use_sim_time:
            node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self._wanted = {node.resolve_topic_name(t) for t in self.topics}
        opened = threading.Event()
        self._thread = threading.Thread(
            target=self._run, args=(opened,), name="bag-record", daemon=True
        )
        self._thread.start()
        opened.wait()
        if self.error is not None:
            self.stop()
            raise BagError(f"cannot record to {self.output}: {self.error}")
        return self

    def stop(self) -> RecordSummary:
        """Stop recording and close the bag (metadata written); safe to call twice.

        Raises `BagError` if recording failed on the way (the bag is closed all the same).
        """
        self._halt.set()
        if self._thread is not None:
            self._thread.join()
        if self._stack is not None:
            self._stack.close()
            self._stack = None
        return self.summary()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    # ---- state ----
    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._total

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    @property
    def recording(self) -> list[str]:
        """Topics subscribed so far."""
        return sorted(self._connections)

    def summary(self) -> RecordSummary:
        """Path, storage and counts of the recording."""
        return RecordSummary(self.output, self.storage, self._total, dict(self._counts))

    # ---- executor thread ----
    def _run(self, opened: threading.Event) -> None:
        assert self._session is not None
        storage = StoragePlugin.MCAP if self.storage is Storage.MCAP else StoragePlugin.SQLITE3
        try:
            writer = Writer(self.output, version=BAG_VERSION, storage_plugin=storage)
            writer.open()
        except (WriterError, OSError) as e:
            self.error = e
            opened.set()
            return
        self._writer = writer
        timer = self._session.node.create_timer(self.discovery_period, self._discover)
        flusher = (
            self._session.node.create_timer(self.flush_period, self._flush)
            if self.flush_period > 0
            else None
        )
        opened.set()
        executor = self._session.executor
        try:
            while not self._halt.is_set() and self._session.context.ok():
                executor.spin_once(timeout_sec=0.05)
        except Exception as e:  # a failing callback must still leave a valid bag
            self.error = e
            self._on_event(f"recording failed: {e!r}")
            self.done.set()
        finally:
            self._session.node.destroy_timer(timer)
            if flusher is not None:
                self._session.node.destroy_timer(flusher)
            self._writer = None
            writer.close()

    def _flush(self) -> None:
        """Put what was received on disk: close the pending MCAP chunk and flush the file, or
        commit the sqlite3 transaction (a batch), so a SIGKILL loses at most one period
        (``pcrc bag reindex`` then rebuilds the metadata)."""
        storage = getattr(self._writer, "storage", None)
        if isinstance(storage, McapWriter):
            if storage.chunk.msgs:
                storage.close_chunk()
            storage.bio.flush()
        elif isinstance(storage, Sqlite3Writer):
            storage.conn.commit()

    def _discover(self) -> None:
        assert self._session is not None
        node = self._session.node
        for name, types in node.get_topic_names_and_types():
            if name in self._connections or name in self._skipped or not self._selected(name):
                continue
            infos = node.get_publishers_info_by_topic(name)
            if not infos:
                continue  # only subscribers so far: no offered QoS to adapt to
            if len(types) != 1:
                self._skip(name, f"several types {types}")
                continue
            self._subscribe(name, types[0], infos)

    def _selected(self, name: str) -> bool:
        if self.exclude is not None and self.exclude.search(name):
            return False
        if name in self._wanted:
            return True
        if not self.all_topics:
            return False
        return self.include_hidden or not any(p.startswith("_") for p in name.split("/"))

    def _skip(self, name: str, reason: str) -> None:
        self._skipped.add(name)
        self._on_event(f"not recording {name}: {reason}")

    def _subscribe(self, name: str, type_name: str, infos: list[TopicEndpointInfo]) -> None:
        assert self._session is not None and self._writer is not None
        try:
            cls = get_message(type_name)
            store = typestore_for([type_name])
            msgdef, _ = store.generate_msgdef(type_name, ros_version=2)
        except UnknownTypeError as e:
            self._skip(name, str(e))
            return
        rihs01 = _rihs01(infos[0]) or store.hash_rihs01(type_name)
        conn = self._writer.add_connection(
            name,
            type_name,
            msgdef=msgdef,
            rihs01=rihs01,
            offered_qos_profiles=[qos_to_bag(i.qos_profile) for i in infos],
        )
        self._connections[name] = conn
        self._counts[name] = 0
        self._session.node.create_subscription(
            cls,
            name,
            functools.partial(self._on_message, conn),
            _keep_all(adapted_qos(infos)),
            raw=True,
        )
        self._on_event(f"recording {name} [{type_name}]")

    def _on_message(self, conn: Connection, raw: bytes) -> None:
        if self.done.is_set() or self._halt.is_set():
            return
        assert self._session is not None
        stamp = self._session.node.get_clock().now().nanoseconds
        if self._writer is None:
            return
        self._writer.write(conn, stamp, raw)
        self._counts[conn.topic] += 1
        self._total += 1
        if self.max_messages is not None and self._total >= self.max_messages:
            self.done.set()
