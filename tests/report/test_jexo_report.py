"""`pcrc report` on a shipped Jexo bag: one figure with F_H, F_G, F_R, authority and events."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from pcrc_nodes.cli.report import report

BAGS = Path(__file__).resolve().parents[2] / "bags"


def test_report_of_a_jexo_bag_draws_the_one_axis_figure(tmp_path: Path) -> None:
    """The Jexo bag gets jexo.png and lists the replayed A3 handovers."""
    r = CliRunner().invoke(report, [str(BAGS / "jexo_disturbance"), "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "jexo.png").stat().st_size > 10_000
    assert "-> HUMAN (A3)" in r.output
    assert (tmp_path / "index.html").read_text(encoding="utf-8").count("<li>") >= 4


def test_report_of_a_bag_with_bad_messages_lists_the_rejections(tmp_path: Path) -> None:
    """The messages the assist node rejects are left out and listed, by input and reason."""
    from tests.helpers.jexo_faults import faulted_bag

    bag, want = faulted_bag(tmp_path)
    r = CliRunner().invoke(report, [str(bag), "-o", str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    line = next(x for x in r.output.splitlines() if "rejected as the assist node" in x)
    assert line.startswith(f"{sum(want.values())} input message(s) rejected")
    assert all(f"{k} {n}" in line for k, n in want.items())
    assert line in (tmp_path / "out" / "index.html").read_text(encoding="utf-8")
