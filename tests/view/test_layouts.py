"""The shipped Foxglove layouts: one per cell, equal to what the code writes, and every plot
and state-transition path names a topic and a value that the cell's shipped bags carry."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from pcrc_nodes.view.layouts import (
    LAYOUT_DIR,
    layout_for_cell,
    message_paths,
    panels,
    render,
    shipped_cells,
)

ROOT = Path(__file__).resolve().parents[2]
BAGS = sorted(
    p
    for p in (ROOT / "bags").iterdir()
    if p.is_dir()
    and yaml.safe_load(p.with_suffix(".expect.yaml").read_text())["cell"] in shipped_cells()
)
_PATH = re.compile(r"^(?P<topic>/[\w/]+)\.(?P<rest>.+)$")
_INDEX = re.compile(r"^position\[(\d+)\]$")


@pytest.mark.parametrize("cell", shipped_cells())
def test_shipped_layout_is_generated(cell: str) -> None:
    """config/foxglove/<cell>.json is exactly what layouts.py writes (no hand edits)."""
    assert (LAYOUT_DIR / f"{cell}.json").read_text(encoding="utf-8") == render(
        layout_for_cell(cell)
    )


def _types(cell: str) -> set[str]:
    return {json.loads(p.to_json())["panelType"] for p in panels(layout_for_cell(cell))}


def test_anbot_layouts_have_the_panels() -> None:
    """Plots, state transitions, diagnostics and 3-D for ANBOT; the grip image where a grip
    publisher runs, through a colour map; the hoist has no robot arm and no grip."""
    assert _types("anbot_grit_blasting_grip") == {
        "Plot",
        "StateTransitions",
        "DiagnosticsSummary",
        "ThreeDee",
        "Image",
    }
    grip = next(
        p
        for p in panels(layout_for_cell("anbot_grit_blasting_grip"))
        if p.title and "TMMAS" in p.title
    )
    assert grip.config.image_mode.color_mode == "colormap"
    assert _types("smart_hoist") == {"Plot", "StateTransitions", "DiagnosticsSummary"}


@pytest.mark.parametrize("bag", BAGS, ids=[b.name for b in BAGS])
def test_layout_paths_resolve_in_shipped_bag(bag: Path) -> None:
    """Each path's topic is in the bag, and each position[i] carries the label's value name
    (read with Foxglove's MCAP reader from the bag's first message on the topic)."""
    cell = yaml.safe_load(bag.with_suffix(".expect.yaml").read_text())["cell"]
    paths = message_paths(layout_for_cell(cell))
    first: dict[str, object] = {}
    (mcap_file,) = bag.glob("*.mcap")
    with mcap_file.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = {c.topic for c in reader.get_summary().channels.values()}
        wanted = {_PATH.match(p)["topic"] for p, _ in paths}
        assert wanted <= topics, sorted(wanted - topics)
        for _s, channel, _m, decoded in reader.iter_decoded_messages(topics=sorted(wanted)):
            first.setdefault(channel.topic, decoded)
            if len(first) == len(wanted):
                break
    for path, label in paths:
        m = _PATH.match(path)
        idx = _INDEX.match(m["rest"])
        if idx is None:
            continue
        names = list(first[m["topic"]].name)
        want = label.replace("φ ", "phi.").replace("C̄", "C_bar").replace("Ω", "Omega")
        assert names[int(idx[1])] == want.replace("ω", "omega"), (path, names)
