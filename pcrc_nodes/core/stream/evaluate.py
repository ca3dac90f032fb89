"""Offline what-if evaluation (`pcrc evaluate`): logged signals in, the model's decisions out.

Input is a table with a time column ``t`` (s, increasing) and one column per raw signal the
case study names. The model runs on the tick grid ``t0 + k t_step`` from the first sample to
the last, each signal held at its latest sample at or before the tick.
"""

from __future__ import annotations

import csv
import math
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from pcrc_nodes.core.chain.arbiter import CONTROL_NAMES
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult, hold_on_grid
from pcrc_nodes.core.stream.ticks import hold_stream as ticks_hold_stream
from pcrc_nodes.errors import InputError

_NS = 1_000_000_000

__all__ = [
    "MAX_TICKS",
    "Samples",
    "check_tick_count",
    "evaluate_csv",
    "evaluate_samples",
    "hold_stream",
    "output_columns",
    "read_signals_csv",
    "result_rows",
    "tick_count",
    "write_results_csv",
]


@dataclass(frozen=True, slots=True)
class Samples:
    """Time-stamped signal samples: ``times[i]`` goes with ``rows[i]``."""

    times: Sequence[float]
    rows: Sequence[Mapping[str, float]]


#: the most ticks one evaluation may have (10 M ticks = 11.6 days at 0.1 s); checked before
#: anything is allocated
MAX_TICKS = 10_000_000

#: the csv module's default field limit; a longer field is an error, not a traceback
_FIELD_LIMIT = 128 * 1024


def tick_count(t0: float, t_end: float, t_step: float) -> int:
    """How many ticks the grid ``t0 + k t_step`` has from ``t0`` to ``t_end``."""
    return math.floor((t_end - t0) / t_step + 1e-9) + 1


def check_tick_count(
    t0: float, t_end: float, t_step: float, max_ticks: int = MAX_TICKS, where: str = ""
) -> int:
    """The tick count, or InputError when it is over ``max_ticks``, with a units hint."""
    span = t_end - t0
    n = tick_count(t0, t_end, t_step)
    if n > max_ticks:
        if span >= 1e8:
            hint = ": nanoseconds given as seconds? (t is in s)"
        elif span >= 1e5:
            hint = ": milliseconds given as seconds? (t is in s)"
        else:
            hint = ""
        raise InputError(
            f"{where}t spans {span:.6g} s = {n:.3g} ticks of {t_step:g} s, over the cap of"
            f" {max_ticks} (--max-ticks){hint}"
        )
    return n


def _csv_rows(p: Path, wanted: Sequence[str]) -> Iterator[tuple[float, dict[str, float]]]:
    """Validated ``(t, {signal: value})`` rows of the CSV at ``p``, streamed."""
    try:
        fh = p.open(newline="", encoding="utf-8-sig")  # tolerate a spreadsheet BOM
    except OSError as e:
        raise InputError(f"{p}: cannot read: {e.strerror}") from None
    with fh:
        reader = csv.reader(fh)
        try:
            try:
                header = [h.strip() for h in next(reader)]
            except StopIteration:
                raise InputError(f"{p}: empty file, expected a header with 't'") from None
            missing = [c for c in ["t", *wanted] if c not in header]
            if missing:
                raise InputError(
                    f"{p}: line 1: missing column(s) {', '.join(_short(m) for m in missing)}"
                    f" (the case study needs t, {', '.join(wanted)})"
                )
            index = {c: header.index(c) for c in ["t", *wanted]}
            last_t: float | None = None
            for raw in reader:
                line = reader.line_num
                if not raw or all(not cell.strip() for cell in raw):
                    continue
                values: dict[str, float] = {}
                for col, j in index.items():
                    cell = raw[j].strip() if j < len(raw) else ""
                    try:
                        v = float(cell)
                    except ValueError:
                        raise InputError(
                            f"{p}: line {line}, column {col!r}: {_short(cell)!r} is not a number"
                        ) from None
                    if not math.isfinite(v):
                        raise InputError(
                            f"{p}: line {line}, column {col!r}: {cell!r} is not finite"
                        )
                    values[col] = v
                t = values.pop("t")
                if last_t is not None and t <= last_t:
                    raise InputError(
                        f"{p}: line {line}, column 't': {t:g} does not increase"
                        f" (previous {last_t:g})"
                    )
                if last_t is not None and round(t * _NS) <= round(last_t * _NS):
                    # model time is integer ns: two times closer than that are one stamp
                    raise InputError(
                        f"{p}: line {line}, column 't': {t!r} is the same nanosecond as the"
                        f" previous {last_t!r} (times are resolved to 1 ns)"
                    )
                last_t = t
                yield t, values
        except csv.Error as e:
            raise InputError(f"{p}: line {reader.line_num}: not valid CSV: {e}") from None
        except UnicodeDecodeError:
            raise InputError(f"{p}: {_bad_utf8(p)}") from None


def _bad_utf8(p: Path) -> str:
    """Where the first non-UTF-8 byte of ``p`` is (the text reader decodes in blocks, so its
    own offset is not the file's)."""
    with p.open("rb") as fh:
        for line, raw in enumerate(fh, start=1):
            try:
                raw.decode("utf-8")
            except UnicodeDecodeError as e:
                return f"line {line}: not UTF-8 text (byte 0x{raw[e.start]:02x})"
    return "not UTF-8 text"


def _short(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def read_signals_csv(path: str | Path, signals: Iterable[str]) -> Samples:
    """Read the CSV at ``path``, keeping column ``t`` and ``signals``.

    Raises InputError naming the line and column of a missing column, a non-numeric or
    non-finite cell, or a time that does not increase.
    """
    p = Path(path)
    times: list[float] = []
    rows: list[dict[str, float]] = []
    for t, values in _csv_rows(p, sorted(set(signals))):
        times.append(t)
        rows.append(values)
    if not times:
        raise InputError(f"{p}: no data rows")
    return Samples(times, rows)


def hold_stream(
    samples: Iterable[tuple[float, Mapping[str, float]]], t_step: float
) -> Iterator[tuple[float, Mapping[str, float]]]:
    """:func:`~pcrc_nodes.core.model.pipeline.hold_on_grid` over a stream: the same ticks
    and held values (the one tick engine, :func:`pcrc_nodes.core.stream.ticks.hold_stream`), reading
    one sample at a time, so memory does not grow with the input."""
    stamped = ((round(t * _NS), row) for t, row in samples)
    for t_ns, row in ticks_hold_stream(stamped, round(t_step * _NS)):
        yield t_ns / _NS, row


def evaluate_csv(
    case: CaseStudy, path: str | Path, signals: Iterable[str], max_ticks: int = MAX_TICKS
) -> Iterator[TickResult]:
    """Stream the model over the CSV at ``path``: one pass checks every row and the tick count
    (against ``max_ticks``, before anything is allocated), a second one evaluates."""
    p = Path(path)
    wanted = sorted(set(signals))
    t0: float | None = None
    t_end = 0.0
    for t, _ in _csv_rows(p, wanted):
        if t0 is None:
            t0 = t
        t_end = t
    if t0 is None:
        raise InputError(f"{p}: no data rows")
    t_step = case.role_change.t_step
    check_tick_count(t0, t_end, t_step, max_ticks, f"{p}: ")
    pipe = Pipeline(case)
    for t, row in hold_stream(_csv_rows(p, wanted), t_step):
        yield pipe.step(t, row)


def evaluate_samples(case: CaseStudy, samples: Samples) -> list[TickResult]:
    """Run the case study's model over ``samples`` on its tick grid."""
    if samples.times:
        check_tick_count(samples.times[0], samples.times[-1], case.role_change.t_step)
    pipe = Pipeline(case)
    return [
        pipe.step(t, row)
        for t, row in hold_on_grid(samples.times, samples.rows, case.role_change.t_step)
    ]


def output_columns(case: CaseStudy) -> list[str]:
    """The columns of the evaluation output, in order."""
    return [
        "t",
        *(f"phi.{n}" for n in case.components),
        *CONTROL_NAMES,
        "authority",
    ]


def result_rows(results: Iterable[TickResult]) -> Iterable[list[str]]:
    """One output row (as text) per tick result."""
    for r in results:
        s = r.state
        yield [
            f"{r.t:.6f}",
            *(f"{v:.10g}" for v in r.phi.values()),
            *(
                f"{v:.10g}"
                for v in (
                    s.C,
                    s.C_bar,
                    s.C_dot_bar,
                    s.C_ddot_bar,
                    s.omega1,
                    s.omega2,
                    s.omega3,
                    s.Omega,
                )
            ),
            s.authority.value,
        ]


def write_results_csv(path: str | Path, case: CaseStudy, results: Iterable[TickResult]) -> int:
    """Write results atomically: a temporary file beside the target, renamed over it, so the
    file appears whole or not at all. A symlink is honoured (its target is written, the link
    stays). Returns the number of rows; InputError if the place cannot be written."""
    p = Path(path)
    target = Path(os.path.realpath(p))
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{p}: cannot write: {parent} is not a directory")
            break
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    except OSError as e:
        raise InputError(f"{p}: cannot write: {e.strerror}") from None
    n = 0
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(output_columns(case))
            for row in result_rows(results):
                w.writerow(row)
                n += 1
        try:
            mode = stat.S_IMODE(target.stat().st_mode)
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        Path(tmp).chmod(mode)
        Path(tmp).replace(target)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"{p}: cannot write: {e.strerror}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return n
