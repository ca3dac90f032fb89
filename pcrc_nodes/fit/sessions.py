"""Sessions of a study: a bag or a signal CSV, its signals extracted once on the tick grid and
cached, so a fitting trial reruns only the model chain (:func:`pcrc_nodes.core.fit.chain.run_chain`).

:func:`extract` is the one place that reaches the replay and evaluation code: a bag goes through
the cell's extractors onto the live tick grid (:func:`pcrc_nodes.bags.replay.replay_signals`),
a CSV through the evaluator's reader onto its grid (:func:`pcrc_nodes.core.stream.evaluate.read_signals_csv`
and :func:`pcrc_nodes.core.model.pipeline.hold_on_grid`): the same ticks and held values
`pcrc evaluate` gives.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pcrc_nodes.core.fit.chain import Signals
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.pipeline import Pipeline, hold_on_grid
from pcrc_nodes.core.stream.evaluate import check_tick_count, read_signals_csv
from pcrc_nodes.errors import InputError

__all__ = [
    "CACHE_VERSION",
    "Session",
    "cached_signals",
    "extract",
    "find_sessions",
    "is_bag",
    "load_sessions",
    "signal_names",
]

#: bumped whenever extraction changes what it returns (invalidates every cache entry)
CACHE_VERSION = 1


@dataclass(frozen=True, slots=True)
class Session:
    """One recorded session: where it is and its signals on the tick grid."""

    path: Path
    signals: Signals

    @property
    def name(self) -> str:
        """The file or directory name (bag directories have no suffix)."""
        return self.path.name


def is_bag(path: Path) -> bool:
    """A rosbag2 bag (a directory, or an .mcap / .db3 file); else a signal CSV."""
    return path.is_dir() or path.suffix in (".mcap", ".db3")


def signal_names(case: CaseStudy) -> list[str]:
    """The raw signals the case study's model reads, sorted."""
    return sorted(Pipeline(case).signals)


def extract(path: Path, case: CaseStudy) -> Signals:
    """The case study's signals of the session at ``path`` on its tick grid (InputError when
    the session is missing, unreadable or gives no tick)."""
    if not path.exists():
        raise InputError(f"{path}: session not found (expected a bag directory or a signal CSV)")
    t_step = case.role_change.t_step
    names = signal_names(case)
    if is_bag(path):
        from pcrc_nodes.bags.reader import read_bag
        from pcrc_nodes.bags.replay import replay_signals
        from pcrc_nodes.cli.evaluate import bag_path

        contents = read_bag(bag_path(path))
        check_tick_count(0.0, contents.duration_ns / 1e9, t_step, where=f"{path}: ")
        times, rows = replay_signals(contents, case)
    else:
        samples = read_signals_csv(path, names)
        check_tick_count(samples.times[0], samples.times[-1], t_step, where=f"{path}: ")
        grid = list(hold_on_grid(samples.times, samples.rows, t_step))
        times = [t for t, _ in grid]
        rows = [dict(r) for _, r in grid]
    if not times:
        raise InputError(f"{path}: no tick has every signal of case study {case.name!r}")
    values = {n: np.fromiter((r[n] for r in rows), dtype=float, count=len(rows)) for n in names}
    return Signals(np.asarray(times, dtype=float), values)


def _key(path: Path, case: CaseStudy) -> str:
    """What the extracted signals depend on: the file(s), the signal names and the grid."""
    files = sorted(p for p in path.iterdir() if p.is_file()) if path.is_dir() else [path]
    stats = []
    for f in files:
        st = f.stat()
        stats.append([str(f.resolve()), st.st_size, st.st_mtime_ns])
    blob = json.dumps(
        [CACHE_VERSION, stats, signal_names(case), case.role_change.t_step], sort_keys=True
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def cached_signals(path: Path, case: CaseStudy, cache_dir: Path | None) -> Signals:
    """:func:`extract`, read from ``cache_dir`` (.npz per session and grid) when extracted
    before; ``None``: no cache."""
    if cache_dir is None:
        return extract(path, case)
    if not path.exists():
        raise InputError(f"{path}: session not found (expected a bag directory or a signal CSV)")
    f = cache_dir / f"{path.name}.{_key(path, case)}.npz"
    if f.is_file():
        try:
            with np.load(f) as z:
                names = [str(n) for n in z["names"]]
                return Signals(z["times"], {n: z[f"s_{n}"] for n in names})
        except (OSError, KeyError, ValueError):
            pass  # a damaged entry is extracted again
    sig = extract(path, case)
    cache_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{f.name}.", suffix=".npz", dir=cache_dir)
    os.close(fd)
    arrays = {f"s_{n}": v for n, v in sig.values.items()}
    np.savez(tmp, times=sig.times, names=np.array(list(sig.values)), **arrays)  # type: ignore[arg-type]
    Path(tmp).replace(f)
    return sig


def find_sessions(spec: Sequence[Path]) -> list[Path]:
    """The sessions named by ``--sessions``: a directory of sessions (bag directories,
    .mcap/.db3 bags and .csv files in it, sorted), a bag directory itself, a list file (one
    path a line, relative to the file, ``#`` comments) or session paths. InputError for a
    session that does not exist."""
    out: list[Path] = []
    for p in spec:
        if not p.exists():
            raise InputError(f"--sessions {p}: not found")
        if p.is_dir() and not (p / "metadata.yaml").is_file():
            found = sorted(
                q
                for q in p.iterdir()
                if (q.is_dir() and (q / "metadata.yaml").is_file()) or q.suffix in (".csv", ".mcap")
            )
            if not found:
                raise InputError(f"--sessions {p}: no bag or .csv session in this directory")
            out += found
        elif p.is_file() and p.suffix in (".txt", ".list"):
            out += _list_file(p)
        else:
            out.append(p)
    return list(dict.fromkeys(out))


def _list_file(p: Path) -> list[Path]:
    out: list[Path] = []
    for i, raw in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        q = Path(line)
        q = q if q.is_absolute() else p.parent / q
        if not q.exists():
            raise InputError(f"{p}: line {i}: session {line!r} not found")
        out.append(q)
    if not out:
        raise InputError(f"{p}: lists no session")
    return out


def load_sessions(paths: Iterable[Path], case: CaseStudy, cache_dir: Path | None) -> list[Session]:
    """Every session's cached signals, in order."""
    return [Session(p, cached_signals(p, case, cache_dir)) for p in paths]
