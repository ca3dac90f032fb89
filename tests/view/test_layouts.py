"""The shipped Foxglove layouts: one per cell, equal to what the code writes, and every plot
and state-transition path names a topic and a value that the cell's shipped bags carry."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from pcrc_nodes import cell_kinds
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.view.client import decoder_for
from pcrc_nodes.view.export import bag_namespace, export_bag
from pcrc_nodes.view.layouts import (
    LAYOUT_DIR,
    chain_topics,
    layout_for_cell,
    message_paths,
    panels,
    render,
    share_topics,
    shipped_cells,
)

ROOT = Path(__file__).resolve().parents[2]
BAGS = sorted(
    p
    for p in (ROOT / "bags").iterdir()
    if p.is_dir()
    and yaml.safe_load(p.with_suffix(".expect.yaml").read_text())["cell"] in shipped_cells()
)


def _kind(cell: str) -> cell_kinds.Kind | None:
    return cell_kinds.for_cell(n.executable for n in load_cell(cell)[0].nodes)


_PATH = re.compile(r"^(?P<topic>/[\w/]+)\.(?P<rest>.+)$")
_INDEX = re.compile(r"^position\[(\d+)\]$")
_TOKEN = re.compile(r"\[:\]\{[^}]*\}|\[\d+\]|\w+")
_FILTER = re.compile(r'^\[:\]\{(?P<field>\w+)=="(?P<value>[^"]*)"\}$')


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


def _topic(path: str) -> str:
    return _PATH.match(path)["topic"]


def _resolve(msg: Any, rest: str) -> Any:
    """A Foxglove message path's value: fields, [i], and [:]{key=="k"} filters."""
    for token in _TOKEN.findall(rest):
        if token.startswith("[:]{"):
            key = _FILTER.match(token)
            msg = next(x for x in msg if getattr(x, key["field"]) == key["value"])
        elif token.startswith("["):
            msg = msg[int(token[1:-1])]
        else:
            msg = msg[token] if isinstance(msg, dict) else getattr(msg, token)
    return msg


def _first_messages(mcap_file: Path, topics: set[str]) -> tuple[set[str], dict[str, Any]]:
    """The file's topics, and the first message of each of ``topics`` (ros2msg through
    Foxglove's decoder, protobuf through its schema, JSON as JSON)."""
    first: dict[str, Any] = {}
    with mcap_file.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        present = {c.topic for c in summary.channels.values()}
        factory = DecoderFactory()
        for schema, channel, message in reader.iter_messages(topics=sorted(topics & present)):
            if channel.topic in first:
                if len(first) == len(topics & present):
                    break
                continue
            if channel.message_encoding == "json":
                first[channel.topic] = json.loads(message.data)
            elif channel.message_encoding == "protobuf":
                decode = decoder_for(
                    {
                        "encoding": "protobuf",
                        "schemaEncoding": schema.encoding,
                        "schemaName": schema.name,
                        "schema": base64.b64encode(schema.data).decode(),
                    }
                )
                first[channel.topic] = decode(message.data)
            else:
                decode = factory.decoder_for(channel.message_encoding, schema)
                first[channel.topic] = decode(message.data)
    return present, first


def _layout_topics(layout: Any) -> set[str]:
    """The topics of the layout's image and 3-D panels."""
    out = set()
    for panel in panels(layout):
        config = getattr(panel, "config", None)
        image = getattr(getattr(config, "image_mode", None), "image_topic", None)
        if image:
            out.add(image)
        out |= set(getattr(config, "topics", None) or {})
    return out


def test_jexo_layout_has_the_panels() -> None:
    """The Jexo's: plots (C, C̄, φ a and grip, Ω), F_H and F_R in N with F_G on the right axis
    of the same plot, authority transitions, the raw grip frame through a colour map, 3-D scene
    of the Jexo's derived channels, diagnostics."""
    layout = layout_for_cell("jexo_assist")
    assert _types("jexo_assist") == {
        "Plot",
        "StateTransitions",
        "DiagnosticsSummary",
        "ThreeDee",
        "Image",
    }
    labels = {label for _, label in message_paths(layout)}
    assert {"C", "C̄", "φ a", "φ grip", "Ω", "authority", "reason"} <= labels
    forces = next(p for p in panels(layout) if p.title and p.title.startswith("F_H"))
    right = {s.label for s in forces.config.paths if s.use_right_y_axis}
    left = {s.label for s in forces.config.paths if not s.use_right_y_axis}
    assert right == {"F_G"} and left == {"F_H x", "F_H y", "F_R x", "F_R y"}
    (image,) = [p for p in panels(layout) if json.loads(p.to_json())["panelType"] == "Image"]
    assert image.config.image_mode.image_topic == "/jexo/grip/frame"
    assert image.config.image_mode.color_mode == "colormap"
    (scene,) = [p for p in panels(layout) if json.loads(p.to_json())["panelType"] == "ThreeDee"]
    assert "/jexo/view/scene" in scene.config.topics


@pytest.mark.parametrize("bag", BAGS, ids=[b.name for b in BAGS])
def test_layout_paths_resolve_in_shipped_bag(bag: Path, tmp_path: Path) -> None:
    """Each path's topic is in the bag (its namespace resolved from the bag, as the bag reader
    does, so bags recorded with and without the cell's namespace both open), each path
    resolves to a value in the topic's first message (read with Foxglove's MCAP reader), and
    each position[i] carries the label's value name. The derived ``view/`` channels are read
    from the bag exported by ``pcrc view --bag``; only a chain the cell does not run yet
    (the Jexo's C, Ω) may be absent."""
    cell = yaml.safe_load(bag.with_suffix(".expect.yaml").read_text())["cell"]
    layout = layout_for_cell(cell)
    cell_ns = load_cell(cell)[0].namespace.rstrip("/")
    (mcap_file,) = bag.glob("*.mcap")
    with mcap_file.open("rb") as f:
        bag_topics = {c.topic for c in make_reader(f).get_summary().channels.values()}
    ns = bag_namespace(bag_topics, cell_ns)

    def here(topic: str) -> str:
        return ns + topic[len(cell_ns) :] if topic.startswith(cell_ns + "/") else topic

    paths = [
        (here(_topic(p)), p[len(_topic(p)) + 1 :], label) for p, label in message_paths(layout)
    ]
    wanted = {t for t, _, _ in paths}
    if (
        _kind(cell) is cell_kinds.JEXO
    ):  # its 3-D scene and grip image too (the ANBOT's: tests/view/test_export)
        wanted |= {here(t) for t in _layout_topics(layout) if not t.endswith("/view/markers")}
    if any("/view/" in t for t in wanted):
        mcap_file = export_bag(bag, tmp_path / "export.mcap", namespace=ns).path
    present, first = _first_messages(mcap_file, wanted)
    allowed = {here(t) for t in chain_topics(cell) | share_topics(cell)}
    assert wanted - present <= allowed, sorted(wanted - present - allowed)
    for topic in wanted & present:
        assert topic in first, f"{topic}: no message in {bag.name}"
    for topic, rest, label in paths:
        if topic not in first:
            continue
        value = _resolve(first[topic], rest)
        assert value is not None, (topic, rest)
        idx = _INDEX.match(rest)
        if idx is None:
            continue
        names = list(first[topic].name)
        want = label.replace("φ ", "phi.").replace("C̄", "C_bar").replace("Ω", "Omega")
        assert names[int(idx[1])] == want.replace("ω", "omega"), (topic, rest, names)
