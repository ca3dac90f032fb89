"""Crafted hostile files, built by the tests themselves (nothing large is committed): MCAP
bags whose chunks are decompression bombs or lie about their size, and a way to run a command
under a memory cap and see what it used."""

from __future__ import annotations

import functools
import os
import resource
import shutil
import struct
import subprocess
import tempfile
import threading
import time
import zipfile
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from tests.helpers.processes import PCRC

__all__ = [
    "GIB",
    "Limited",
    "bomb_bag",
    "bomb_mcap",
    "chunks",
    "data_file",
    "deflated_zeros",
    "lying_record_bag",
    "lying_string_bag",
    "model_array",
    "model_file",
    "model_meta",
    "npy",
    "npy_header",
    "npz_members",
    "rle_zstd",
    "run_limited",
    "skippable_zstd",
    "truncated_bag",
    "write_zip",
]

GIB = 2**30
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_MAGIC = b"\x89MCAP0\r\n"


def rle_zstd(n: int, declare: int | None = None) -> bytes:
    """A zstd frame of RLE blocks that decompresses to ``n`` zero bytes (about 4 bytes per
    128 KiB); its header declares ``declare`` bytes of content if given."""
    out = bytearray(b"\x28\xb5\x2f\xfd")
    out += bytes([0x00, 0x38]) if declare is None else bytes([0x80, 0x38]) + _U32.pack(declare)
    block = 131072
    while True:
        k = min(block, n)
        n -= k
        header = (1 if n == 0 else 0) | (1 << 1) | (k << 3)  # last?, RLE, size
        out += header.to_bytes(3, "little") + b"\x00"
        if n == 0:
            return bytes(out)


def skippable_zstd(n: int) -> bytes:
    """A zstd skippable frame of exactly ``n`` bytes (n >= 8): valid data that gives nothing."""
    return b"\x50\x2a\x4d\x18" + _U32.pack(n - 8) + b"\x00" * (n - 8)


@dataclass(frozen=True)
class ChunkAt:
    """Where one chunk record's fields sit in an MCAP file."""

    record: int  # offset of the record's opcode
    size_field: int  # offset of uncompressed_size
    data: int  # offset of the compressed data
    data_len: int


def chunks(blob: bytes) -> list[ChunkAt]:
    """The chunk records of the data section of an MCAP file."""
    out, pos = [], len(_MAGIC)
    while pos + 9 <= len(blob):
        op = blob[pos]
        (length,) = _U64.unpack_from(blob, pos + 1)
        if op in (0x0F, 0x02):
            break
        if op == 0x06:
            body = pos + 9
            (clen,) = _U32.unpack_from(blob, body + 28)
            data_len_at = body + 32 + clen
            (dlen,) = _U64.unpack_from(blob, data_len_at)
            out.append(ChunkAt(pos, body + 16, data_len_at + 8, dlen))
        pos += 9 + length
    return out


def _chunk_index_size_fields(blob: bytes) -> dict[int, int]:
    """Chunk start offset -> offset of uncompressed_size in its Chunk Index record."""
    (summary,) = _U64.unpack_from(blob, len(blob) - len(_MAGIC) - 20)
    out: dict[int, int] = {}
    pos = summary
    while summary and pos + 9 <= len(blob) - len(_MAGIC) - 29:
        op = blob[pos]
        (length,) = _U64.unpack_from(blob, pos + 1)
        if op == 0x08:
            body = pos + 9
            (start,) = _U64.unpack_from(blob, body + 16)
            (maplen,) = _U32.unpack_from(blob, body + 32)
            p = body + 36 + maplen + 8
            (clen,) = _U32.unpack_from(blob, p)
            out[start] = p + 4 + clen + 8
        pos += 9 + length
    return out


def bomb_mcap(
    blob: bytes,
    inflate_to: int,
    *,
    claim: int | None = None,
    which: tuple[int, ...] = (0,),
    declare: bool = True,
) -> bytes:
    """``blob`` (a zstd-chunked MCAP file) with chunks ``which`` replaced by frames that
    inflate to ``inflate_to`` bytes, padded to their old length so that every offset and index
    stays right. ``claim``: the uncompressed size the chunk record (and its index) then states
    (default: unchanged). The file keeps its length."""
    out = bytearray(blob)
    index = _chunk_index_size_fields(blob)
    found = chunks(blob)
    for k in which:
        c = found[k]
        frame = rle_zstd(inflate_to, inflate_to if declare else None)
        pad = c.data_len - len(frame)
        assert pad >= 8, f"chunk {k} has {c.data_len} bytes, the bomb needs {len(frame) + 8}"
        out[c.data : c.data + c.data_len] = frame + skippable_zstd(pad)
        if claim is not None:
            out[c.size_field : c.size_field + 8] = _U64.pack(claim)
            if c.record in index:
                at = index[c.record]
                out[at : at + 8] = _U64.pack(claim)
    return bytes(out)


def bomb_bag(src: Path, dst: Path, inflate_to: int, **kw: object) -> Path:
    """A copy of bag directory ``src`` at ``dst`` whose MCAP file is :func:`bomb_mcap`'d."""
    shutil.copytree(src, dst)
    (mcap,) = dst.glob("*.mcap")
    mcap.write_bytes(bomb_mcap(mcap.read_bytes(), inflate_to, **kw))  # type: ignore[arg-type]
    return dst


@dataclass(frozen=True)
class Limited:
    """What a command run under a memory cap did."""

    code: int
    stdout: str
    stderr: str
    max_rss: int  # bytes
    seconds: float


def run_limited(args: list[str], *, address_space: int = GIB, timeout: float = 120.0) -> Limited:
    """Run ``pcrc args`` with RLIMIT_AS = ``address_space`` (default 1 GiB); its peak RSS
    and wall time. Killed (and reported as exit -9) after ``timeout``."""

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))

    env = {
        **os.environ,
        "ROS_DOMAIN_ID": "0",
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF",
        "OPENBLAS_NUM_THREADS": "1",  # each BLAS thread reserves address space
        "MPLBACKEND": "Agg",
    }
    t0 = time.monotonic()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(
            [*PCRC, *args],
            stdout=out,
            stderr=err,
            text=True,
            env=env,
            preexec_fn=cap,  # the cap must be set in the child before exec
        )
        killer = threading.Timer(timeout, proc.kill)
        killer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)  # this child's own rusage
        finally:
            killer.cancel()
        proc.returncode = os.waitstatus_to_exitcode(status)
        seconds = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        return Limited(proc.returncode, out.read(), err.read(), usage.ru_maxrss * 1024, seconds)


# ----------------------------------------------------------------------------- damaged bags


def truncated_bag(src: Path, dst: Path, fraction: float = 0.6) -> Path:
    """A copy of bag ``src`` whose MCAP file is cut at ``fraction`` of its size, its
    metadata.yaml kept: what a recorder killed mid-write leaves."""
    shutil.copytree(src, dst)
    (mcap,) = dst.glob("*.mcap")
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * fraction)])
    return dst


def lying_string_bag(
    src: Path,
    dst: Path,
    length: int = 2**32 - 1,
    *,
    msgtype: str | None = None,
    offset: int = 12,
    every: bool = False,
) -> Path:
    """A copy of bag ``src`` in which a CDR length field (u32 at byte ``offset`` of the
    message) says ``length``: by default header.frame_id of the first message of every topic
    (every message there starts with a Header); with ``msgtype``, of the messages of that type
    only (``every``: all of them, not only the first of each topic)."""
    from rosbags.rosbag2 import Reader

    from pcrc_nodes.bags.io.compress import write_rows

    def rows(r: Reader) -> Iterator[tuple[int, int, bytes]]:
        seen: set[int] = set()
        for c, t, raw in r.messages():
            data = bytes(raw)
            hit = c.msgtype == msgtype if msgtype else c.msgtype != "rosgraph_msgs/msg/Clock"
            if hit and (every or c.id not in seen):
                seen.add(c.id)
                data = data[:offset] + _U32.pack(length) + data[offset + 4 :]
            yield t, c.id, data

    dst.parent.mkdir(parents=True, exist_ok=True)
    with Reader(src) as r:
        write_rows(r, dst, rows(r))
    return dst


def lying_record_bag(src: Path, dst: Path, length: int = 2**40) -> Path:
    """A copy of bag ``src`` (uncompressed chunks) whose first chunk's first message record
    states a length of ``length`` bytes (the chunk's CRC cleared, so only the length lies)."""
    shutil.copytree(src, dst)
    (mcap,) = dst.glob("*.mcap")
    blob = bytearray(mcap.read_bytes())
    c = chunks(bytes(blob))[0]
    crc_at = c.size_field + 8
    blob[crc_at : crc_at + 4] = b"\x00\x00\x00\x00"
    pos = c.data
    end = c.data + c.data_len
    while pos + 9 <= end:  # to the first message record in the chunk
        (rec_len,) = _U64.unpack_from(blob, pos + 1)
        if blob[pos] == 0x05:
            blob[pos + 1 : pos + 9] = _U64.pack(length)
            break
        pos += 9 + rec_len
    else:
        raise AssertionError("no message record in the first chunk")
    mcap.write_bytes(bytes(blob))
    return dst


# ----------------------------------------------------------------------------- .npz files


def npz_members(path: Path) -> dict[str, bytes]:
    """The raw (decompressed) members of a zip, by name."""
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


def write_zip(
    path: Path, members: dict[str, bytes], *, raw: dict[str, tuple[int, bytes]] | None = None
) -> Path:
    """A zip of ``members`` (deflated); ``raw``: members given as (declared size, already
    deflated bytes), written as they are (a bomb need not be inflated to be built)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
        for name, (size, deflated) in (raw or {}).items():
            _raw_member(z, name, size, deflated)
    return path


def _raw_member(z: zipfile.ZipFile, name: str, size: int, deflated: bytes) -> None:
    """Write one deflated member whose data is given (CRC 0: it is never checked before the
    whole member is read, which is the point)."""
    zinfo = zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0))
    zinfo.compress_type = zipfile.ZIP_DEFLATED
    zinfo.file_size = size
    zinfo.compress_size = len(deflated)
    zinfo.CRC = 0
    zinfo.header_offset = z.fp.tell()  # type: ignore[union-attr]
    z._writecheck(zinfo)  # type: ignore[attr-defined]
    z._didModify = True  # type: ignore[attr-defined]
    zip64 = size > zipfile.ZIP64_LIMIT or len(deflated) > zipfile.ZIP64_LIMIT
    z.fp.write(zinfo.FileHeader(zip64))  # type: ignore[union-attr]
    z.fp.write(deflated)  # type: ignore[union-attr]
    z.filelist.append(zinfo)
    z.NameToInfo[name] = zinfo
    z.start_dir = z.fp.tell()  # type: ignore[union-attr]


def deflated_zeros(n: int) -> bytes:
    """``n`` zero bytes (rounded up to 16 MiB), deflated (about n / 1000 bytes). One 16 MiB
    block is compressed and ended by a full flush (which resets the compressor's history), so
    the stream is that block repeated, then an empty final block: built in well under 1 s."""
    block = 16 * 2**20
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    unit = c.compress(bytes(block)) + c.flush(zlib.Z_FULL_FLUSH)
    return unit * -(-n // block) + c.flush()


def npy_header(shape: tuple[int, ...], dtype: str = "<f8") -> bytes:
    """An .npy header (format 1.0) declaring ``shape`` and ``dtype``, with no data after it."""
    import io

    import numpy as np

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": dtype, "fortran_order": False, "shape": shape}
    )
    return buf.getvalue()


def npy(a: object) -> bytes:
    """The .npy bytes of array ``a``."""
    import io

    import numpy as np

    buf = io.BytesIO()
    np.save(buf, np.asarray(a), allow_pickle=False)
    return buf.getvalue()


# ----------------------------------------------------------------------------- model and data


@functools.lru_cache(maxsize=1)
def _model_members() -> dict[str, bytes]:
    """The members of a small genuine SVM model file (trained once per process)."""
    import tempfile as tf

    from pcrc_nodes.core.grip.classify import OrientationSVM
    from pcrc_nodes.core.grip.dataset import make_study
    from pcrc_nodes.core.grip.persist import save_model

    st = make_study(1, seed=0, frames=12)
    m = OrientationSVM().fit(st.lf[1].X.astype(float), st.lf[1].y)
    with tf.TemporaryDirectory() as d:
        p = Path(d) / "m.npz"
        save_model(p, m, {"variant": "svm", "source": "crafted"})
        return npz_members(p)


def model_file(path: Path, **replace: bytes) -> Path:
    """A genuine small model file at ``path``, with members replaced or added (name without
    .npy -> the member's bytes)."""
    members = dict(_model_members())
    members.update({f"{k}.npy": v for k, v in replace.items()})
    return write_zip(path, members)


def model_meta(**changes: object) -> dict[str, object]:
    """The genuine model's meta.json, with ``changes``."""
    import io
    import json

    import numpy as np

    raw = np.load(io.BytesIO(_model_members()["meta.json.npy"]), allow_pickle=False)
    return dict(json.loads(str(raw))) | changes


def model_array(name: str):  # type: ignore[no-untyped-def]
    """One array of the genuine model."""
    import io

    import numpy as np

    return np.load(io.BytesIO(_model_members()[f"{name}.npy"]), allow_pickle=False)


def data_file(path: Path, **replace: bytes) -> Path:
    """A small valid orientation data .npz (2 subjects) with members replaced or added."""
    import tempfile as tf

    from pcrc_nodes.core.grip.data import write_npz
    from pcrc_nodes.core.grip.dataset import make_study

    st = make_study(2, seed=0, frames=6)
    with tf.TemporaryDirectory() as d:
        p = write_npz(Path(d) / "d.npz", st.lr[1])
        members = npz_members(p)
    members.update({f"{k}.npy": v for k, v in replace.items()})
    return write_zip(path, members)


def rosbag2_compressed_bomb(dst: Path, mode: str, inflate_to: int) -> Path:
    """A rosbag2 bag at ``dst`` that uses rosbag2's own zstd compression (``mode``:
    ``message`` or ``file``, not MCAP chunk compression) to inflate to ``inflate_to`` bytes:
    with ``message``, one ``pcrc/signals`` message whose payload is :func:`rle_zstd`; with
    ``file``, a bag file ``bomb.mcap.zstd`` that is that frame alone."""
    import yaml
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(dst, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/maze/pcrc/signals", "sensor_msgs/msg/JointState", typestore=store)
        w.write(conn, 10**9, rle_zstd(inflate_to) if mode == "message" else b"\x00\x01\x00\x00")
    meta_path = dst / "metadata.yaml"
    meta = yaml.safe_load(meta_path.read_text(encoding="utf-8"))
    info = meta["rosbag2_bagfile_information"]
    info["compression_mode"], info["compression_format"] = mode, "zstd"
    if mode == "file":
        (mcap,) = dst.glob("*.mcap")
        mcap.unlink()
        (dst / "bomb.mcap.zstd").write_bytes(rle_zstd(inflate_to))
        info["relative_file_paths"] = ["bomb.mcap.zstd"]
        for f in info.get("files") or []:
            f["path"] = "bomb.mcap.zstd"
    meta_path.write_text(yaml.safe_dump(meta), encoding="utf-8")
    return dst
