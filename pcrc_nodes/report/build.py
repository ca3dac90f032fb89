"""Build the report of one bag: replay it through the core, draw the figures, write HTML."""

from __future__ import annotations

import html
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pcrc_nodes.bags.reader import BagContents, read_bag
from pcrc_nodes.bags.replay import anbot_geometry, replay_signals
from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline, Summary, TickResult, summarise
from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw
from pcrc_nodes.errors import ConfigError, InputError
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.report.commands import (
    CommandTrack,
    command_track,
    commands_figure,
    path_error_track,
)
from pcrc_nodes.report.figures import components_figure, control_figure, wall_figure

__all__ = ["Report", "build_report", "guess_case_study", "report_bag", "wall_track"]

_NS = 1_000_000_000
_WALL_SIZE = (1.2, 1.8)


@dataclass(frozen=True)
class Report:
    """What was written."""

    index: Path
    figures: list[Path]
    summary: Summary
    ticks: int
    #: who commanded the robot (closed-loop bags with a mux output), else None
    commands: CommandTrack | None = None


def guess_case_study(bag: Path, contents: BagContents) -> Path:
    """The case study of a bag: its expectations file if shipped, else from its streams."""
    expect = bag.parent / f"{bag.name}.expect.yaml"
    if expect.exists():
        from pcrc_nodes.bags.expect import load_expectations

        name = load_expectations(expect).get("case_study")
        if not isinstance(name, str):
            raise ConfigError(f"{expect}: 'case_study' must name the case-study file")
        return ROOT / name
    s = contents.streams
    if "nozzle/pose" in s:
        name = (
            "anbot_grit_blasting"
            if "joint_states" in s and "handlebar/wrench" in s
            else "anbot_role_change"
        )
        if "pcrc/performance" in contents.outputs:
            comps = {m.name[0] for m in contents.outputs["pcrc/performance"] if m.name}
            name = "anbot_role_change" if comps == {"a"} else "anbot_grit_blasting"
        return ROOT / "config" / f"{name}.yaml"
    if "hoist/odom" in s:
        return ROOT / "config" / "smart_hoist.yaml"
    return ROOT / "config" / "teleop_maze.yaml"


def wall_track(contents: BagContents, times: list[float]) -> tuple[np.ndarray, list[int]] | None:
    poses = contents.driver.get("nozzle/pose")
    if not poses:
        return None
    wall, expected = anbot_geometry()
    stamps = np.array([s for s, _ in poses])
    idx = np.clip(
        np.searchsorted(stamps, np.round(np.asarray(times) * _NS), side="right") - 1,
        0,
        len(poses) - 1,
    )
    pts = np.full((len(times), 2), np.nan)
    secs: list[int] = []
    for k, i in enumerate(idx):
        f = poses[int(i)][1]
        b = blasting_point(f["position"], matrix_from_quat_xyzw(f["orientation"])[:, 2], wall)
        if b is None:
            secs.append(0)
            continue
        pts[k] = b
        secs.append(expected.nearest(b).section)
    return pts, secs


def build_report(bag: str | Path, out: str | Path, config: str | Path | None = None) -> Report:
    """Write ``out/index.html`` and its PNG figures for ``bag``."""
    bag_path = Path(bag)
    contents = read_bag(bag_path)
    case_path = Path(config) if config else guess_case_study(bag_path, contents)
    case: CaseStudy = load_case_study(case_path)
    times, rows = replay_signals(contents, case)
    if not times:
        raise InputError(f"{bag_path}: no tick has every signal of {case_path.name}")
    pipe = Pipeline(case)
    results: list[TickResult] = [pipe.step(t, r) for t, r in zip(times, rows, strict=True)]
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    wall = wall_track(contents, times)
    c4 = case.name in ("anbot_role_change", "anbot_closed_loop")
    sections = wall[1] if wall is not None and c4 else None
    figs = [
        components_figure(case, results, rows, out_dir / "components.png", sections),
        control_figure(case, results, out_dir / "control.png", sections),
    ]
    summary = summarise(results)
    if wall is not None:
        pts, secs = wall
        t_index = {round(r.t, 6): k for k, r in enumerate(results)}
        marks = [
            (pts[t_index[round(c.t, 6)]], c.to.value)
            for c in summary.changes
            if round(c.t, 6) in t_index and np.all(np.isfinite(pts[t_index[round(c.t, 6)]]))
        ]
        _, expected = anbot_geometry()
        figs.append(
            wall_figure(
                pts,
                secs,
                expected.vertices,
                marks,
                _WALL_SIZE,
                out_dir / "wall.png",
                f"{bag_path.name}: blasting path on the wall",
            )
        )
    track = command_track(bag_path)
    if track is not None:
        wall_plane, expected = anbot_geometry()
        t_err, err = path_error_track(contents, wall_plane, expected)
        figs.append(
            commands_figure(
                track,
                t_err,
                err,
                [(c.t, c.to.value) for c in summary.changes],
                out_dir / "commands.png",
                f"{bag_path.name}: who commanded the robot, and the path error it then made",
            )
        )
    index = out_dir / "index.html"
    index.write_text(_html(bag_path, case, summary, figs, contents, track), encoding="utf-8")
    return Report(index, figs, summary, len(results), track)


def report_bag(bag: Path, out: Path, config: Path | None = None) -> tuple[Path, list[str]]:
    """`pcrc report` of a role-change cell's bag (`pcrc_nodes.cell_kinds.ROLE_CHANGE`): the page
    and the lines to print."""
    r = build_report(bag, out, config)
    head = f"{r.ticks} ticks; figures: {', '.join(f.name for f in r.figures)}"
    return r.index, [head, *r.summary.lines()]


def _commands_html(track: CommandTrack | None) -> str:
    if track is None:
        return ""
    rows = "".join(
        f"<tr><td>{seg.t0:.2f}</td><td>{seg.t1:.2f}</td><td>{seg.duration:.2f}</td>"
        f"<td><b>{html.escape(seg.source)}</b></td><td>{seg.messages}</td></tr>"
        for seg in track.segments
    )
    tot = ", ".join(f"{html.escape(k)} {v:.1f} s" for k, v in sorted(track.totals().items()))
    return (
        "<h2>Who commanded the robot</h2><p>Each command the mux forwarded to"
        " <code>forward_velocity_controller/commands</code>, attributed to its source by its"
        f" data (zeros: a stop). Totals: {tot}.</p><table><tr><th>from (s)</th><th>to (s)</th>"
        f"<th>s</th><th>source</th><th>commands</th></tr>{rows}</table>"
    )


def _html(
    bag: Path,
    case: CaseStudy,
    s: Summary,
    figs: list[Path],
    contents: BagContents,
    track: CommandTrack | None = None,
) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(line.split('  ')[0])}</td><td>"
        f"{html.escape(line[len(line.split('  ')[0]) :].strip())}</td></tr>"
        for line in s.lines()
        if not line.startswith("  ")
    )
    changes = "".join(f"<li>t = {c.t:.1f} s &rarr; <b>{c.to.value}</b></li>" for c in s.changes)
    minima = "".join(f"<li>phi.{html.escape(k)}: {v:.3f}</li>" for k, v in s.min_phi.items())
    imgs = "".join(
        f'<figure><a href="{f.name}"><img src="{f.name}" width="900"></a>'
        f"<figcaption>{f.stem}</figcaption></figure>"
        for f in figs
    )
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>pcrc report: {html.escape(bag.name)}</title>
<style>body{{font-family:sans-serif;max-width:960px;margin:2em auto}}
table{{border-collapse:collapse}}td{{padding:2px 12px;border-bottom:1px solid #ddd}}</style>
</head><body>
<h1>pcrc report: {html.escape(bag.name)}</h1>
<p>{html.escape(case.title or case.name)} &mdash; <code>{html.escape(case.equation)}</code><br>
{contents.message_count} messages in the bag, namespace <code>{html.escape(contents.namespace or "/")}</code>;
decisions recomputed in process from the driver data (the same code the live nodes run).</p>
<table>{rows}</table>
<h2>Role changes</h2><ul>{changes or "<li>none</li>"}</ul>
<h2>Per-component minima</h2><ul>{minima}</ul>
{_commands_html(track)}
{imgs}
</body></html>
"""
