"""The shipped Foxglove layouts, one per cell kind, written by code from the cell files.

Each layout shows the confidence C, its mean C̄ and every φ (plots of ``pcrc/confidence`` and
``pcrc/control_value``, indexed by the names the aggregator and the arbiter publish), Ω with its
three terms, the authority and who commands (a state-transition panel of ``pcrc/authority`` and
``pcrc/robot_in_control``), the diagnostics, and for the ANBOT cells the 3-D scene (frames and
scene from ``pcrc view``) and, where the cell has a grip publisher, the TMMAS frame as an image
through a colour map. Topic names are the live graph's, which are also the shipped bags', so one
layout opens both. ``python -m pcrc_nodes.view.layouts`` rewrites ``config/foxglove/``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.launch.cell import ROOT, load_cell, resolve

__all__ = [
    "CONTROL_VALUE_NAMES",
    "LAYOUT_DIR",
    "layout_for_cell",
    "message_paths",
    "render",
    "shipped_cells",
    "write_all",
]

#: ``pcrc/control_value`` names, in the arbiter's order (position[i]).
CONTROL_VALUE_NAMES = (
    "C",
    "C_bar",
    "C_dot_bar",
    "C_ddot_bar",
    "omega1",
    "omega2",
    "omega3",
    "Omega",
)
LAYOUT_DIR = ROOT / "config" / "foxglove"

_COLOURS = ("#4e98e2", "#f5774d", "#61cbff", "#b6d7a8", "#f7df71", "#c27ba0", "#9fc5e8")


def _series(topic: str, index: int, label: str, k: int) -> dict[str, Any]:
    return {
        "value": f"{topic}.position[{index}]",
        "enabled": True,
        "timestampMethod": "receiveTime",
        "label": label,
        "color": _COLOURS[k % len(_COLOURS)],
    }


def _plot(
    title: str, series: list[dict[str, Any]], lo: float | None, hi: float | None
) -> dict[str, Any]:
    cfg: dict[str, Any] = {
        "title": title,
        "paths": series,
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": True,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 240,
    }
    if lo is not None:
        cfg["minYValue"] = lo
    if hi is not None:
        cfg["maxYValue"] = hi
    return cfg


def _split(direction: str, first: Any, second: Any, percent: float = 50.0) -> dict[str, Any]:
    return {"direction": direction, "first": first, "second": second, "splitPercentage": percent}


def layout_for_cell(cell_name: str) -> dict[str, Any]:
    """The Foxglove layout of one shipped cell (``config/cells/<cell_name>.yaml``)."""
    cell, path = load_cell(cell_name)
    case = load_case_study(resolve(cell.case_study, path.parent))
    ns = cell.namespace.rstrip("/")
    conf, cv = f"{ns}/pcrc/confidence", f"{ns}/pcrc/control_value"
    auth, lock = f"{ns}/pcrc/authority", f"{ns}/pcrc/robot_in_control"
    idx = {n: i for i, n in enumerate(CONTROL_VALUE_NAMES)}
    panels: dict[str, Any] = {
        "Plot!confidence": _plot(
            "confidence C, mean C̄ (5.3)",
            [_series(conf, 0, "C", 0), _series(cv, idx["C_bar"], "C̄", 1)],
            0.0,
            1.0,
        ),
        "Plot!phi": _plot(
            "fluid levels φ (4.3)",
            [_series(conf, i + 1, f"φ {c}", i) for i, c in enumerate(case.components)],
            0.0,
            1.0,
        ),
        "Plot!omega": _plot(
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
        "StateTransitions!authority": {
            "title": "authority and who commands",
            "paths": [
                {
                    "value": f"{auth}.status[0].message",
                    "timestampMethod": "receiveTime",
                    "label": "authority",
                },
                {
                    "value": f"{lock}.data",
                    "timestampMethod": "receiveTime",
                    "label": "robot in control",
                },
                {
                    "value": f'{auth}.status[0].values[:]{{key=="reason"}}.value',
                    "timestampMethod": "receiveTime",
                    "label": "reason",
                },
            ],
            "isSynced": True,
            "showPoints": True,
        },
        "DiagnosticSummary!diagnostics": {
            "topicToRender": "/diagnostics",
            "minLevel": 0,
            "pinnedIds": [],
            "hardwareIdFilter": "",
            "sortByLevel": True,
        },
    }
    plots = _split(
        "column",
        _split("column", "Plot!confidence", "Plot!phi"),
        "Plot!omega",
        66.0,
    )
    right: Any = _split(
        "column", "StateTransitions!authority", "DiagnosticSummary!diagnostics", 40.0
    )
    anbot = any(n.executable in ("pcrc-blasting", "pcrc-manipulability") for n in cell.nodes)
    if anbot:
        panels["3D!scene"] = {
            "followTf": "wall",
            "followMode": "follow-pose",
            "scene": {"enableStats": False, "backgroundColor": "#1f1f24"},
            "cameraState": {
                "distance": 4.0,
                "perspective": True,
                "phi": 65.0,
                "thetaOffset": 20.0,
                "targetOffset": [0.6, -0.6, 0.9],
                "target": [0, 0, 0],
                "targetOrientation": [0, 0, 0, 1],
                "fovy": 45,
                "near": 0.01,
                "far": 100,
            },
            "transforms": {"frame:wall": {"visible": True}},
            "topics": {
                f"{ns}/view/scene": {"visible": True},
                f"{ns}/view/markers": {"visible": False},
            },
            "layers": {
                "grid": {
                    "visible": True,
                    "layerId": "foxglove.Grid",
                    "frameId": "wall",
                    "size": 4,
                    "divisions": 8,
                    "position": [0, 0, 0],
                    "rotation": [0, 0, 0],
                    "order": 1,
                }
            },
        }
        right = _split("column", "3D!scene", right, 55.0)
    if any(n.executable == "pcrc-grip-publisher" for n in cell.nodes):
        panels["Image!grip"] = {
            "title": "TMMAS grip frame (10 x 16, P 0..127)",
            "imageMode": {
                "imageTopic": f"{ns}/grip/frame",
                "colorMode": "colormap",
                "colorMap": "turbo",
                "minValue": 0,
                "maxValue": 127,
                "flipVertical": False,
                "rotation": 0,
            },
            "cameraState": {},
            "scene": {},
            "transforms": {},
            "topics": {},
            "layers": {},
        }
        right = _split("column", right, "Image!grip", 75.0)
    return {
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": _split("row", plots, right, 55.0),
    }


def message_paths(layout: dict[str, Any]) -> list[str]:
    """Every message path a layout's panels read (plots and state transitions)."""
    out = []
    for cfg in layout["configById"].values():
        out += [p["value"] for p in cfg.get("paths", [])]
    return out


def shipped_cells() -> list[str]:
    """The names of the shipped cells."""
    return sorted(p.stem for p in (ROOT / "config" / "cells").glob("*.yaml"))


def render(layout: dict[str, Any]) -> str:
    """A layout as the JSON text shipped in ``config/foxglove/``."""
    return json.dumps(layout, indent=2, ensure_ascii=False) + "\n"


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
