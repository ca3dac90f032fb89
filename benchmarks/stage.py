"""One benchmark stage in a process of its own: ``python -m benchmarks.stage NAME MODULE
LEVEL COMMAND RESULT`` runs ``MODULE.run`` and writes its rows and notes to the JSON file
``RESULT``. The runner starts it with a deadline and kills it (and every process it started)
when the deadline passes, so one stage that hangs in DDS teardown cannot hang ``make bench``."""

from __future__ import annotations

import importlib
import json
import os
import sys
import traceback
from dataclasses import asdict
from pathlib import Path
from typing import Any

from benchmarks.table import Level, Row

__all__ = ["main"]


def run_stage(module: str, name: str, level: Level, command: str) -> dict[str, Any]:
    """Rows and notes of one stage, or one failed row with the traceback in the notes."""
    notes: dict[str, Any] = {}
    try:
        mod = importlib.import_module(module)
        if name == "replay":
            rows: list[Row] = mod.run(level, command, notes)
        else:
            rows = mod.run(level, command)
    except Exception as e:  # one benchmark's failure is a row
        rows = [
            Row(
                name=name,
                values={},
                unit="",
                goal="runs",
                met=False,
                command=command,
                note=f"error: {e!r}",
            )
        ]
        notes[f"{name}_traceback"] = traceback.format_exc()
    return {"rows": [asdict(r) for r in rows], "notes": notes}


def main(argv: list[str]) -> None:
    """Run the stage, write the result, and leave at once (``os._exit``): interpreter teardown
    of rclpy and DDS is not part of any measurement and must not be able to block."""
    name, module, level, command, result = argv
    out = run_stage(module, name, Level(level), command)
    Path(result).write_text(json.dumps(out, default=str), encoding="utf-8")
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    main(sys.argv[1:])
