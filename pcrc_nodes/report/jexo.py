"""The Jexo cell's report (an extension): F_H, F_G, F_R, authority and detected events on one
time axis, from a bag recorded through the live ``jexo_assist`` cell. Authority comes from a
replay of the bag's inputs through the assist pipeline (it equals the live one, see
``tests/bags/test_jexo_bags.py``); F_R is what the exoskeleton applied, events are the ones the
live detector published on ``grip/reaction``."""

from __future__ import annotations

import html
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pcrc_nodes.bags.jexo import authority_changes, header_stamp, messages, replay_series

__all__ = ["build_jexo_report", "report_bag"]

_NS = 1_000_000_000
_KIND = {1.0: ("unexpected", "#d62728"), -1.0: ("human-started", "#1f77b4")}


def build_jexo_report(bag: Path, out: Path) -> tuple[Path, list[Path], list[str]]:
    """Write ``out/index.html`` and ``out/jexo.png``; returns them and the summary lines."""
    s = replay_series(bag)
    t = np.asarray(s["t"])
    applied = [
        (header_stamp(m) / _NS, np.hypot(m.wrench.force.x, m.wrench.force.y))
        for _, m in messages(bag, ("jexo/guidance/applied",))
    ]
    events = []
    for _, m in messages(bag, ("grip/reaction",)):
        v = dict(zip(m.name, m.position, strict=True))
        lead = v.get("lead_s", 0.0) if v.get("has_force", 0.0) else 0.0
        events.append((header_stamp(m) / _NS + min(0.0, lead), float(v.get("kind", 0.0))))
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(10, 7.5))
    ax[0].plot(t, s["f_h"], lw=0.8, color="k")
    ax[0].set_ylabel("|F_H| (N)")
    ax[1].plot(t, s["f_g"], lw=0.8, color="#2ca02c")
    ax[1].set_ylabel("F_G (tared sum)")
    if applied:
        ta, fa = np.array(applied).T
        ax[2].plot(ta, fa, lw=0.8, color="#9467bd")
    ax[2].set_ylabel("|F_R| applied (N)")
    robot = np.array([a == "ROBOT" for a in s["authority"]], dtype=float)
    ax[3].step(t, robot, where="post", color="k")
    ax[3].set_yticks([0, 1], ["HUMAN", "ROBOT"])
    ax[3].set_ylabel("authority")
    ax[3].set_xlabel("t (s, model time)")
    for te, k in events:
        name, colour = _KIND.get(k, ("unclassified", "#7f7f7f"))
        for a in ax:
            a.axvline(te, color=colour, lw=1.0, ls="--")
        ax[0].annotate(
            name,
            (te, ax[0].get_ylim()[1]),
            fontsize=7,
            color=colour,
            rotation=90,
            va="top",
            ha="right",
        )
    fig.suptitle(f"{bag.name}: F_H, F_G, F_R, authority and detected events")
    fig.tight_layout()
    png = out / "jexo.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    changes = authority_changes(s["t"], s["authority"], s["reason"])
    lines = [f"{len(t)} ticks, {len(events)} detected events, {len(changes)} authority changes"]
    rejected = s["rejected"]
    if rejected:  # left out of the replay, as the live assist node leaves them out
        lines.append(
            f"{sum(rejected.values())} input message(s) rejected as the assist node rejects them: "
            + ", ".join(f"{k} {n}" for k, n in rejected.items())
        )
    lines += [f"t = {c['t']:.2f} s -> {c['to']} ({c['rule']})" for c in changes]
    index = out / "index.html"
    body = "".join(f"<li>{html.escape(x)}</li>" for x in lines)
    index.write_text(
        f"<html><body><h1>{html.escape(bag.name)} (Jexo cell, extension)</h1><ul>{body}</ul>"
        f'<img src="{png.name}"></body></html>',
        encoding="utf-8",
    )
    return index, [png], lines


def report_bag(bag: Path, out: Path, _config: Path | None = None) -> tuple[Path, list[str]]:
    """`pcrc report` of a Jexo bag (`pcrc_nodes.cell_kinds.JEXO`; its own rules, no case study):
    the page and the lines to print."""
    index, figs, lines = build_jexo_report(bag, out)
    return index, [f"figures: {', '.join(f.name for f in figs)}", *lines]
