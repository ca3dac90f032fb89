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


def test_render_draws_the_jexo_layout_from_a_bag(tmp_path: Path) -> None:
    """jexo_path_change (recorded in the cell's /jexo namespace): forces, F_G from the grip
    frames and the tare, authority with rules, frames, laser points and the confidence chain
    are read; a PNG is written."""
    from pcrc_nodes.view.render import read_jexo_view, render_jexo

    view = read_jexo_view(ROOT / "bags" / "jexo_path_change")
    assert view.namespace == "/jexo"
    assert len(view.f_h) == len(view.f_r) > 1000
    assert len(view.f_g) == len(view.frames) > 500 and view.f_g[:, 1].max() > 0
    assert {a for _, a, _ in view.authority} == {"HUMAN", "ROBOT"}
    assert view.laser and not view.joints and len(view.confidence[0]) > 100
    out = render_jexo(view, tmp_path / "jexo.png", at=4.9)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
