"""The cell kinds: the one registry through which view, report, bags, the CLI and the benchmarks
reach a kind of cell (its geometry and frames, its Foxglove layout, its figures, its report, its
shipped scenarios and how they are recorded and checked), instead of special-casing one.

Two kinds ship:

- ``role_change``, the confidence chain of the thesis (trackers, aggregator, arbiter) in the
  ANBOT grit-blasting, smart hoist and teleoperated maze cells: the default kind;
- ``jexo``, the Jexo exoskeleton cell (grip reactions and the assist rules, with the chain).

A kind is recognised from a bag's or a graph's topics (a topic only that kind has,
``marker_topic``), from a cell (an executable only that kind runs, ``executables``) or from a
scenario key. Its parts are named ``"module:attribute"`` and imported when first used: the
registry sits below the packages that implement them (view, report, bags), which import it.
A new kind of cell is one more `Kind` here and its parts in those packages.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "JEXO",
    "KINDS",
    "ROLE_CHANGE",
    "Kind",
    "for_cell",
    "for_scenario",
    "for_topics",
    "scenario_keys",
]


@dataclass(frozen=True)
class Kind:
    """One kind of cell and where its parts live (``"module:attribute"``, see `part`)."""

    name: str
    #: what it is, for messages and listings
    title: str
    #: the namespace its shipped cells and bags use
    namespace: str
    #: a topic (relative to the namespace) only this kind's bags and graphs carry; None: the
    #: default kind, taken when no other kind's topic is there
    marker_topic: str | None
    #: executables of which a cell of this kind runs at least one
    executables: frozenset[str]
    #: ``(geometry | None) -> view.derive.CellKind``: the robot's geometry and frames
    view: str
    #: ``(ns, plots, states, diagnostics, cell) -> foxglove Layout``: its Foxglove layout
    layout: str
    #: ``(bag, out, at, title, namespace | None) -> Path``: its layout's panels drawn from a bag
    render: str
    #: ``(bag, out, config) -> (index.html, figures, summary lines)``: `pcrc report`
    report: str
    #: ``{key: description}`` of its shipped scenarios
    scenarios: str
    #: ``(key, out, rate) -> (bag, LiveResult)``: record scenario ``key`` live
    record: str
    #: ``(key, bags) -> CheckResult``: replay shipped bag ``key`` in process against its
    #: expectations
    check: str

    def part(self, attribute: str) -> Callable[..., Any]:
        """The callable named by field ``attribute`` (imported on first use)."""
        module, _, path = getattr(self, attribute).partition(":")
        obj: Any = importlib.import_module(module)
        for name in path.split("."):
            obj = getattr(obj, name)
        if not callable(obj):
            raise TypeError(f"kind {self.name}: {attribute} {getattr(self, attribute)!r}")
        return obj  # type: ignore[no-any-return]

    def scenario_table(self) -> Mapping[str, str]:
        """This kind's shipped scenarios: key -> what it runs."""
        table: Mapping[str, str] = self.part("scenarios")()
        return table


ROLE_CHANGE = Kind(
    name="role_change",
    title="role-change chain (ANBOT, smart hoist, teleoperated maze)",
    namespace="/anbot",
    marker_topic=None,
    executables=frozenset({"pcrc-arbiter"}),
    view="pcrc_nodes.view.derive:CellKind.anbot",
    layout="pcrc_nodes.view.layouts:chain_layout",
    render="pcrc_nodes.view.render:render_bag",
    report="pcrc_nodes.report.build:report_bag",
    scenarios="pcrc_nodes.bags.live:scenario_table",
    record="pcrc_nodes.bags.scenarios:record_chain_scenario",
    check="pcrc_nodes.bags.scenarios:check_chain_bag",
)

JEXO = Kind(
    name="jexo",
    title="Jexo exoskeleton cell",
    namespace="/jexo",
    marker_topic="jexo/laser/pose",
    executables=frozenset({"pcrc-jexo-assist", "pcrc-jexo-sim"}),
    view="pcrc_nodes.view.derive:CellKind.jexo",
    layout="pcrc_nodes.view.layouts:jexo_layout",
    render="pcrc_nodes.view.render:render_jexo_bag",
    report="pcrc_nodes.report.jexo:report_bag",
    scenarios="pcrc_nodes.bags.jexo:scenario_table",
    record="pcrc_nodes.bags.jexo:record_scenario",
    check="pcrc_nodes.bags.jexo:check_bag",
)

#: every kind, in the order they are recognised (the default kind last)
KINDS: tuple[Kind, ...] = (JEXO, ROLE_CHANGE)


def for_topics(topics: Collection[str], namespace: str | None = None) -> Kind:
    """The kind of a bag or graph with these (absolute) topics: the first kind whose marker
    topic is there (under ``namespace``, or under any namespace when None), else the default."""
    ns = None if namespace is None else namespace.rstrip("/")
    for kind in KINDS:
        m = kind.marker_topic
        if m is None:
            continue
        if ns is not None and f"{ns}/{m}" in topics:
            return kind
        if ns is None and any(t == f"/{m}" or t.endswith(f"/{m}") for t in topics):
            return kind
    return default()


def for_cell(executables: Iterable[str]) -> Kind | None:
    """The kind of a cell that runs these executables; None if it runs no kind's (a cell of
    drivers and extractors alone, without a chain)."""
    have = set(executables)
    return next((k for k in KINDS if k.executables & have), None)


def for_scenario(key: str) -> Kind | None:
    """The kind whose shipped scenarios include ``key``; None if none does."""
    return next((k for k in KINDS if key in k.scenario_table()), None)


def scenario_keys() -> list[str]:
    """Every shipped scenario key, the default kind's first."""
    return [key for k in reversed(KINDS) for key in k.scenario_table()]


def default() -> Kind:
    """The kind taken when no other's marker topic is there."""
    return next(k for k in KINDS if k.marker_topic is None)
