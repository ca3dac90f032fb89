"""The headless render of the layout: reads a shipped bag's series and draws a PNG."""

from __future__ import annotations

from pathlib import Path

from pcrc_nodes.view.render import read_view, render

ROOT = Path(__file__).resolve().parents[2]


def test_render_draws_the_layout_from_a_bag(tmp_path: Path) -> None:
    """anbot_exp1: the confidence, control value, authority, joints and poses are read; a PNG
    is written."""
    view = read_view(ROOT / "bags" / "anbot_exp1")
    t, names, values = view.confidence
    assert names == ["C", "phi.a"] and values.shape == (len(t), 2)
    assert "Omega" in view.control[1]
    assert {a for _, a in view.authority} <= {"HUMAN", "ROBOT"}
    assert view.joints and view.nozzle and view.diagnostics
    out = render(view, tmp_path / "layout.png", at=30.0)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
