"""The shipped Foxglove layouts, one per cell kind, written by code from the cell files.

Each layout shows the confidence C, its mean C̄ and every φ (plots of ``pcrc/confidence`` and
``pcrc/control_value``, indexed by the names the aggregator and the arbiter publish), Ω with its
three terms, the robot share alpha beside the authority (``pcrc/shared_control``), the authority
and who commands (a state-transition panel of ``pcrc/authority`` and
``pcrc/robot_in_control``), the diagnostics, and for the ANBOT cells the 3-D scene (frames and
scene from ``pcrc view``) and, where the cell has a grip publisher, the TMMAS frame as an image
through a colour map. The Jexo exoskeleton cell's adds its forces on one plot (F_H and the
applied F_R in N on the left axis, F_G, the tared grip sum ``view/grip_force`` that ``pcrc view``
derives, on the right axis), its 3-D scene (its links, the wall, both loops, the laser point)
and the grip publisher's frames (``grip/frame``) as the image; its chain topics (C, C̄, φ, Ω and
``pcrc/robot_in_control``) are the standard names a tracker, aggregator and arbiter publish. Topic names are the live graph's, which are also the shipped bags', so one
layout opens both. The layouts are built with the Foxglove SDK's own layout model
(``foxglove.layouts``), so panel types and field names are Foxglove's, and serialised by it.
``python -m pcrc_nodes.view.layouts`` rewrites ``config/foxglove/``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal

import foxglove.layouts as fl

from pcrc_nodes import cell_kinds
from pcrc_nodes.core.chain.arbiter import CONTROL_NAMES
from pcrc_nodes.core.config.cell import Cell
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.launch.cell import ROOT, load_cell, resolve

__all__ = [
    "CONTROL_VALUE_NAMES",
    "LAYOUT_DIR",
    "chain_layout",
    "chain_topics",
    "jexo_layout",
    "layout_for_cell",
    "message_paths",
    "panels",
    "render",
    "share_topics",
    "shipped_cells",
    "write_all",
]

#: ``pcrc/control_value`` names, in the arbiter's order (position[i])
CONTROL_VALUE_NAMES = CONTROL_NAMES
LAYOUT_DIR = ROOT / "config" / "foxglove"

_COLOURS = ("#4e98e2", "#f5774d", "#61cbff", "#b6d7a8", "#f7df71", "#c27ba0", "#9fc5e8")


def _series(topic: str, index: int, label: str, k: int) -> fl.PlotSeries:
    return _value(f"{topic}.position[{index}]", label, k)


def _value(path: str, label: str, k: int, right: bool | None = None) -> fl.PlotSeries:
    return fl.PlotSeries(
        value=path,
        enabled=True,
        timestamp_method="receiveTime",
        label=label,
        color=_COLOURS[k % len(_COLOURS)],
        use_right_y_axis=right,
    )


def _plot(
    title: str,
    series: list[fl.PlotSeries],
    lo: float | None,
    hi: float | None,
    *,
    y_label: str | None = None,
    right: fl.PlotRightAxis | None = None,
) -> fl.PlotPanel:
    return fl.PlotPanel(
        title=title,
        config=fl.PlotConfig(
            paths=series,
            min_y_value=lo,
            max_y_value=hi,
            show_legend=True,
            legend_display="floating",
            show_plot_values_in_legend=True,
            show_x_axis_labels=True,
            show_y_axis_labels=True,
            is_synced=True,
            x_axis_val="timestamp",
            y_axis_label=y_label,
            right_y_axis=right,
        ),
    )


def chain_topics(cell_name: str) -> set[str]:
    """The layout's topics that only a tracker / aggregator / arbiter chain publishes, if the
    cell runs none (the Jexo cell until one is added): a bag of the cell cannot carry them."""
    cell, _ = load_cell(cell_name)
    ns = cell.namespace.rstrip("/")
    have = {n.executable for n in cell.nodes}
    out = set()
    if "pcrc-aggregator" not in have:
        out.add(f"{ns}/pcrc/confidence")
    if "pcrc-arbiter" not in have:
        out |= {f"{ns}/pcrc/control_value", f"{ns}/pcrc/robot_in_control"}
    return out


def share_topics(cell_name: str) -> set[str]:
    """The layout's shared-control topics (``pcrc/shared_control``: alpha and g beside the
    authority), newer than the shipped bags: a bag recorded before them cannot carry them."""
    cell, _ = load_cell(cell_name)
    return {f"{cell.namespace.rstrip('/')}/pcrc/shared_control"}


def _split(
    direction: Literal["row", "column"], *items: tuple[float, fl.Content]
) -> fl.SplitContainer:
    return fl.SplitContainer(
        direction=direction,
        items=[fl.SplitItem(proportion=p, content=c) for p, c in items],
    )


def layout_for_cell(cell_name: str) -> fl.Layout:
    """The Foxglove layout of one shipped cell (``config/cells/<cell_name>.yaml``)."""
    cell, path = load_cell(cell_name)
    case = load_case_study(resolve(cell.case_study, path.parent))
    ns = cell.namespace.rstrip("/")
    conf, cv = f"{ns}/pcrc/confidence", f"{ns}/pcrc/control_value"
    auth, lock = f"{ns}/pcrc/authority", f"{ns}/pcrc/robot_in_control"
    shared = f"{ns}/pcrc/shared_control"
    idx = {n: i for i, n in enumerate(CONTROL_VALUE_NAMES)}
    plots = _split(
        "column",
        (
            1.0,
            _plot(
                "confidence C, mean C̄ (5.3)",
                [_series(conf, 0, "C", 0), _series(cv, idx["C_bar"], "C̄", 1)],
                0.0,
                1.0,
            ),
        ),
        (
            1.0,
            _plot(
                "fluid levels φ (4.3)",
                [_series(conf, i + 1, f"φ {c}", i) for i, c in enumerate(case.components)],
                0.0,
                1.0,
            ),
        ),
        (
            1.0,
            _plot(
                "control value Ω and its terms (5.2): Ω ≥ 0 human, < 0 robot",
                [
                    _series(cv, idx["Omega"], "Ω", 0),
                    _series(cv, idx["omega1"], "ω1", 1),
                    _series(cv, idx["omega2"], "ω2", 2),
                    _series(cv, idx["omega3"], "ω3", 3),
                ],
                None,
                None,
            ),
        ),
        (
            0.8,
            _plot(
                "robot share α beside the authority: 0 human, 1 robot; g the speed scale",
                [
                    _value(f"{shared}.position[0]", "alpha", 0),
                    _value(f"{shared}.position[1]", "scale", 1),
                    _value(f"{lock}.data", "robot in control", 2),
                ],
                0.0,
                1.0,
            ),
        ),
    )
    states = fl.StateTransitionsPanel(
        title="authority and who commands",
        config=fl.StateTransitionsConfig(
            paths=[
                fl.StateTransitionsSeries(
                    value=f"{auth}.status[0].message",
                    label="authority",
                    timestamp_method="receiveTime",
                ),
                fl.StateTransitionsSeries(
                    value=f"{lock}.data", label="robot in control", timestamp_method="receiveTime"
                ),
                fl.StateTransitionsSeries(
                    value=f'{auth}.status[0].values[:]{{key=="reason"}}.value',
                    label="reason",
                    timestamp_method="receiveTime",
                ),
            ],
            is_synced=True,
            show_points=True,
        ),
    )
    diagnostics = fl.DiagnosticsSummaryPanel(
        title="diagnostics",
        config=fl.DiagnosticsSummaryConfig(
            topic_to_render="/diagnostics", min_level=0, sort_by_level=True
        ),
    )
    kind = cell_kinds.for_cell(n.executable for n in cell.nodes) or cell_kinds.default()
    layout: fl.Layout = kind.part("layout")(ns, plots, states, diagnostics, cell)
    return layout


def chain_layout(
    ns: str, plots: fl.SplitContainer, states: fl.Content, diagnostics: fl.Content, cell: Cell
) -> fl.Layout:
    """A role-change cell's layout: the chain's plots, states and diagnostics; the ANBOT's 3-D
    scene where the cell derives the blasting point; the grip frame where it has a grip
    publisher (`pcrc_nodes.cell_kinds.ROLE_CHANGE`)."""
    right: fl.Content = _split("column", (1.5, states), (2.0, diagnostics))
    if any(n.executable in ("pcrc-blasting", "pcrc-manipulability") for n in cell.nodes):
        scene = _scene(
            ns,
            "ANBOT: UR-10 links, wall, expected path, blasting point",
            distance=4.0,
            phi=65.0,
            theta_offset=20.0,
            target=(0.6, -0.6, 0.9),
            grid=4.0,
        )
        right = _split("column", (1.2, scene), (1.0, right))
    if any(n.executable == "pcrc-grip-publisher" for n in cell.nodes):
        right = _split("column", (3.0, right), (1.0, _grip_image(ns)))
    return fl.Layout(content=_split("row", (1.2, plots), (1.0, right)))


def jexo_layout(
    ns: str, plots: fl.SplitContainer, states: fl.Content, diagnostics: fl.Content, _cell: Cell
) -> fl.Layout:
    """The Jexo cell's layout: the chain's plots, its forces, the scene, grip frame, states
    (`pcrc_nodes.cell_kinds.JEXO`)."""
    fh, fr = f"{ns}/handlebar/wrench.wrench.force", f"{ns}/jexo/guidance/applied.wrench.force"
    forces = _plot(
        "F_H (handlebar), F_R (guidance applied), N; F_G (grip, tared sum) on the right axis",
        [
            _value(f"{fh}.x", "F_H x", 0),
            _value(f"{fh}.y", "F_H y", 1),
            _value(f"{fr}.x", "F_R x", 2),
            _value(f"{fr}.y", "F_R y", 3),
            _value(f"{ns}/view/grip_force.F_G", "F_G", 4, right=True),
        ],
        None,
        None,
        y_label="N",
        right=fl.PlotRightAxis(label="F_G (tared sum)", show_tick_labels=True),
    )
    left = _split("column", *[(1.0, item.content) for item in plots.items], (1.3, forces))
    scene = _scene(
        ns,
        "Jexo: exoskeleton links, wall, both loops, laser point",
        distance=2.6,
        phi=40.0,
        theta_offset=30.0,
        target=(0.5, -0.36, 0.2),
        grid=2.0,
    )
    grip = _grip_image(ns)
    right = _split("column", (1.6, scene), (1.0, states), (0.9, grip), (1.0, diagnostics))
    return fl.Layout(content=_split("row", (1.2, left), (1.0, right)))


def _grip_image(ns: str) -> fl.ImagePanel:
    """The grip publisher's TMMAS frame (``grip/frame``) through the turbo colour map."""
    return fl.ImagePanel(
        title="TMMAS grip frame (10 x 16, P 0..127)",
        config=fl.ImageConfig(
            image_mode=fl.ImageModeConfig(
                image_topic=f"{ns}/grip/frame",
                color_mode="colormap",
                color_map="turbo",
                min_value=0.0,
                max_value=127.0,
            )
        ),
    )


def _scene(
    ns: str,
    title: str,
    *,
    distance: float,
    phi: float,
    theta_offset: float,
    target: tuple[float, float, float],
    grid: float,
) -> fl.ThreeDeePanel:
    """The 3-D panel of a cell: ``pcrc view``'s scene shown (its markers, for RViz, hidden),
    the camera following the wall frame, a grid of ``grid`` m on the wall."""
    return fl.ThreeDeePanel(
        title=title,
        config=fl.ThreeDeeConfig(
            follow_tf="wall",
            follow_mode="follow-pose",
            camera_state=fl.ThreeDeeCameraState(
                distance=distance,
                perspective=True,
                phi=phi,
                theta_offset=theta_offset,
                target_offset=target,
            ),
            topics={
                f"{ns}/view/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                f"{ns}/view/markers": fl.BaseRendererRosMarkerTopicSettings(visible=False),
            },
            layers={
                "grid": fl.BaseRendererGridLayerSettings(
                    visible=True, frame_id="wall", size=grid, divisions=8.0
                )
            },
        ),
    )


def _panels(content: Any) -> list[Any]:
    """Every panel of a layout's content tree."""
    if isinstance(content, fl.SplitContainer):
        return [p for item in content.items for p in _panels(item.content)]
    return [content]


def panels(layout: fl.Layout) -> list[Any]:
    """The panels of a layout, depth first."""
    return _panels(layout.content)


def message_paths(layout: fl.Layout) -> list[tuple[str, str]]:
    """Every (message path, label) the layout's plots and state transitions read."""
    out = []
    for panel in panels(layout):
        config = getattr(panel, "config", None)
        for series in getattr(config, "paths", None) or []:
            out.append((series.value, series.label))
    return out


def shipped_cells() -> list[str]:
    """The names of the shipped cells that have a layout: those of a cell kind
    (`pcrc_nodes.cell_kinds`: a role-change arbiter, or the Jexo exoskeleton's rules)."""
    return sorted(
        p.stem
        for p in (ROOT / "config" / "cells").glob("*.yaml")
        if cell_kinds.for_cell(n.executable for n in load_cell(p.stem)[0].nodes) is not None
    )


def render(layout: fl.Layout) -> str:
    """A layout as the JSON text shipped in ``config/foxglove/`` (the SDK's own serialisation,
    indented for reading and diffs)."""
    return json.dumps(json.loads(layout.to_json()), indent=2, ensure_ascii=False) + "\n"


def write_all(directory: Path = LAYOUT_DIR) -> list[Path]:
    """Write one layout per shipped cell into ``directory``; the paths written."""
    directory.mkdir(parents=True, exist_ok=True)
    out = []
    for name in shipped_cells():
        p = directory / f"{name}.json"
        p.write_text(render(layout_for_cell(name)), encoding="utf-8")
        out.append(p)
    return out


if __name__ == "__main__":
    for p in write_all():
        print(p)
