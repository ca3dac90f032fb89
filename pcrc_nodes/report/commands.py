"""Who commanded the robot, when, and what it then did: from a closed-loop bag's candidate
commands (``commands/operator``, ``commands/planner``), the mux output the robot executed
(``forward_velocity_controller/commands``) and the nozzle poses.

A forwarded message is the very message a source published (the mux republishes it), so each
mux output is attributed to its source by its data; all zeros is a stop (or a source's own
zero command: the robot stands either way).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from pcrc_nodes.bags.damaged import damaged_bag
from pcrc_nodes.bags.io.opener import list_topics, open_bag
from pcrc_nodes.bags.reader import BagContents
from pcrc_nodes.core.observe.blasting import (
    ExpectedPath,
    WallPlane,
    blasting_point,
    matrix_from_quat_xyzw,
)

if TYPE_CHECKING:
    from rosbags.typesys.stores.ros2_jazzy import (
        std_msgs__msg__Float64MultiArray as Float64MultiArray,
    )

__all__ = [
    "COMMAND_TOPICS",
    "CommandSegment",
    "CommandTrack",
    "command_track",
    "commands_figure",
    "path_error_track",
]

_NS = 1_000_000_000
#: contract name -> source label
COMMAND_TOPICS = {"commands/operator": "operator", "commands/planner": "planner"}
_OUTPUT = "forward_velocity_controller/commands"
#: source label -> figure colour
COLOURS = {"operator": "#2ca02c", "planner": "#d62728", "stop": "#bbbbbb", "unknown": "#000000"}


@dataclass(frozen=True, slots=True)
class CommandSegment:
    """A stretch of consecutive mux outputs from one source (sim time, s)."""

    source: str
    t0: float
    t1: float
    messages: int

    @property
    def duration(self) -> float:
        """Length of the stretch, s."""
        return self.t1 - self.t0


@dataclass(frozen=True)
class CommandTrack:
    """Every mux output with its source, and the stretches they form."""

    times: np.ndarray  # s, recorded (sim) time of each mux output
    sources: list[str]
    segments: list[CommandSegment]

    def totals(self) -> dict[str, float]:
        """Seconds commanded per source."""
        out: dict[str, float] = {}
        for s in self.segments:
            out[s.source] = out.get(s.source, 0.0) + s.duration
        return out

    def lines(self, min_duration: float = 0.0) -> list[str]:
        """Terminal lines: one per stretch (at least ``min_duration`` long), then totals."""
        out = [
            f"  t = {s.t0:7.2f} - {s.t1:7.2f} s  {s.source:8s} ({s.messages} commands)"
            for s in self.segments
            if s.duration >= min_duration
        ]
        tot = self.totals()
        out.append("  commanded: " + ", ".join(f"{k} {v:.1f} s" for k, v in sorted(tot.items())))
        return out


def command_track(bag: str | Path) -> CommandTrack | None:
    """The mux outputs of a closed-loop bag with their sources (None without a mux output)."""
    names = {
        t: name
        for t in list_topics(bag)
        for name in (*COMMAND_TOPICS, _OUTPUT)
        if t.endswith("/" + name) or t == "/" + name
    }
    if _OUTPUT not in names.values():
        return None
    opened = open_bag(bag, names.__contains__)
    known: dict[tuple[float, ...], str] = {}
    outputs: list[tuple[int, tuple[float, ...]]] = []
    with damaged_bag(bag):  # a message rosbags cannot build: one line naming the bag
        for rt, t, raw in opened.messages():
            # every command topic and the mux output carry Float64MultiArray
            msg = cast("Float64MultiArray", opened.deserialize(raw, rt.msgtype))
            data = tuple(float(x) for x in msg.data)
            name = names[rt.topic]
            if name == _OUTPUT:
                outputs.append((t, data))
            else:
                known.setdefault(data, COMMAND_TOPICS[name])
    times = np.array([t for t, _ in outputs], dtype=float) / _NS
    sources = ["stop" if not any(d) else known.get(d, "unknown") for _, d in outputs]
    segments: list[CommandSegment] = []
    k0 = 0
    for k in range(1, len(sources) + 1):
        if k == len(sources) or sources[k] != sources[k0]:
            t1 = float(times[k]) if k < len(sources) else float(times[-1])
            segments.append(CommandSegment(sources[k0], float(times[k0]), t1, k - k0))
            k0 = k
    return CommandTrack(times, sources, segments)


def path_error_track(
    contents: BagContents, wall: WallPlane, expected: ExpectedPath
) -> tuple[np.ndarray, np.ndarray]:
    """(stamp s, distance m of the blasting point from the expected path; NaN without one)
    of every nozzle pose in the bag."""
    poses = contents.driver.get("nozzle/pose", [])
    t = np.array([s for s, _ in poses], dtype=float) / _NS
    err = np.full(len(poses), np.nan)
    for k, (_, f) in enumerate(poses):
        b = blasting_point(f["position"], matrix_from_quat_xyzw(f["orientation"])[:, 2], wall)
        if b is not None:
            err[k] = expected.distance(b)
    return t, err


def commands_figure(
    track: CommandTrack,
    t_err: np.ndarray,
    err: np.ndarray,
    changes: list[tuple[float, str]],
    out: Path,
    title: str,
) -> Path:
    """The path error the robot then made, over time, with the commanding source shaded and
    the role changes marked."""
    fig, ax = plt.subplots(figsize=(10, 4.2))
    for s in track.segments:
        ax.axvspan(s.t0, s.t1, color=COLOURS.get(s.source, "#000000"), alpha=0.25, lw=0)
    ax.plot(t_err, err, color="k", lw=1.0, label="path error of the blasting point")
    ax.axhline(0.05, color="tab:blue", ls=":", lw=0.9, label="error boundary 0.05 m")
    ax.axhline(0.075, color="tab:red", ls="--", lw=0.9, label="penalty midpoint 0.075 m")
    for t, to in changes:
        ax.axvline(t, color="tab:red" if to == "ROBOT" else "tab:green", lw=0.8)
    handles = [
        Rectangle((0, 0), 1, 1, color=COLOURS[k], alpha=0.25)
        for k in ("operator", "planner", "stop")
    ]
    first = ax.legend(loc="upper right", fontsize=8)
    ax.add_artist(first)
    ax.legend(
        handles,
        ["operator commanded (HUMAN)", "planner commanded (ROBOT)", "stop (zeros)"],
        loc="upper left",
        fontsize=8,
    )
    ax.set_xlabel("time (s); vertical lines: role changes (green to HUMAN, red to ROBOT)")
    ax.set_ylabel("path error (m)")
    ax.set_ylim(0.0, max(0.2, float(np.nanmax(err)) * 1.1) if len(err) else 0.2)
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
