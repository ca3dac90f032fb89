"""The one place a pcrc bag is opened for reading: raw CDR per topic, in recorded order, with log
times (and header times on request), for replay, evaluate, report, view export, grip extract
and the scenarios alike.

An uncompressed-file MCAP bag (what pcrc records and ships) is read by pcrc's own MCAP reader
(:mod:`pcrc_nodes.bags.io.rawmcap`); any other storage (sqlite3, file-compressed bags) and any
MCAP file that reader cannot take is read through rosbags into the same structure. Either way
a caller gets a :class:`Bag`: per topic a :class:`~pcrc_nodes.bags.io.rawmcap.RawTopic` of
offsets into one buffer, and :meth:`Bag.messages` merging topics in recorded order (log time,
ties in file order, as rosbags orders them). Decoding is the caller's: the codec
(:mod:`pcrc_msgs_py.cdr`) a topic at a time, or :meth:`Bag.deserialize` (rosbags) a message at
a time. A bag that cannot be read is an :class:`~pcrc_nodes.errors.InputError` naming it.

Every path is bounded: :func:`open_bag` and :func:`list_topics` call
:func:`~pcrc_nodes.bags.inflate.check_bag` (chunk sizes checked against the file, rosbags'
decompressors bounded) before either reader touches the bag, and pcrc's MCAP reader inflates each chunk through the same bounded
:func:`~pcrc_nodes.bags.inflate.inflate`. A library's error on a damaged bag becomes one line
(:func:`~pcrc_nodes.bags.damaged.damaged_bag`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Collection, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from pcrc_msgs_py.cdr import SCHEMAS
from pcrc_msgs_py.cdr import columns as cdr
from pcrc_nodes.bags.damaged import damaged_bag, reason
from pcrc_nodes.bags.inflate import check_bag
from pcrc_nodes.bags.io.rawmcap import McapError, RawBag, RawTopic, read_mcap
from pcrc_nodes.errors import InputError, PcrcError

__all__ = ["Bag", "list_topics", "mcap_files", "open_bag", "open_mcap", "open_reader", "typestore"]

_NS = 1_000_000_000


@functools.lru_cache(maxsize=1)
def typestore() -> Any:
    """rosbags' Jazzy type store (message definitions for :meth:`Bag.deserialize`)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


@dataclass
class Bag:
    """The wanted topics of one bag, their messages as offsets into ``raw.data``."""

    path: Path
    raw: RawBag
    #: ``mcap`` (pcrc's own reader) or ``rosbags``
    reader: str
    #: rosbags' duration (first message to just after the last), when rosbags read the bag
    rosbags_duration_ns: int | None = None
    #: every wanted topic's (message type, message definition text: "" when pcrc's MCAP reader
    #: read the bag), in the bag's connection order; with rosbags also topics without messages
    definitions: dict[str, tuple[str, str]] = field(default_factory=dict)

    @property
    def topics(self) -> dict[str, RawTopic]:
        """Per recorded topic name, its messages in log-time order."""
        return self.raw.topics

    @property
    def data(self) -> bytes:
        """The buffer the topics' offsets point into."""
        return self.raw.data

    @property
    def duration_ns(self) -> int:
        """From the first message to just after the last, as rosbags reports it (0: empty)."""
        if self.rosbags_duration_ns is not None:
            return self.rosbags_duration_ns
        raw = self.raw
        return raw.end_ns + 1 - raw.start_ns if raw.end_ns >= raw.start_ns else 0

    def payload(self, rt: RawTopic, k: int) -> bytes:
        """Message ``k`` of topic ``rt``, its serialized bytes."""
        return self.raw.data[int(rt.starts[k]) : int(rt.ends[k])]

    def messages(
        self, topics: Collection[str] | None = None
    ) -> Iterator[tuple[RawTopic, int, bytes]]:
        """(topic, log time ns, serialized bytes) of the ``topics`` (recorded names; all when
        None), merged in recorded order: by log time, ties in the order of the files."""
        chosen = [rt for name, rt in self.raw.topics.items() if topics is None or name in topics]
        if not chosen:
            return
        which = np.concatenate([np.full(len(rt.starts), i) for i, rt in enumerate(chosen)])
        logs = np.concatenate([rt.log_times for rt in chosen])
        starts = np.concatenate([rt.starts for rt in chosen])
        ends = np.concatenate([rt.ends for rt in chosen])
        order = np.lexsort((starts, logs))
        data = self.raw.data
        for i, t, s, e in zip(
            which[order].tolist(),
            logs[order].tolist(),
            starts[order].tolist(),
            ends[order].tolist(),
            strict=True,
        ):
            yield chosen[i], t, data[s:e]

    def deserialize(self, raw: bytes, msgtype: str) -> Any:
        """One message built by rosbags (raises what rosbags raises for bytes it cannot read)."""
        return typestore().deserialize_cdr(raw, msgtype)

    def header_times(self, rt: RawTopic) -> NDArray[np.int64]:
        """Each message's header stamp in ns (the codec's reading of ``header.stamp``; -1 for a
        message it rejects or leaves to rosbags), for a type with a header."""
        schema = SCHEMAS.get(rt.msgtype)
        out = np.full(len(rt.starts), -1, dtype=np.int64)
        if schema is None or schema[0][0] != "header":
            raise KeyError(f"{rt.topic}: {rt.msgtype} has no header pcrc reads")
        fields = ("header.stamp.sec", "header.stamp.nanosec")
        for g in cdr.decode(self.raw.data, rt.starts, rt.ends, schema, fields).groups:
            out[g.index] = g.numbers[fields[0]][:, 0].astype(np.int64) * _NS + g.numbers[fields[1]][
                :, 0
            ].astype(np.int64)
        return out


def mcap_files(p: Path) -> list[Path] | None:
    """The MCAP files of bag ``p`` (a directory, or one .mcap file), or None if it is not an
    uncompressed-file MCAP rosbag2 bag (then rosbags reads it)."""
    if p.is_file():  # one MCAP file opened alone
        return [p] if p.suffix == ".mcap" else None
    meta = p / "metadata.yaml"
    if not meta.is_file():
        return None
    try:
        info = _bag_information(meta.read_text(encoding="utf-8"))
        if info.get("storage_identifier") != "mcap" or info.get("compression_mode"):
            return None
        files = [p / str(f) for f in info["relative_file_paths"]]
    except (yaml.YAMLError, KeyError, TypeError, AttributeError, UnicodeDecodeError):
        return None  # rosbags names what is wrong
    return files if files and all(f.is_file() for f in files) else None


#: the metadata keys the MCAP reader needs
_INFO_KEYS = frozenset(("storage_identifier", "compression_mode", "relative_file_paths"))


def _bag_information(text: str) -> Any:
    """``yaml.safe_load(text)["rosbag2_bagfile_information"]`` as far as :func:`mcap_files`
    reads it: the document composed in full (every syntax error raised), its nodes resolved
    by the safe loader, but only the keys it reads constructed, which halves the cost on the
    shipped bags (most of a metadata file is the topics' QoS). A document with tags, anchors
    or aliases, or a key that is not a plain string, is loaded in full."""
    loader_type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    if "!" in text or "&" in text or "*" in text:
        return yaml.load(text, Loader=loader_type)["rosbag2_bagfile_information"]
    loader = loader_type(text)
    try:
        root = loader.get_single_node()
        info = _mapping_value(root, "rosbag2_bagfile_information")
        if info is None or not _plain_keys(info):  # the whole document, as safe_load
            return loader.construct_document(root)["rosbag2_bagfile_information"]
        out: dict[str, Any] = {}
        for k, v in info.value:
            if k.value in _INFO_KEYS:
                out[k.value] = loader.construct_object(v, deep=True)
        return out
    finally:
        loader.dispose()


def _plain_keys(node: yaml.Node) -> bool:
    """``node`` is a mapping whose keys are all string scalars (no merge key)."""
    return isinstance(node, yaml.MappingNode) and all(
        isinstance(k, yaml.ScalarNode) and k.tag == "tag:yaml.org,2002:str" and k.value != "<<"
        for k, _ in node.value
    )


def _mapping_value(node: yaml.Node | None, key: str) -> yaml.Node | None:
    """The node under ``key`` of a mapping of plain keys (the last one, as a dict keeps it),
    or None if ``node`` is not such a mapping or has no ``key``."""
    if node is None or not _plain_keys(node):
        return None
    found: yaml.Node | None = None
    for k, v in node.value:
        if k.value == key:
            found = v
    return found


def open_bag(
    path: str | Path,
    wanted: Callable[[str], bool] | None = None,
    *,
    prefer: str = "mcap",
) -> Bag:
    """The topics ``wanted`` accepts (recorded names; all when None) of the bag at ``path``
    (a directory, or one .mcap / .db3 file). ``prefer="rosbags"`` reads it through rosbags
    even where pcrc's MCAP reader could (the reference the fast decoders are tested against)."""
    p = _checked(path)
    want = wanted or _everything
    if prefer == "mcap":
        bag = open_mcap(p, want)
        if bag is not None:
            return bag
    with damaged_bag(p):  # names the bag in a bounded decompressor's refusal
        return _through_rosbags(p, want)


def open_mcap(path: str | Path, wanted: Callable[[str], bool] | None = None) -> Bag | None:
    """:func:`open_bag` through pcrc's MCAP reader only: None for a bag it cannot read (not
    uncompressed-file MCAP, or a file it cannot take), which rosbags then reads or names."""
    p = Path(path)
    files = mcap_files(p)
    if files is None:
        return None
    try:
        raw = read_mcap(files, wanted or _everything)
    except McapError:
        return None
    defs = {t: (rt.msgtype, "") for t, rt in raw.topics.items()}
    return Bag(p, raw, "mcap", definitions=defs)


def list_topics(path: str | Path) -> dict[str, str]:
    """Every topic of the bag at ``path`` and its message type, without reading messages."""
    p = _checked(path)
    reader = _rosbags_reader(p)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


@contextmanager
def open_reader(path: str | Path) -> Iterator[Any]:
    """rosbags' rosbag2 ``Reader`` on the bag at ``path``, opened after the same checks as
    :func:`open_bag`, for what needs the recording itself rather than its messages in one
    buffer: the metadata (counts, recorded QoS, distro) and a stream of messages too large to
    hold (``bag info``, ``bag play``, ``bag fault``, ``bag compress``). Closed on exit. A bag
    that cannot be opened is one :class:`~pcrc_nodes.errors.InputError` naming it."""
    from rosbags.rosbag2 import Reader

    p = _checked(path)
    with damaged_bag(p):
        try:
            reader = Reader(p)
            reader.open()
        except PcrcError:
            raise  # a bounded decompressor's refusal
        except Exception as e:  # rosbags raises several types for damaged metadata or files
            hint = "; 'pcrc bag reindex' rebuilds a cut-off recording" if p.is_dir() else ""
            raise InputError(f"cannot open bag {p}: {reason(e)}{hint}") from None
    try:
        yield reader
    finally:
        reader.close()


def _checked(path: str | Path) -> Path:
    """The bag at ``path``, checked before any reader touches it: it exists, and
    :func:`~pcrc_nodes.bags.inflate.check_bag` (no chunk claims more than the limits,
    rosbags' decompressors bounded) passes."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such bag")
    check_bag(p)
    return p


def _everything(_topic: str) -> bool:
    return True


def _rosbags_reader(p: Path) -> Any:
    from rosbags.highlevel import AnyReader

    with damaged_bag(p):
        try:
            reader = AnyReader([p], default_typestore=typestore())
            reader.open()
        except PcrcError:
            raise  # a bounded decompressor's refusal
        except Exception as e:  # rosbags raises several types for unreadable bags
            raise InputError(f"{p}: not a readable rosbag2 bag: {reason(e)}") from None
    return reader


def _through_rosbags(p: Path, want: Callable[[str], bool]) -> Bag:
    """The wanted topics read by rosbags into one buffer, in its (recorded) order."""
    reader = _rosbags_reader(p)
    try:
        duration = int(reader.duration)
        conns = [c for c in reader.connections if want(c.topic)]
        defs = {
            c.topic: (c.msgtype, c.msgdef.data if c.msgdef and c.msgdef.data else "") for c in conns
        }
        pieces: list[bytes] = []
        per: dict[str, tuple[str, list[int], list[int], list[int]]] = {}
        size = 0
        if conns:  # (rosbags reads every connection when given none)
            messages = reader.messages(connections=conns)
            while True:
                try:
                    conn, t, data = next(messages)
                except StopIteration:
                    break
                except PcrcError:
                    raise  # a bounded decompressor's refusal (InflateError)
                except Exception as e:  # rosbags raises several types for damaged files
                    raise InputError(f"{p}: not a readable rosbag2 bag: {reason(e)}") from None
                entry = per.setdefault(conn.topic, (conn.msgtype, [], [], []))
                if entry[0] != conn.msgtype:
                    raise InputError(f"{p}: topic {conn.topic} has two types")
                entry[1].append(int(t))
                entry[2].append(size)
                size += len(data)
                entry[3].append(size)
                pieces.append(bytes(data))
    finally:
        reader.close()
    raw = RawBag(b"".join(pieces))
    for topic, (msgtype, logs, starts, ends) in per.items():
        raw.topics[topic] = RawTopic(
            topic,
            msgtype,
            np.asarray(logs, dtype=np.int64),
            np.asarray(starts, dtype=np.int64),
            np.asarray(ends, dtype=np.int64),
        )
    if per:
        raw.start_ns = min(int(rt.log_times.min()) for rt in raw.topics.values())
        raw.end_ns = max(int(rt.log_times.max()) for rt in raw.topics.values())
    return Bag(p, raw, "rosbags", rosbags_duration_ns=duration, definitions=defs)
