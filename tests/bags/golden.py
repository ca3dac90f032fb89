"""Digests of what every shipped bag gives today: the samples read from it, the signals and
decisions of its replay, the CSV of `pcrc evaluate` with every case study that can read it, and
for the Jexo bags the assist node's inputs and decisions (``tests/bags/golden.json``), and what the
view, the report and grip extract read (``golden_io.json``, ``--io``). They were
written once from the code before the replay pipeline was rebuilt (issue 23); the rebuild must
reproduce them bit for bit.

Regenerate (only for a deliberate change of outputs, said so in the commit):
``.venv/bin/python -m tests.bags.golden --write``.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = Path(__file__).with_name("golden.json")
#: the other readers of a bag (view, report, export, grip extract), written the same way
GOLDEN_IO = Path(__file__).with_name("golden_io.json")
BAGS = ROOT / "bags"
#: the case studies `pcrc evaluate` is run with over every non-Jexo bag (a bag whose signals a
#: config does not have gives its one error line, digested too)
CONFIGS = sorted(
    p.name
    for p in (ROOT / "config").glob("*.yaml")
    if p.name not in ("jexo_assist.yaml", "grip.yaml")  # parameter files, not case studies
)


def _canon(x: Any) -> Any:
    """A JSON-able, exact rendering of ``x`` (floats by repr, arrays with dtype and shape)."""
    if isinstance(x, np.ndarray):
        if x.dtype == object:
            return ["ndarray-object", [_canon(v) for v in x.tolist()]]
        return ["ndarray", str(x.dtype), list(x.shape), hashlib.sha256(x.tobytes()).hexdigest()]
    if isinstance(x, float | np.floating):
        return repr(float(x))
    if isinstance(x, bool | np.bool_):
        return bool(x)
    if isinstance(x, int | np.integer):
        return int(x)
    if isinstance(x, str) or x is None:
        return x
    if isinstance(x, dict):
        # sorted: some dicts are filled from sets, whose order changes from run to run
        return [[str(k), _canon(x[k])] for k in sorted(x, key=str)]
    if isinstance(x, Iterable):
        return [_canon(v) for v in x]
    if hasattr(x, "value"):  # an Enum
        return _canon(x.value)
    if hasattr(x, "__dataclass_fields__"):
        return {k: _canon(getattr(x, k)) for k in x.__dataclass_fields__}
    return repr(x)


def digest(x: Any) -> str:
    """sha256 of the canonical rendering of ``x``."""
    text = json.dumps(_canon(x), sort_keys=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _samples(bag: Any) -> Any:
    """The driver samples per stream, in order, each stream as (stamps, fields)."""
    out = {}
    for stream, samples in bag.driver.items():
        out[stream] = [(int(s), {k: f[k] for k in sorted(f)}) for s, f in samples]
    return out


def _evaluate(config: Path, bag: Path, tmp: Path) -> str:
    """The CSV `pcrc evaluate` writes (digest), its stdout and the first stderr line (or the
    one error line with its exit code)."""
    from pcrc_nodes.cli.main import main

    out = tmp / "out.csv"
    out.unlink(missing_ok=True)
    so, se = io.StringIO(), io.StringIO()
    code: object = 0
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        try:
            main(["evaluate", str(config), str(bag), "-o", str(out)])
        except SystemExit as e:
            code = e.code
    csv = out.read_bytes() if out.exists() else b""
    text = so.getvalue().replace(str(ROOT), "<root>").replace(str(tmp), "<tmp>")
    err = se.getvalue().replace(str(ROOT), "<root>").replace(str(tmp), "<tmp>")
    return digest([code, hashlib.sha256(csv).hexdigest(), text, err])


def compute(keys: list[str] | None = None) -> dict[str, dict[str, str]]:
    """Every digest, per shipped bag."""
    import tempfile

    from pcrc_nodes.bags import jexo
    from pcrc_nodes.bags.reader import read_bag
    from pcrc_nodes.bags.replay import replay_signals
    from pcrc_nodes.bags.scenarios import case_for, shipped_keys
    from pcrc_nodes.core.model.pipeline import Pipeline

    result: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        for key in keys or shipped_keys():
            path = BAGS / key
            d: dict[str, str] = {}
            if key in jexo.JEXO_SCENARIOS:
                for decoder in ("fast", "full"):
                    inputs = jexo.read_inputs(path, decoder=decoder)
                    d[f"inputs.{decoder}"] = digest([inputs.events, inputs.rejected])
                d["series"] = digest(jexo.replay_series(path))
                d["recorded"] = digest(jexo.recorded_changes(path))
            else:
                for decoder in ("fast", "full"):
                    bag = read_bag(path, decoder=decoder)
                    d[f"bag.{decoder}"] = digest(
                        [
                            bag.namespace,
                            bag.duration_ns,
                            bag.message_count,
                            bag.rejected,
                            bag.invalid,
                            _samples(bag),
                            {k: len(v) for k, v in bag.outputs.items()},
                        ]
                    )
                bag = read_bag(path, outputs=False)
                case = case_for(key)
                times, rows = replay_signals(bag, case)
                d["signals"] = digest([times, rows])
                pipe = Pipeline(case)
                d["decisions"] = digest(
                    [pipe.step(t, row) for t, row in zip(times, rows, strict=True)]
                )
                for config in CONFIGS:
                    d[f"evaluate.{config}"] = _evaluate(ROOT / "config" / config, path, tmp)
            result[key] = d
    return result


def _read_frames(path: Path) -> Any:
    try:
        from pcrc_nodes.bags.grip import read_frames
    except ImportError:  # the code before issue 23
        from pcrc_nodes.core.grip.extract import read_frames  # type: ignore[attr-defined,no-redef]
    try:
        return read_frames(path)
    except Exception as e:  # the one error line is part of the outcome
        return [type(e).__name__, str(e).replace(str(ROOT), "<root>")]


def compute_io(keys: list[str] | None = None) -> dict[str, dict[str, str]]:
    """Digests of what the view (its panels' series and the exported MCAP), the report's
    command track and grip extract read from every shipped bag."""
    import tempfile

    from pcrc_nodes.bags import jexo
    from pcrc_nodes.bags.scenarios import shipped_keys
    from pcrc_nodes.report.commands import command_track
    from pcrc_nodes.view.export import export_bag
    from pcrc_nodes.view.render import read_jexo_view, read_view

    result: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        for key in keys or shipped_keys():
            path = BAGS / key
            d: dict[str, str] = {}
            is_jexo = key in jexo.JEXO_SCENARIOS
            d["view"] = digest(read_jexo_view(path) if is_jexo else read_view(path))
            d["commands"] = digest(command_track(path))
            out = tmp / f"{key}.mcap"
            ex = export_bag(path, out, namespace="/jexo" if is_jexo else "/anbot")
            d["export"] = digest([ex.copied, ex.transforms, ex.scenes, ex.rejected])
            d["export.bytes"] = hashlib.sha256(out.read_bytes()).hexdigest()
            d["frames"] = digest(_read_frames(path))
            result[key] = d
    return result


def main(argv: list[str] | None = None) -> int:
    """Write (``--write``) or compare the digests."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--io", action="store_true", help="the view/report/export/grip digests")
    args = ap.parse_args(argv)
    got = compute_io() if args.io else compute()
    path = GOLDEN_IO if args.io else GOLDEN
    if args.write:
        path.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        print(f"wrote {path} ({len(got)} bags)")
        return 0
    want = json.loads(path.read_text(encoding="utf-8"))
    bad = [f"{k}.{n}" for k in want for n in want[k] if got.get(k, {}).get(n) != want[k][n]]
    print("\n".join(bad) or "all equal")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
