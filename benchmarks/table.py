"""The benchmark table: one row per figure, printed with rich and written as JSON."""

from __future__ import annotations

import json
import platform
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

__all__ = ["Level", "Row", "Table", "fmt_value", "machine", "percentiles", "pick"]

_T = TypeVar("_T")


@dataclass
class Row:
    """One measured figure: its values, unit, goal, whether the goal is met, and the command."""

    name: str
    values: dict[str, float]
    unit: str
    goal: str
    met: bool | None  # None: no goal for this row (context figure)
    command: str
    note: str = ""

    def cells(self) -> list[str]:
        """The row as printed strings."""
        vals = ", ".join(f"{k} {fmt_value(v)}" for k, v in self.values.items())
        met = "-" if self.met is None else ("yes" if self.met else "NO")
        return [self.name, vals, self.unit, self.goal, met]


def fmt_value(v: float) -> str:
    """A value in a table cell: plain in [0.01, 1e5), else in exponent form; nan as "nan"."""
    if v != v:
        return "nan"
    a = abs(v)
    if a == 0 or 0.01 <= a < 1e5:
        return f"{v:.3g}" if a < 100 else f"{v:.0f}"
    return f"{v:.2e}"


@dataclass
class Table:
    """Rows of a run, with the run's command and the machine it ran on."""

    command: str
    rows: list[Row] = field(default_factory=list)
    notes: dict[str, Any] = field(default_factory=dict)
    started: str = field(default_factory=lambda: time.strftime("%Y-%m-%d %H:%M:%S %Z"))

    def add(self, rows: Iterable[Row]) -> None:
        """Append ``rows``."""
        self.rows.extend(rows)

    def render(self) -> Any:
        """A rich Table of the rows."""
        from rich.table import Table as RichTable

        t = RichTable(title=f"pcrc benchmarks ({self.started}; {machine()['description']})")
        for col in ("name", "values", "unit", "goal", "met"):
            t.add_column(col, overflow="fold")
        for r in self.rows:
            t.add_row(*r.cells(), style=None if r.met is not False else "red")
        return t

    def markdown(self) -> str:
        """The rows as one Markdown table."""
        lines = ["| name | values | unit | goal | met |", "|---|---|---|---|---|"]
        lines += ["| " + " | ".join(r.cells()) + " |" for r in self.rows]
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """Everything, JSON-ready."""
        return {
            "command": self.command,
            "started": self.started,
            "machine": machine(),
            "rows": [asdict(r) for r in self.rows],
            "notes": self.notes,
        }

    def write(self, path: Path) -> None:
        """Write the JSON to ``path`` (parents made)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=2, default=str) + "\n", encoding="utf-8")


def machine() -> dict[str, str]:
    """What the numbers were measured on."""
    import os

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    n = os.cpu_count() or 0
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return {
        "description": f"{n} cores, {cpu}, Python {platform.python_version()}",
        "cpu": cpu,
        "cores": str(n),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "loadavg": load,
    }


def percentiles(
    samples: Sequence[float] | NDArray[np.float64], qs: Sequence[float] = (50, 99)
) -> list[float]:
    """Percentiles of ``samples`` (nan when empty)."""
    import numpy as np

    if not len(samples):
        return [float("nan")] * len(qs)
    return [float(v) for v in np.percentile(np.asarray(samples, dtype=float), qs)]


class Level(Enum):
    """How big a run is: the smoke test's tiny one, ``--quick``, or the full one."""

    SMOKE = "smoke"
    QUICK = "quick"
    FULL = "full"


def pick(level: Level, smoke: _T, quick: _T, full: _T) -> _T:
    """The setting for ``level``."""
    return {Level.SMOKE: smoke, Level.QUICK: quick, Level.FULL: full}[level]
