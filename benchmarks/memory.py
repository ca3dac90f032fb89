"""Memory of `pcrc evaluate` against the size of its input CSV: the evaluation streams its rows
(two passes, one sample of look-ahead), so the peak RSS should not grow with the input. Each
size runs as its own process (``os.wait4`` gives that process's own peak RSS) under a
deadline; a tiny input gives the baseline (interpreter, numpy, pydantic)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "memory"
GOAL_X = 4.0  # peak RSS growth over the baseline at most 4x the input size
_ROOT = Path(__file__).resolve().parents[1]
_C4 = _ROOT / "config" / "anbot_role_change.yaml"
_CLI = "import sys; from pcrc_nodes.cli.main import main; sys.exit(main())"


def _csv(path: Path, rows: int) -> int:
    """A C4 input with ``rows`` samples 0.05 s apart (path error drifting); its size."""
    with path.open("w", encoding="utf-8") as fh:
        fh.write("t,path_error,bm,bb\n")
        for i in range(rows):
            fh.write(f"{i * 0.05:.3f},{0.001 * (i % 97):.4f},1,{int(i % 400 > 10)}\n")
    return path.stat().st_size


def _peak_rss(src: Path, out: Path, deadline_s: float) -> tuple[int, float, int]:
    """(peak RSS bytes, seconds, exit status) of one `pcrc evaluate` process."""
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-c", _CLI, "evaluate", str(_C4), str(src), "-o", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return usage.ru_maxrss * 1024, time.monotonic() - t0, proc.returncode
        if time.monotonic() - t0 > deadline_s:
            proc.kill()
            proc.wait()
            raise TimeoutError(f"pcrc evaluate of {src.stat().st_size} bytes over {deadline_s} s")
        time.sleep(0.05)


def run(level: Level, command: str) -> list[Row]:
    """One row per input size: peak RSS, its growth over the baseline, per input byte."""
    sizes = pick(level, [20_000], [200_000], [200_000, 2_000_000])
    deadline = pick(level, 60.0, 120.0, 600.0)
    out: list[Row] = []
    with tempfile.TemporaryDirectory(prefix="pcrc_bench_memory_") as tmp:
        d = Path(tmp)
        _csv(d / "tiny.csv", 20)
        base, _, code = _peak_rss(d / "tiny.csv", d / "tiny_out.csv", deadline)
        if code != 0:
            raise RuntimeError(f"baseline evaluate exited {code}")
        for rows in sizes:
            src = d / f"in_{rows}.csv"
            size = _csv(src, rows)
            peak, secs, code = _peak_rss(src, d / "out.csv", deadline)
            if code != 0:
                raise RuntimeError(f"evaluate of {rows} rows exited {code}")
            growth = max(0, peak - base)
            ratio = growth / size
            out.append(
                Row(
                    name=f"evaluate memory {rows} rows",
                    values={
                        "input_MB": size / 1e6,
                        "peak_rss_MB": peak / 1e6,
                        "baseline_rss_MB": base / 1e6,
                        "growth_x_input": ratio,
                        "peak_x_input": peak / size,
                        "seconds": secs,
                    },
                    unit="x input size",
                    goal=f"growth <= {GOAL_X:g}x input",
                    met=ratio <= GOAL_X,
                    command=command,
                    note="peak RSS of its own process (wait4) minus a 20-row run's; the probe"
                    " measured 842 MB for a 36 MB CSV before streaming",
                )
            )
    return out
