"""The shared-control study as a benchmark stage: switch, switch with dwell, blend and scale on
the closed-loop UR-10 with a simulated operator, in process on the ROS-free cores (no DDS:
deterministic, the same seeds give the same rows). Rows: one per mode, plus which mode has the
lowest mean of each metric. Full level: 8 seeded exp2 sessions per mode; the page itself is
``pcrc study -o DIR``."""

from __future__ import annotations

from benchmarks.table import Level, Row, pick

__all__ = ["run"]

NAME = "study"
_SHOWN = ("path_rms", "path_max", "back_mean", "acc_peak", "jerk_peak", "changes", "fight_mean")


def run(level: Level, command: str) -> list[Row]:
    """Every mode over the level's seeds."""
    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.core.sim.study import run_study, summarise
    from pcrc_nodes.launch.cell import ROOT
    from pcrc_nodes.report.study import winners

    seeds = pick(level, 1, 2, 8)
    case = load_case_study(ROOT / "config" / "anbot_closed_loop.yaml")
    results = run_study(case, range(seeds))
    s = summarise(results)
    rows = [
        Row(
            name=f"study {mode} ({seeds} seeds, simulated operator)",
            values={k: s[mode][k][0] for k in _SHOWN},
            unit="m, s, rad/s^2, rad/s^3, count, N",
            goal="context: the study's means (simulated operator)",
            met=None,
            command=command,
        )
        for mode in s
    ]
    win = winners(results)
    modes = list(s)
    rows.append(
        Row(
            name="study lowest mean per metric (mode index: "
            + ", ".join(f"{i} {m}" for i, m in enumerate(modes))
            + ")",
            values={k: float(modes.index(m)) for k, m in win.items()},
            unit="mode index",
            goal="context",
            met=None,
            command=command,
        )
    )
    return rows
