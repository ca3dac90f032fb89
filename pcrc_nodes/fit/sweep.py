"""What-if grids over case-study parameters (`pcrc sweep`): per grid point and session, the time
under robot control, the number of role changes, the minimum confidence and (with labels) the
agreement; pooled over sessions; as CSV tables and heatmaps."""

from __future__ import annotations

import csv
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pcrc_nodes.core.fit.space import Parameter, SearchSpace, apply, check_space
from pcrc_nodes.core.fit.trial import Outcome
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.errors import ConfigError, InputError
from pcrc_nodes.fit.engine import Engine

__all__ = [
    "MAX_POINTS",
    "Axis",
    "GridPoint",
    "axes_of",
    "parse_param",
    "pooled_metrics",
    "run_sweep",
    "write_sweep",
]

#: the most grid points one sweep may have
MAX_POINTS = 10_000


@dataclass(frozen=True, slots=True)
class Axis:
    """One swept parameter: its path and values."""

    path: str
    values: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class GridPoint:
    """One grid point: its values and each session's outcome (None: the schema rejected it)."""

    values: tuple[float, ...]
    outcomes: list[Outcome] | None
    rejected: str = ""


def parse_param(text: str) -> tuple[str, Parameter, int]:
    """``NAME=LO:HI:N`` or ``NAME=LO:HI:N:log`` (InputError in one line otherwise)."""
    name, eq, spec = text.partition("=")
    parts = spec.split(":")
    if not eq or len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
        raise InputError(f"--param {text!r}: expected NAME=LO:HI:N or NAME=LO:HI:N:log")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"--param {text!r}: LO and HI must be numbers, N an integer") from None
    if n < 2:
        raise InputError(f"--param {text!r}: N must be at least 2")
    try:
        p = Parameter(low=lo, high=hi, log=len(parts) == 4)
    except ValueError as e:
        why = str(e).splitlines()[-1].strip()
        raise InputError(f"--param {text!r}: {why}") from None
    return name.strip(), p, n


def axes_of(params: Sequence[str], case: CaseStudy) -> list[Axis]:
    """The axes of ``--param`` options, checked against the schema like a search space."""
    parsed = [parse_param(t) for t in params]
    names = [n for n, _, _ in parsed]
    if len(set(names)) != len(names):
        raise InputError("--param: a parameter is named twice")
    space = SearchSpace(parameters={n: p for n, p, _ in parsed})
    check_space(space, case, "--param")
    out = []
    for n, p, k in parsed:
        vals = np.geomspace(p.low, p.high, k) if p.log else np.linspace(p.low, p.high, k)
        out.append(Axis(n, tuple(float(v) for v in vals)))
    total = int(np.prod([len(a.values) for a in out]))
    if total > MAX_POINTS:
        raise InputError(f"--param: {total} grid points, at most {MAX_POINTS}")
    return out


def run_sweep(
    engine: Engine, case: CaseStudy, axes: Sequence[Axis], sessions: int, on_point: object = None
) -> list[GridPoint]:
    """Every grid point over every session."""
    out = []
    for values in itertools.product(*(a.values for a in axes)):
        try:
            cand = apply(case, dict(zip((a.path for a in axes), values, strict=True)))
        except ConfigError as e:
            out.append(GridPoint(values, None, str(e).splitlines()[0].split(": ", 1)[-1]))
        else:
            out.append(GridPoint(values, engine.run(cand, list(range(sessions)))))
        if callable(on_point):
            on_point()
    return out


def pooled_metrics(outs: list[Outcome]) -> dict[str, float]:
    dur = sum(o.duration for o in outs)
    agree = [o.agreement.score for o in outs if o.agreement is not None]
    return {
        "robot_share": sum(o.robot_time for o in outs) / dur if dur > 0 else 0.0,
        "changes_per_session": float(np.mean([o.changes for o in outs])),
        "min_confidence": min(o.min_confidence for o in outs),
        **({"agreement": float(np.mean(agree))} if agree else {}),
    }


def write_sweep(
    out: Path, axes: Sequence[Axis], points: Sequence[GridPoint], names: Sequence[str]
) -> list[Path]:
    """sessions.csv (per point and session), pooled.csv (per point) and heatmaps (two axes) or
    line plots (one axis) of the pooled metrics; returns the files written."""
    out.mkdir(parents=True, exist_ok=True)
    cols = [a.path for a in axes]
    written = [out / "sessions.csv", out / "pooled.csv"]
    with written[0].open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                *cols,
                "session",
                "duration_s",
                "robot_time_s",
                "changes",
                "min_confidence",
                "agreement",
                "rejected",
            ]
        )
        for p in points:
            if p.outcomes is None:
                w.writerow([*p.values, "", "", "", "", "", "", p.rejected])
                continue
            for name, o in zip(names, p.outcomes, strict=True):
                a = "" if o.agreement is None else f"{o.agreement.score:.6f}"
                w.writerow(
                    [
                        *p.values,
                        name,
                        f"{o.duration:.3f}",
                        f"{o.robot_time:.3f}",
                        o.changes,
                        f"{o.min_confidence:.6f}",
                        a,
                        "",
                    ]
                )
    pooled = [(p, pooled_metrics(p.outcomes) if p.outcomes else None) for p in points]
    metrics = ["robot_share", "changes_per_session", "min_confidence"]
    if any(m is not None and "agreement" in m for _, m in pooled):
        metrics.append("agreement")
    with written[1].open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([*cols, *metrics, "rejected"])
        for p, m in pooled:
            vals = ["" if m is None else f"{m[k]:.6f}" for k in metrics]
            w.writerow([*p.values, *vals, p.rejected])
    if len(axes) in (1, 2):
        written += _figures(out, axes, pooled, metrics)
        if len(names) <= MAX_SESSION_PANELS:
            written += _session_figures(out, axes, points, names, metrics)
    return written


#: per-session heatmaps are drawn for at most this many sessions (the table has every one)
MAX_SESSION_PANELS = 16


def _session_metric(o: Outcome, metric: str) -> float:
    if metric == "robot_share":
        return o.robot_time / o.duration if o.duration > 0 else 0.0
    if metric == "changes_per_session":
        return float(o.changes)
    if metric == "min_confidence":
        return o.min_confidence
    return o.agreement.score if o.agreement is not None else float("nan")


def _session_figures(
    out: Path,
    axes: Sequence[Axis],
    points: Sequence[GridPoint],
    names: Sequence[str],
    metrics: Sequence[str],
) -> list[Path]:
    """One figure per metric with a panel per session (heatmap for two axes, line for one)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shape = [len(a.values) for a in axes]
    cols = min(4, len(names))
    rows = -(-len(names) // cols)
    files = []
    for metric in metrics:
        fig, grid_axes = plt.subplots(
            rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False, sharex=True, sharey=True
        )
        for i, name in enumerate(names):
            ax = grid_axes[i // cols][i % cols]
            vals = np.array(
                [
                    np.nan if p.outcomes is None else _session_metric(p.outcomes[i], metric)
                    for p in points
                ]
            ).reshape(shape)
            if len(axes) == 1:
                ax.plot(axes[0].values, vals, "o-")
            else:
                ax.imshow(
                    vals.T,
                    origin="lower",
                    aspect="auto",
                    cmap="viridis",
                    extent=(0, shape[0], 0, shape[1]),
                )
            ax.set_title(name, fontsize=8)
        for j in range(len(names), rows * cols):
            grid_axes[j // cols][j % cols].axis("off")
        fig.suptitle(
            f"{metric} per session (x: {axes[0].path}"
            + (f", y: {axes[1].path})" if len(axes) == 2 else ")"),
            fontsize=9,
        )
        fig.tight_layout()
        f = out / f"per_session_{metric}.png"
        fig.savefig(f, dpi=90)
        plt.close(fig)
        files.append(f)
    return files


def _figures(
    out: Path,
    axes: Sequence[Axis],
    pooled: Sequence[tuple[GridPoint, dict[str, float] | None]],
    metrics: Sequence[str],
) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    shape = [len(a.values) for a in axes]
    for metric in metrics:
        grid = np.array([np.nan if m is None else m[metric] for _, m in pooled]).reshape(shape)
        fig, ax = plt.subplots(figsize=(6, 4.2))
        if len(axes) == 1:
            ax.plot(axes[0].values, grid, "o-")
            ax.set_xlabel(axes[0].path)
            ax.set_ylabel(metric)
        else:
            im = ax.imshow(grid.T, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(shape[0]), [f"{v:.3g}" for v in axes[0].values], rotation=45)
            ax.set_yticks(range(shape[1]), [f"{v:.3g}" for v in axes[1].values])
            ax.set_xlabel(axes[0].path)
            ax.set_ylabel(axes[1].path)
            fig.colorbar(im, ax=ax, label=metric)
            for i in range(shape[0]):
                for j in range(shape[1]):
                    if np.isfinite(grid[i, j]):
                        ax.text(
                            i,
                            j,
                            f"{grid[i, j]:.2f}",
                            ha="center",
                            va="center",
                            fontsize=6,
                            color="w",
                        )
        ax.set_title(f"{metric}, pooled over sessions", fontsize=10)
        fig.tight_layout()
        f = out / f"{metric}.png"
        fig.savefig(f, dpi=110)
        plt.close(fig)
        files.append(f)
    return files
