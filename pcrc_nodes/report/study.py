"""The shared-control study's page: a table (mean and sd over the seeds, per mode), which mode
wins what, and figures (metrics per mode; one session's path error, authority and alpha per
mode). Written by ``pcrc study`` and the ``study`` benchmark stage. The numbers come from a
simulated operator (:mod:`pcrc_nodes.core.sim.closed_loop`), not from people."""

from __future__ import annotations

import html
import json
import time
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pcrc_nodes.core.sim.study import METRICS, MODES, SessionResult, summarise

__all__ = ["LOWER_IS_BETTER", "markdown_table", "winners", "write_study"]

#: the metrics a mode "wins" by the lowest mean (all of the table's but the context ones)
LOWER_IS_BETTER = (
    "path_rms",
    "path_max",
    "back_mean",
    "acc_peak",
    "jerk_peak",
    "changes",
    "fight_mean",
    "fight_time",
)

_FIG_METRICS = ("path_rms", "path_max", "back_mean", "jerk_peak", "changes", "fight_mean")


def _fmt(mean: float, sd: float) -> str:
    a = abs(mean)
    if a >= 100:
        return f"{mean:.0f} ± {sd:.0f}"
    if a >= 10:
        return f"{mean:.1f} ± {sd:.1f}"
    return f"{mean:.3f} ± {sd:.3f}"


def winners(results: Sequence[SessionResult]) -> dict[str, str]:
    """metric -> the mode with the lowest mean (ties: the first listed)."""
    s = summarise(results)
    return {k: min(s, key=lambda m: s[m][k][0]) for k in LOWER_IS_BETTER}


def markdown_table(results: Sequence[SessionResult]) -> str:
    """The study's table in Markdown: one row per metric, one column per mode (mean ± sd)."""
    s = summarise(results)
    modes = list(s)
    seeds = sorted({r.seed for r in results})
    head = f"| metric ({len(seeds)} seeds each) | " + " | ".join(modes) + " |"
    lines = [head, "|---|" + "---|" * len(modes)]
    win = winners(results)
    for key, (label, unit) in METRICS.items():
        cells = []
        for m in modes:
            text = _fmt(*s[m][key])
            cells.append(f"**{text}**" if win.get(key) == m else text)
        u = f" ({unit})" if unit else ""
        lines.append(f"| {label}{u} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _bars(results: Sequence[SessionResult], path: Path) -> Path:
    s = summarise(results)
    modes = list(s)
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for ax, key in zip(axes.flat, _FIG_METRICS, strict=True):
        means = [s[m][key][0] for m in modes]
        sds = [s[m][key][1] for m in modes]
        ax.bar(
            modes, means, yerr=sds, color=["#7f7f7f", "#1f77b4", "#2ca02c", "#ff7f0e"][: len(modes)]
        )
        label, unit = METRICS[key]
        ax.set_title(label if len(label) < 45 else label[:42] + "...", fontsize=9)
        ax.set_ylabel(unit)
        ax.tick_params(axis="x", labelsize=8, rotation=15)
    fig.suptitle("Shared-control study (simulated operator, closed-loop UR-10): mean ± sd")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _traces(results: Sequence[SessionResult], path: Path) -> Path:
    first: dict[str, SessionResult] = {}
    for r in results:
        first.setdefault(r.mode, r)
    fig, axes = plt.subplots(len(first), 1, figsize=(12, 2.2 * len(first)), sharex=True)
    for ax, (mode, r) in zip(np.atleast_1d(axes), first.items(), strict=True):
        tr = r.trace
        t = np.asarray(tr.t)
        ax.fill_between(t, 0, tr.authority, step="post", color="#dddddd", label="authority ROBOT")
        ax.plot(t, tr.alpha, color="#2ca02c", lw=1.2, label="alpha (robot share)")
        ax.plot(t, tr.scale, color="#ff7f0e", lw=0.8, ls="--", label="g (speed scale)")
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel(mode)
        ax2 = ax.twinx()
        ax2.plot(t, tr.path_error, color="#d62728", lw=0.8, label="path error (m)")
        ax2.axhline(0.05, color="#d62728", lw=0.5, ls=":")
        ax2.set_ylim(0, 0.2)
        ax2.set_ylabel("m")
    axes_ = np.atleast_1d(axes)
    axes_[0].legend(loc="upper left", fontsize=7, ncol=3)
    axes_[-1].set_xlabel(f"t (s), seed {next(iter(first.values())).seed}")
    fig.suptitle("alpha beside the authority, and the path error (simulated operator)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_study(
    results: Sequence[SessionResult], output: Path, command: str
) -> tuple[Path, list[Path]]:
    """Write ``study.html``, ``study.md``, ``study.json`` and the PNG figures into ``output``."""
    output.mkdir(parents=True, exist_ok=True)
    figs = [
        _bars(results, output / "study_metrics.png"),
        _traces(results, output / "study_alpha.png"),
    ]
    table = markdown_table(results)
    win = winners(results)
    stamp = time.strftime("%Y-%m-%d %H:%M:%S %Z")
    modes = "\n".join(f"- `{m.name}`: {m.description}" for m in MODES)
    wins = "\n".join(f"- {METRICS[k][0]}: **{m}**" for k, m in win.items())
    md = (
        f"# Shared-control study ({stamp})\n\n"
        "These numbers come from a **simulated operator** on the closed-loop UR-10 simulator"
        " (exp2's deviating path, seeded), not from people.\n\n"
        f"Command: `{command}`\n\n{modes}\n\n{table}\n\nLowest mean (bold in the table):\n\n{wins}\n"
    )
    (output / "study.md").write_text(md, encoding="utf-8")
    (output / "study.json").write_text(
        json.dumps(
            {
                "command": command,
                "written": stamp,
                "summary": summarise(results),
                "sessions": [
                    {"mode": r.mode, "seed": r.seed, "metrics": dict(r.metrics)} for r in results
                ],
            },
            indent=1,
        ),
        encoding="utf-8",
    )
    rows = table.splitlines()
    head = [c.strip() for c in rows[0].strip("|").split("|")]
    body = []
    for line in rows[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        tds = "".join(
            f"<td><b>{html.escape(c.strip('*'))}</b></td>"
            if c.startswith("**")
            else f"<td>{html.escape(c)}</td>"
            for c in cells
        )
        body.append(f"<tr>{tds}</tr>")
    page = (
        "<!doctype html><html><head><meta charset='utf-8'><title>pcrc shared-control study"
        "</title></head><body>"
        f"<h1>Shared-control study</h1><p>{html.escape(stamp)}. These numbers come from a"
        " <b>simulated operator</b> on the closed-loop UR-10 simulator, not from people.</p>"
        f"<p>Command: <code>{html.escape(command)}</code></p><ul>"
        + "".join(f"<li><code>{m.name}</code>: {html.escape(m.description)}</li>" for m in MODES)
        + "</ul><table border='1' cellpadding='4'><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in head)
        + "</tr>"
        + "".join(body)
        + "</table><p>Bold: the lowest mean.</p>"
        + "".join(f"<p><img src='{f.name}' width='100%'></p>" for f in figs)
        + "</body></html>"
    )
    index = output / "study.html"
    index.write_text(page, encoding="utf-8")
    return index, figs
