"""The shipped recordings in ``bags/``: record them through the live graph, replay and check."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from pcrc_nodes import cell_kinds
from pcrc_nodes.bags.expect import (
    CheckResult,
    check,
    expectations,
    load_expectations,
    write_expectations,
)
from pcrc_nodes.bags.io.compress import compress_bag
from pcrc_nodes.bags.live import SCENARIO_CELLS, SCENARIO_MODES, LiveResult, run_live
from pcrc_nodes.bags.reader import BagContents, read_bag
from pcrc_nodes.bags.replay import replay
from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.pipeline import TickResult
from pcrc_nodes.launch.cell import ROOT, load_cell, resolve
from pcrc_nodes.resources import bags_dir

__all__ = [
    "BAGS",
    "CheckResult",
    "case_for",
    "check_bag",
    "check_chain_bag",
    "live_agreement",
    "record_chain_scenario",
    "record_scenario",
    "shipped_keys",
]

#: The shipped bags: the repository's bags/ (too large for the wheel; None-safe outside a checkout)
BAGS = bags_dir() or ROOT / "bags"
_NS = 1_000_000_000


def case_for(key: str) -> CaseStudy:
    """The case study a scenario's cell runs."""
    cell, path = load_cell(SCENARIO_CELLS[key][0])
    return load_case_study(resolve(cell.case_study, path.parent))


def live_agreement(bag: BagContents, results: list[TickResult]) -> tuple[int, float]:
    """(ticks compared, largest |Omega difference|) between the live decisions recorded in the
    bag and an in-process replay."""
    live = {}
    for m in bag.outputs.get("pcrc/control_value", []):
        stamp = int(m.header.stamp.sec) * _NS + int(m.header.stamp.nanosec)
        live[stamp] = dict(zip(m.name, m.position, strict=True))
    diffs = [
        abs(live[k]["Omega"] - r.state.Omega) for r in results if (k := round(r.t * _NS)) in live
    ]
    return len(diffs), max(diffs, default=float("nan"))


def record_scenario(
    key: str, *, rate: float = 2.0, seed: int = 0, out: Path = BAGS
) -> tuple[Path, LiveResult]:
    """Record scenario ``key`` live into ``out/<key>`` (compressed MCAP) with its expectations
    beside it, through its cell kind's recorder (`pcrc_nodes.cell_kinds`): a role-change scenario
    by `record_chain_scenario`, a Jexo one through its own cell and simulator (at its own
    rate)."""
    kind = cell_kinds.for_scenario(key)
    if kind is None:
        raise KeyError(
            f"unknown scenario {key!r}; shipped: {', '.join(cell_kinds.scenario_keys())}"
        )
    recorded: tuple[Path, LiveResult] = kind.part("record")(key, out, rate, seed)
    return recorded


def record_chain_scenario(
    key: str, out: Path = BAGS, rate: float = 2.0, seed: int = 0
) -> tuple[Path, LiveResult]:
    """Record role-change scenario ``key`` (`pcrc_nodes.cell_kinds.ROLE_CHANGE`); refuses to write
    its expectations if the live run and the in-process replay disagree."""
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f"pcrc-{key}-"))
    live = run_live(key, bag=tmp / "raw", logs=tmp / "logs", rate=rate, seed=seed)
    staged = tmp / key
    compress_bag(tmp / "raw", staged)
    bag = read_bag(staged)
    case = case_for(key)
    results = replay(bag, case)
    n, worst = live_agreement(bag, results)
    if n < 0.9 * len(results) or not worst <= 1e-6:
        raise RuntimeError(
            f"{key}: live and in-process disagree ({n} of {len(results)} ticks compared,"
            f" max |dOmega| = {worst}); bags/ left as it was; node logs in {tmp / 'logs'}"
        )
    cell_name, sim_cell, scenario = SCENARIO_CELLS[key]
    mode = SCENARIO_MODES.get(key)
    data = expectations(
        results,
        scenario=key,
        cell=cell_name,
        simulator=f"{sim_cell}/{scenario}" + (f" ({mode})" if mode else ""),
        seed=seed,
        case_study=f"config/{Path(case.name).name}.yaml",
        live_ticks_compared=n,
    )
    dst = out / key  # only now replace the shipped bag and its expectations, together
    shutil.rmtree(dst, ignore_errors=True)
    shutil.move(str(staged), dst)
    write_expectations(out / f"{key}.expect.yaml", data)
    shutil.rmtree(tmp, ignore_errors=True)
    return dst, live


def check_bag(key: str, bags: Path = BAGS) -> CheckResult:
    """Replay ``bags/<key>`` in process and compare with its expectations, through its cell
    kind's check (`pcrc_nodes.cell_kinds`; a key of no kind is taken as a role-change bag)."""
    kind = cell_kinds.for_scenario(key) or cell_kinds.default()
    result: CheckResult = kind.part("check")(key, bags)
    return result


def check_chain_bag(key: str, bags: Path = BAGS) -> CheckResult:
    """A role-change bag's replay against its expectations, exactly."""
    import time

    t0 = time.perf_counter()
    expected = load_expectations(bags / f"{key}.expect.yaml")
    case = load_case_study(ROOT / expected["case_study"])
    results = replay(read_bag(bags / key, outputs=False), case)
    problems = check(results, expected, slack_ticks=0)
    return CheckResult(
        key,
        len(results),
        results[-1].t - results[0].t if results else 0.0,
        time.perf_counter() - t0,
        problems,
    )


def shipped_keys(bags: Path = BAGS) -> list[str]:
    """Every scenario of every cell kind with a bag and expectations in ``bags``."""
    return [k for k in cell_kinds.scenario_keys() if (bags / f"{k}.expect.yaml").exists()]
