"""``bag info``: what a rosbag2 bag holds, like ``ros2 bag info``."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, NamedTuple

from pcrc_nodes.bags.io.opener import open_reader
from pcrc_nodes.errors import InputError
from pcrc_nodes.tools.errors import BagError

__all__ = ["BagInfo", "TopicSummary", "format_bag_info", "open_bag", "read_bag_info"]


class TopicSummary(NamedTuple):
    """One topic of a bag."""

    name: str
    type: str
    messages: int
    serialization_format: str


class BagInfo(NamedTuple):
    """A bag's summary; times in ns since the epoch, ``end`` is the last message's stamp."""

    path: Path
    files: list[str]
    size: int
    storage: str
    ros_distro: str | None
    start: int
    end: int
    messages: int
    topics: list[TopicSummary]

    @property
    def duration(self) -> int:
        """Span from the first to the last message, ns."""
        return max(0, self.end - self.start) if self.messages else 0


@contextmanager
def open_bag(path: Path | str) -> Iterator[Any]:
    """The bag's rosbags ``Reader`` (through the one opener,
    :func:`pcrc_nodes.bags.io.opener.open_reader`), closed on exit; a bag that cannot be
    opened is a `BagError` naming the path and what is wrong."""
    try:
        with open_reader(path) as reader:
            yield reader
    except InputError as e:
        if not str(e).startswith("cannot open bag"):
            raise BagError(f"cannot open bag {path}: {e}") from None
        raise BagError(str(e)) from None


def _storage_id(path: Path) -> str:
    files = [p.suffix for p in path.iterdir()] if path.is_dir() else [path.suffix]
    return "mcap" if ".mcap" in files else "sqlite3"


def read_bag_info(path: Path | str) -> BagInfo:
    """Summarise the bag at ``path`` (a rosbag2 directory or a single .mcap / .db3 file)."""
    path = Path(path)
    with open_bag(path) as reader:
        files = (
            sorted(p.name for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
            if path.is_dir()
            else [path.name]
        )
        size = sum(p.stat().st_size for p in (path.iterdir() if path.is_dir() else [path]))
        topics = [
            TopicSummary(
                c.topic,
                c.msgtype,
                c.msgcount,
                getattr(c.ext, "serialization_format", "cdr"),
            )
            for c in sorted(reader.connections, key=lambda c: c.topic)
        ]
        count = reader.message_count
        return BagInfo(
            path=path,
            files=files,
            size=size,
            storage=_storage_id(path),
            ros_distro=reader.ros_distro,
            start=reader.start_time if count else 0,
            # rosbags reports end as one past the last stamp
            end=reader.end_time - 1 if count else 0,
            messages=count,
            topics=topics,
        )


def _size(n: int) -> str:
    value = float(n)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024 or unit == "GiB":
            return f"{value:.1f} {unit}" if unit != "B" else f"{n} B"
        value /= 1024
    return f"{n} B"


def _stamp(ns: int) -> str:
    t = datetime.fromtimestamp(ns / 1e9, tz=UTC)
    return f"{t.strftime('%b %d %Y %H:%M:%S')}.{(ns // 1_000_000) % 1000:03d} ({ns / 1e9:.9f})"


def format_bag_info(info: BagInfo) -> str:
    """The summary in ``ros2 bag info``'s layout."""
    lines = [
        f"Files:             {info.files[0] if info.files else ''}",
        *[f"                   {f}" for f in info.files[1:]],
        f"Bag size:          {_size(info.size)}",
        f"Storage id:        {info.storage}",
        f"ROS Distro:        {info.ros_distro or 'unknown'}",
        f"Duration:          {info.duration / 1e9:.9f}s",
        f"Start:             {_stamp(info.start)}",
        f"End:               {_stamp(info.end)}",
        f"Messages:          {info.messages}",
    ]
    rows = [
        f"Topic: {t.name} | Type: {t.type} | Count: {t.messages} | "
        f"Serialization Format: {t.serialization_format}"
        for t in info.topics
    ]
    lines.append(f"Topic information: {rows[0] if rows else ''}")
    lines += [f"                   {r}" for r in rows[1:]]
    lines += ["Services:          0", "Service information: "]
    return "\n".join(lines)
