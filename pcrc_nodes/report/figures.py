"""Figures in the style of the thesis: observations over performance per component (4.14,
4.25, 4.35), confidence and the control value with its terms (5.8, 5.11), and the blasting
path on the wall coloured by section with role-change markers (5.12)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Rectangle
from numpy.typing import NDArray

from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import TickResult
from pcrc_nodes.core.model.share import RobotShare

__all__ = ["SECTION_COLOURS", "components_figure", "control_figure", "wall_figure"]

#: thesis colours of sections 1..4 (green, red, blue, purple)
SECTION_COLOURS = {1: "#2ca02c", 2: "#d62728", 3: "#1f77b4", 4: "#9467bd", 0: "#7f7f7f"}


def _robot_spans(ax: Axes, t: NDArray[np.float64], robot: NDArray[np.bool_]) -> None:
    """Shade the intervals with the robot in control."""
    start = None
    for k, r in enumerate(robot):
        if r and start is None:
            start = t[k]
        if (not r or k == len(robot) - 1) and start is not None:
            ax.axvspan(start, t[k], color="#444444", lw=0)
            start = None


def _section_bands(ax: Axes, t: NDArray[np.float64], sections: Sequence[int] | None) -> None:
    if sections is None:
        return
    s = np.asarray(sections)
    k0 = 0
    for k in range(1, len(s) + 1):
        if k == len(s) or s[k] != s[k0]:
            ax.axvspan(
                t[k0], t[k - 1], color=SECTION_COLOURS.get(int(s[k0]), "#7f7f7f"), alpha=0.12, lw=0
            )
            k0 = k


def components_figure(
    case: CaseStudy,
    results: Sequence[TickResult],
    rows: Sequence[dict[str, float]],
    out: Path,
    sections: Sequence[int] | None = None,
) -> Path:
    """Per component: the signals it observes (top) over its performance phi (bottom)."""
    t = np.array([r.t for r in results]) - results[0].t
    names = list(case.components)
    fig, axes = plt.subplots(
        2 * len(names), 1, figsize=(10, 2.6 * len(names) + 0.6), sharex=True, squeeze=False
    )
    for i, name in enumerate(names):
        ax_o, ax_p = axes[2 * i, 0], axes[2 * i + 1, 0]
        sigs = sorted(case.component_signals(name))
        flags = [s for s in sigs if case.signals[s].unit in ("0/1", "1/2")]
        for s in (s for s in sigs if s not in flags):
            unit = case.signals[s].unit
            ax_o.plot(t, [row[s] for row in rows], lw=1.0, label=f"{s} ({unit})" if unit else s)
        ax_o.set_ylabel("observation")
        if flags:  # switches and other discrete inputs on their own axis
            ax_f = ax_o.twinx()
            for s in flags:
                ax_f.step(t, [row[s] for row in rows], where="post", lw=0.8, ls="--", label=s)
            ax_f.set_ylabel("enable")
            ax_f.set_ylim(-0.1, max(1.1, max(row[s] for row in rows for s in flags) + 0.1))
            ax_f.legend(loc="upper left", fontsize=7, ncol=len(flags))
        if ax_o.lines:
            ax_o.legend(loc="upper right", fontsize=7, ncol=min(4, len(ax_o.lines)))
        ax_o.set_title(
            f"component {name}: {case.components[name].description}", fontsize=9, loc="left"
        )
        ax_p.plot(t, [r.phi[name] for r in results], color="k", lw=1.4)
        ax_p.set_ylim(-0.05, 1.05)
        ax_p.set_ylabel(f"phi_{name}")
        for ax in (ax_o, ax_p):
            _section_bands(ax, t, sections)
            ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(f"{case.title or case.name}: observations and performance", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def control_figure(
    case: CaseStudy, results: Sequence[TickResult], out: Path, sections: Sequence[int] | None = None
) -> Path:
    """Confidence, its windowed statistics, omega1..3 and Omega with robot-control spans."""
    t = np.array([r.t for r in results]) - results[0].t
    st = [r.state for r in results]
    robot = np.array([s.authority is Authority.ROBOT for s in st])  # dwell included
    fig, axes = plt.subplots(
        5, 1, figsize=(10, 11), sharex=True, gridspec_kw={"height_ratios": [3, 2, 2, 3, 0.8]}
    )
    ax = axes[0]
    ax.plot(t, [s.C for s in st], color="k", lw=1.4, label="C")
    ax.plot(t, [s.C_bar for s in st], color="tab:orange", lw=1.0, label="C bar (2 s)")
    ax.axhline(case.role_change.c_thresh, color="tab:red", ls="--", lw=0.8, label="C thresh")
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("confidence")
    ax.legend(loc="lower left", fontsize=8)
    axes[1].plot(t, [s.C_dot_bar for s in st], lw=1.0, label="C dot bar (1/s)")
    axes[1].set_ylabel("C dot bar")
    axes[2].plot(t, [s.C_ddot_bar for s in st], lw=1.0, color="tab:purple", label="C ddot bar")
    axes[2].set_ylabel("C ddot bar")
    ax = axes[3]
    ax.plot(t, [s.omega1 for s in st], lw=0.9, label="omega1 (C ddot)")
    ax.plot(t, [s.omega2 for s in st], lw=0.9, label="omega2 (C dot)")
    ax.plot(t, [s.omega3 for s in st], lw=0.9, label="omega3 (C bar)")
    ax.plot(t, [s.Omega for s in st], color="k", lw=1.6, label="Omega")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("control value")
    ax.legend(loc="lower left", fontsize=8, ncol=4)
    for a in axes[:4]:
        _section_bands(a, t, sections)
        a.grid(alpha=0.3)
    strip = axes[4]
    _robot_spans(strip, t, robot)
    share = RobotShare(case.shared_control.params())  # the model's alpha (the gate open)
    alpha = [share.update(x, True).alpha for x in st]
    strip.plot(t, alpha, color="tab:green", lw=1.2, label="alpha (robot share)")
    strip.set_ylim(-0.05, 1.05)
    strip.set_yticks([0, 1])
    strip.set_ylabel("robot, alpha", rotation=0, ha="right", va="center")
    strip.set_xlabel(
        "time (s)   (bands: sections 1-4 green, red, blue, purple; strip: robot in control,"
        " green: robot share alpha)"
    )
    fig.suptitle(f"{case.title or case.name}: confidence and control value", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def wall_figure(
    points: NDArray[np.float64],
    sections: Sequence[int],
    expected: NDArray[np.float64],
    changes: Sequence[tuple[NDArray[np.float64], str]],
    wall_size: tuple[float, float],
    out: Path,
    title: str,
) -> Path:
    """The blasting path on the wall, coloured by section, with role-change markers."""
    fig, ax = plt.subplots(figsize=(6.5, 8))
    ax.add_patch(Rectangle((0, 0), *wall_size, fill=False, ec="0.6", lw=1.0))
    ax.plot(
        expected[:, 0], expected[:, 1], color="tab:blue", lw=6, alpha=0.25, label="expected path"
    )
    sec = np.asarray(sections)
    for s in sorted(set(sec.tolist())):
        m = sec == s
        ax.scatter(
            points[m, 0],
            points[m, 1],
            s=3,
            color=SECTION_COLOURS.get(int(s), "0.5"),
            label=f"section {s}" if s else "no blasting point",
        )
    for p, to in changes:
        ax.scatter(
            [p[0]],
            [p[1]],
            marker="X" if to == "ROBOT" else "o",
            s=120,
            color="black" if to == "ROBOT" else "white",
            edgecolors="black",
            zorder=5,
        )
        ax.annotate(f"-> {to}", (p[0], p[1]), textcoords="offset points", xytext=(6, 6), fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("u along the wall (m)")
    ax.set_ylabel("v up the wall (m)")
    ax.set_xlim(-0.05, wall_size[0] + 0.05)
    ax.set_ylim(-0.05, wall_size[1] + 0.05)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
