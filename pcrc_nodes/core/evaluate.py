"""Offline what-if evaluation (`pcrc evaluate`): logged signals in, the model's decisions out.

Input is a table with a time column ``t`` (s, increasing) and one column per raw signal the
case study names. The model runs on the tick grid ``t0 + k t_step`` from the first sample to
the last, each signal held at its latest sample at or before the tick.
"""

from __future__ import annotations

import csv
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.pipeline import Pipeline, TickResult, hold_on_grid
from pcrc_nodes.errors import InputError

__all__ = [
    "Samples",
    "evaluate_samples",
    "output_columns",
    "read_signals_csv",
    "result_rows",
    "write_results_csv",
]


@dataclass(frozen=True, slots=True)
class Samples:
    """Time-stamped signal samples: ``times[i]`` goes with ``rows[i]``."""

    times: Sequence[float]
    rows: Sequence[Mapping[str, float]]


def read_signals_csv(path: str | Path, signals: Iterable[str]) -> Samples:
    """Read the CSV at ``path``, keeping column ``t`` and ``signals``.

    Raises InputError naming the line and column of a missing column, a non-numeric or
    non-finite cell, or a time that does not increase.
    """
    p = Path(path)
    wanted = sorted(set(signals))
    try:
        fh = p.open(newline="", encoding="utf-8-sig")  # tolerate a spreadsheet BOM
    except OSError as e:
        raise InputError(f"{p}: cannot read: {e.strerror}") from None
    with fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise InputError(f"{p}: empty file, expected a header with 't'") from None
        missing = [c for c in ["t", *wanted] if c not in header]
        if missing:
            raise InputError(
                f"{p}: line 1: missing column(s) {', '.join(missing)}"
                f" (the case study needs t, {', '.join(wanted)})"
            )
        index = {c: header.index(c) for c in ["t", *wanted]}
        times: list[float] = []
        rows: list[dict[str, float]] = []
        for line, raw in enumerate(reader, start=2):
            if not raw or all(not cell.strip() for cell in raw):
                continue
            values: dict[str, float] = {}
            for col, j in index.items():
                cell = raw[j].strip() if j < len(raw) else ""
                try:
                    v = float(cell)
                except ValueError:
                    raise InputError(
                        f"{p}: line {line}, column {col!r}: {cell!r} is not a number"
                    ) from None
                if not math.isfinite(v):
                    raise InputError(f"{p}: line {line}, column {col!r}: {cell!r} is not finite")
                values[col] = v
            t = values.pop("t")
            if times and t <= times[-1]:
                raise InputError(
                    f"{p}: line {line}, column 't': {t:g} does not increase"
                    f" (previous {times[-1]:g})"
                )
            times.append(t)
            rows.append(values)
    if not times:
        raise InputError(f"{p}: no data rows")
    return Samples(times, rows)


def evaluate_samples(case: CaseStudy, samples: Samples) -> list[TickResult]:
    """Run the case study's model over ``samples`` on its tick grid."""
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
        "C",
        "C_bar",
        "C_dot_bar",
        "C_ddot_bar",
        "omega1",
        "omega2",
        "omega3",
        "Omega",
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


def write_results_csv(path: str | Path, case: CaseStudy, results: Sequence[TickResult]) -> None:
    """Write results atomically: the file appears whole or not at all."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", dir=p.parent)
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(output_columns(case))
            w.writerows(result_rows(results))
        Path(tmp).replace(p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
