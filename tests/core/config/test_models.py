"""Every config model refuses unknown keys, wrong types and out-of-range values with one
located line: file, dotted key, what was expected and what was found."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from pcrc_nodes.bags.expect import load_authority_expectations, load_expectations
from pcrc_nodes.core.config.geometry import load_blasting
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.errors import ConfigError
from pcrc_nodes.launch.cell import ROOT, load_cell
from pcrc_nodes.launch.driver import load_driver

Edit = Callable[[Any], None]

#: kind -> (shipped file, loader)
FILES: dict[str, tuple[str, Callable[[Path], object]]] = {
    "case-study": ("config/anbot_role_change.yaml", load_case_study),
    "case-study-c1": ("config/anbot_grit_blasting.yaml", load_case_study),
    "case-study-jexo": ("config/jexo_assist.yaml", load_case_study),
    "cell": ("config/cells/anbot_role_change.yaml", lambda p: load_cell(str(p))),
    "driver": ("config/drivers/ur_robot_driver.yaml", lambda p: load_driver(str(p))),
    "blasting": ("config/params/anbot.yaml", load_blasting),
    "expectations": ("bags/anbot_exp2.expect.yaml", load_expectations),
    "jexo-expectations": ("bags/jexo_guided.expect.yaml", load_authority_expectations),
}


def _set(path: str, value: object) -> Edit:
    """An edit setting the value at a dotted path (list indices as numbers)."""
    *parents, last = path.split(".")

    def edit(data: Any) -> None:
        for p in parents:
            data = data[int(p)] if isinstance(data, list) else data[p]
        data[int(last) if isinstance(data, list) else last] = value

    return edit


def _rename(path: str, new: str) -> Edit:
    *parents, last = path.split(".")

    def edit(data: Any) -> None:
        for p in parents:
            data = data[int(p)] if isinstance(data, list) else data[p]
        data[new] = data.pop(last)

    return edit


B = "/**/blasting.ros__parameters"
CASES: list[tuple[str, str, Edit, str]] = [
    # case studies
    (
        "cs-unknown-key",
        "case-study",
        _rename("components.a.rewards.0.tau", "taux"),
        "components.a.rewards[0].taux: unknown key; did you mean 'tau'?",
    ),
    (
        "cs-string-for-float",
        "case-study",
        _set("role_change.t_step", "0.1"),
        "role_change.t_step: expected a valid number, got '0.1' (str)",
    ),
    (
        "cs-string-for-bool",
        "case-study",
        _set("components.a.critical", "yes"),
        "components.a.critical: expected a valid boolean, got 'yes' (str; write true or false)",
    ),
    (
        "cs-negative-tau",
        "case-study",
        _set("components.a.penalties.0.tau", -0.2),
        "components.a.penalties[0].tau: expected greater than or equal to 0, got -0.2 (float)",
    ),
    (
        "cs-bad-feature",
        "case-study-c1",
        _set("components.w.penalties.1.feature", "mean"),
        "components.w.penalties[1].feature: expected 'mean_change', 'deviation' or"
        " 'mean_abs_change', got 'mean' (str)",
    ),
    (
        "cs-o0-equals-o1",
        "case-study-jexo",
        _set("components.grip.penalties.0.max_at", 1),
        "components.grip.penalties[0]: 'zero_at' and 'max_at' must differ",
    ),
    (
        "cs-derived-overflow",
        "case-study-c1",
        _set("components.theta.penalties.0.width", 1e100),
        "components.theta.penalties[0]: bell coefficients: (34, 'Numerical result out of range')",
    ),
    (
        "cs-unknown-signal",
        "case-study",
        _set("components.a.penalties.0.input", "path_eror"),
        "components.a.penalties[0].input: unknown signal 'path_eror'; did you mean 'path_error'?",
    ),
    # cells, node entries, compose groups, restart policy
    (
        "cell-unknown-node-key",
        "cell",
        _set("nodes.2.remapings", {"a": "b"}),
        "nodes[2].remapings: unknown key; did you mean 'remappings'?",
    ),
    (
        "cell-string-for-bool",
        "cell",
        _set("use_sim_time", "true"),
        "use_sim_time: expected a valid boolean, got 'true' (str)",
    ),
    (
        "cell-restarts-range",
        "cell",
        _set("restart.max_restarts", 1000),
        "restart.max_restarts: expected less than or equal to 100, got 1000 (int)",
    ),
    (
        "cell-restart-policy",
        "cell",
        _set("restart.policy", "always"),
        "restart.policy: expected 'never' or 'on-failure', got 'always' (str)",
    ),
    (
        "cell-group-key",
        "cell",
        _set("compose", [{"name": "g", "nodes": ["tracker_a"], "restrat": {}}]),
        "compose[0].restrat: unknown key; did you mean 'restart'?",
    ),
    (
        "cell-group-typo",
        "cell",
        _set("compose", [["switches", "aggregater"]]),
        "compose[0].nodes[1]: 'aggregater' is not a node of this cell; did you mean"
        " 'aggregator'? (nodes: switches, blasting, tracker_a, aggregator, arbiter)",
    ),
    (
        "cell-param-mapping",
        "cell",
        _set("nodes.2.parameters.component", {"a": 1}),
        "nodes[2].parameters.component: expected a ROS 2 parameter value (bool, number, string"
        " or a list of one of those), got dict",
    ),
    (
        "cell-unique-names",
        "cell",
        _set("nodes.1.name", "switches"),
        "nodes: node names must be unique, repeated: ['switches']",
    ),
    # driver profiles
    (
        "driver-unknown-key",
        "driver",
        _rename("nodes.pcrc-force.remappings", "remapping"),
        "nodes.pcrc-force.remapping: unknown key; did you mean 'remappings'?",
    ),
    (
        "driver-mixed-list",
        "driver",
        _set("nodes.pcrc-blasting.parameters.base_pose", [0.8, "x"]),
        "nodes.pcrc-blasting.parameters.base_pose: expected a list of bools, of numbers or of"
        " strings (one kind, as ROS 2 arrays), got a list of float, str",
    ),
    # blasting geometry
    (
        "blasting-unknown-key",
        "blasting",
        _rename("/**/blasting.ros__parameters.min_speed", "min_sped"),
        f"{B}.min_sped: unknown key; did you mean 'min_speed'?",
    ),
    (
        "blasting-t-step-range",
        "blasting",
        _set("/**/blasting.ros__parameters.t_step", 0),
        f"{B}.t_step: expected greater than or equal to 0.001, got 0 (int)",
    ),
    (
        "blasting-short-vector",
        "blasting",
        _set("/**/blasting.ros__parameters.wall_origin", [0.0, 0.0]),
        f"{B}.wall_origin: expected at least 3 items, got 2",
    ),
    (
        "blasting-not-unit",
        "blasting",
        _set("/**/blasting.ros__parameters.wall_u", [1.0, 0.0, 0.5]),
        f"{B}: wall: wall axes u and v must be unit vectors",
    ),
    (
        "blasting-huge-axis",  # its norm overflows: refused the same way, without a warning
        "blasting",
        _set("/**/blasting.ros__parameters.wall_u", [1e200, 0.0, 0.0]),
        f"{B}: wall: wall axes u and v must be unit vectors",
    ),
    (
        "blasting-sections",
        "blasting",
        _set("/**/blasting.ros__parameters.path_sections", [1, 2, 3]),
        f"{B}: path_sections: expected one label per path segment (4), got 3",
    ),
    # expectations
    (
        "expect-unknown-key",
        "expectations",
        _rename("role_changes.0.to", "too"),
        "role_changes[0].too: unknown key; did you mean 'to'?",
    ),
    (
        "expect-authority",
        "expectations",
        _set("role_changes.1.to", "robot"),
        "role_changes[1].to: expected 'HUMAN' or 'ROBOT', got 'robot' (str)",
    ),
    (
        "expect-range",
        "expectations",
        _set("min_confidence", 1.5),
        "min_confidence: expected less than or equal to 1, got 1.5 (float)",
    ),
    (
        "expect-string-for-int",
        "expectations",
        _set("ticks", "767"),
        "ticks: expected a valid integer, got '767' (str)",
    ),
    (
        "expect-order",
        "expectations",
        _set("role_changes.1.t", 1.0),
        "role_changes: changes must be in time order: [1] at t = 1.0 is earlier",
    ),
    (
        "expect-span",
        "expectations",
        _set("robot_time", 100.0),
        "robot_time: 100.0 s is longer than the run (76.6 s)",
    ),
    (
        "jexo-rule",
        "jexo-expectations",
        _set("authority_changes.0.rule", "B1"),
        "authority_changes[0].rule: expected a string matching the pattern '^A[0-9]+$'"
        ", got 'B1' (str)",
    ),
]


def _broken(tmp_path: Path, kind: str, edit: Edit) -> Path:
    shipped, _ = FILES[kind]
    data = yaml.safe_load((ROOT / shipped).read_text(encoding="utf-8"))
    edit(data)
    p = tmp_path / Path(shipped).name
    p.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return p


@pytest.mark.parametrize(
    ("kind", "edit", "line"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_broken_file_gives_one_located_line(
    tmp_path: Path, kind: str, edit: Edit, line: str
) -> None:
    """The error has the expected line: file, dotted key, expected and found (and nothing
    on the way, such as a numpy warning)."""
    path = _broken(tmp_path, kind, edit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ConfigError) as info:
            FILES[kind][1](path)
    lines = str(info.value).splitlines()
    assert f"{path}: {line}" in lines, lines


@pytest.mark.parametrize("kind", sorted(FILES))
def test_unknown_top_level_key_is_refused(tmp_path: Path, kind: str) -> None:
    """Every kind refuses a key it does not know, and says which keys it allows or means."""
    path = _broken(tmp_path, kind, _set("colour", "blue"))
    if kind == "blasting":  # a parameter file may hold any node: the key is a section
        path = _broken(tmp_path, kind, _set("/**/blasting.ros__parameters.colour", "blue"))
    with pytest.raises(ConfigError, match=r"colour: unknown key; allowed: ") as info:
        FILES[kind][1](path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    ("kind", "edit"),
    [
        ("case-study", _set("role_change.horizon", 2)),
        ("case-study", _set("components.a.penalties.0.c", 0)),
        ("blasting", _set("/**/blasting.ros__parameters.wall_origin", [0, 0, 0])),
        ("expectations", _set("role_changes.0.t", 17)),
    ],
)
def test_yaml_ints_are_accepted_where_floats_are_expected(
    tmp_path: Path, kind: str, edit: Edit
) -> None:
    """Strict, but an int for a float is no coercion (nothing is lost): it loads."""
    FILES[kind][1](_broken(tmp_path, kind, edit))


@pytest.mark.parametrize("kind", sorted(FILES))
def test_shipped_file_loads_unchanged(kind: str) -> None:
    """The shipped file of each kind loads as it is."""
    FILES[kind][1](ROOT / FILES[kind][0])
