"""The four shipped case studies against the thesis, and config validation."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import pytest
import yaml

from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study, parse_case_study
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot
from pcrc_nodes.core.model.windows import Feature
from pcrc_nodes.errors import ConfigError

CONFIG = Path(__file__).resolve().parents[3] / "config"
C1, C2, C3, C4 = "anbot_grit_blasting", "smart_hoist", "teleop_maze", "anbot_role_change"


def _case(name: str) -> CaseStudy:
    return load_case_study(CONFIG / f"{name}.yaml")


class Printed(NamedTuple):
    """A penalty as the thesis prints it (SPEC §4), with the conditions it states."""

    config: str
    component: str
    index: int
    signal: str
    feature: Feature | None
    tau: float
    c: float
    s: float
    zero_at: float
    max_at: float


#: Every logistic penalty of SPEC §4: printed c and s, and the stated conditions.
LOGISTICS = [
    Printed(C1, "w", 0, "manipulability", None, 0.1, 0.1, -58.89, 0.15, 0.05),
    Printed(C1, "w", 1, "manipulability", Feature.MEAN_CHANGE, 0.1, -0.01, -588.89, -0.005, -0.015),
    Printed(C1, "F", 0, "force", None, 0.1, 75, 0.1178, 50, 100),
    Printed(C1, "F", 1, "force", Feature.DEVIATION, 0.1, 30, 0.2944, 20, 40),
    Printed(C1, "theta", 1, "blasting_angle", Feature.MEAN_ABS_CHANGE, 0.1, 3.5, 5.8889, 3, 4),
    Printed(C1, "p", 0, "path_variation", None, 0.1, 67.5, 0.1309, 45, 90),
    Printed(C1, "p", 1, "path_variation", Feature.DEVIATION, 0.1, 60, 0.09148, 30, 90),
    Printed(C2, "a", 0, "acceleration", None, 0.1, 3, 2.94, 2, 4),
    Printed(C2, "v", 0, "velocity", None, 0.1, 2.12, 4.46, 1.46, 2.77),
    Printed(C2, "F", 0, "handle_force", None, 0.1, 15, 0.588, 10, 20),
    Printed(C2, "delta", 0, "distance_left", None, 0.05, 0.25, -11.78, 0.5, 0),
    Printed(C2, "delta", 1, "distance_right", None, 0.05, 0.25, -11.78, 0.5, 0),
    Printed(C3, "f", 0, "feedback_force", None, 0.1, 6, 0.98, 3, 9),
    Printed(C3, "D", 0, "control_error", None, 0.1, 0.2, 29.44, 0.1, 0.3),
    Printed(C4, "a", 0, "path_error", None, 0.2, 0.075, 117.778, 0.05, 0.1),
]

#: Printed coefficients that SPEC §6 lists as errata: kept, and off by more than 1 %.
ERRATA = {(C1, "p", 1, "s")}

_ID = "{0.config}.{0.component}.penalties[{0.index}]".format


@pytest.mark.parametrize("row", LOGISTICS, ids=_ID)
def test_printed_logistic_is_shipped(row: Printed) -> None:
    """The config carries the thesis's printed c, s, tau, signal and stated conditions."""
    spec = _case(row.config).components[row.component].penalties[row.index]
    assert spec.shape == "logistic"
    assert (spec.input, spec.feature) == (row.signal, row.feature)
    assert (spec.tau, spec.c, spec.s) == (row.tau, row.c, row.s)
    assert (spec.zero_at, spec.max_at) == (row.zero_at, row.max_at)
    shape = spec.build_shape()
    assert isinstance(shape, Logistic)
    assert (shape.c, shape.s) == (row.c, row.s)  # the printed values win


@pytest.mark.parametrize("row", LOGISTICS, ids=_ID)
def test_printed_logistic_matches_its_conditions(row: Printed) -> None:
    """Printed c and s lie within 1 % of the values derived from the stated conditions."""
    derived = Logistic.from_conditions(row.tau, row.zero_at, row.max_at)
    for name, printed, value in (("c", row.c, derived.c), ("s", row.s, derived.s)):
        if (row.config, row.component, row.index, name) in ERRATA:
            assert printed != pytest.approx(value, rel=0.01)
        else:
            assert printed == pytest.approx(value, rel=0.01), name


def test_bell_is_shipped_and_h_matches_width() -> None:
    """C1 theta bell: d 60, g 6, h 1 247 730 000 printed; w = 20 gives the same h."""
    spec = _case(C1).components["theta"].penalties[0]
    assert (spec.shape, spec.input, spec.tau) == ("bell", "blasting_angle", 0.1)
    assert (spec.d, spec.g, spec.h, spec.width) == (60, 6, 1_247_730_000, 20)
    derived = spec.derived_shape()
    assert isinstance(derived, Bell)
    assert derived.h == pytest.approx(1_247_730_000, rel=0.01)
    assert derived.h == pytest.approx(1_247_730_000, rel=1e-4)


def test_table_covers_every_shipped_logistic_and_bell() -> None:
    """Each logistic or bell term in config/ has its row above, so none escapes the check."""
    pinned = {(r.config, r.component, "penalties", r.index) for r in LOGISTICS}
    pinned.add((C1, "theta", "penalties", 0))
    found = set()
    for name in (C1, C2, C3, C4):
        for cname, comp in _case(name).components.items():
            for kind in ("rewards", "penalties"):
                for i, spec in enumerate(getattr(comp, kind)):
                    if spec.shape in ("logistic", "bell"):
                        found.add((name, cname, kind, i))
                        assert spec.derived_shape() is not None, "conditions not recorded"
    assert found == pinned


# --- SPEC §6 errata, tested as errata ---


def _c1_w_penalty(o: float) -> float:
    return _case(C1).components["w"].penalties[0].build_shape()(o)


def test_erratum_4_13_corrected_penalty() -> None:
    """(4.13) corrected: no penalty above 0.15, maximum at 0.05 (0.1 / (1 + e^(58.89 (w - 0.1))))."""
    shape = _case(C1).components["w"].penalties[0].build_shape()
    assert shape(0.15) == pytest.approx(0.005, rel=0.01)
    assert shape(0.05) == pytest.approx(0.095, rel=0.01)
    assert shape(0.25) < 0.0002
    for w in (0.02, 0.08, 0.12, 0.2):
        assert shape(w) == pytest.approx(0.1 / (1 + math.exp(58.89 * (w - 0.1))))


def test_erratum_4_13_misprint_would_invert_it() -> None:
    """(4.13) as printed, 0.1 (1 - 1/(1 + e^(58.89 (w - 0.1)))), would be maximal at 0.15."""

    def misprint(w: float) -> float:
        return 0.1 * (1 - 1 / (1 + math.exp(58.89 * (w - 0.1))))

    assert misprint(0.15) == pytest.approx(0.095, rel=0.01)
    assert misprint(0.05) == pytest.approx(0.005, rel=0.01)
    assert _c1_w_penalty(0.15) < misprint(0.15) / 10
    assert _c1_w_penalty(0.2) != pytest.approx(misprint(0.2), rel=0.5)


def test_erratum_4_15_dw_conditions() -> None:
    """(4.16) is right: none at dw = -0.005, maximum at -0.015 (4.15 swaps the conditions)."""
    shape = _case(C1).components["w"].penalties[1].build_shape()
    assert shape(-0.005) == pytest.approx(0.005, rel=0.01)
    assert shape(-0.015) == pytest.approx(0.095, rel=0.01)
    assert shape(0.0) < shape(-0.01) < shape(-0.02)
    swapped = Logistic.from_conditions(0.1, -0.015, -0.005)
    assert swapped.s == pytest.approx(588.89, rel=0.01)  # the opposite sign of the printed -588.89


def test_erratum_4_18_rewards_are_001() -> None:
    """(4.18) misprints the reward as 0.1; every C1 reward is 0.01 per step (4.8)."""
    for cname, comp in _case(C1).components.items():
        assert [r.tau for r in comp.rewards] == [0.01], cname
        assert all(r.shape == "constant" for r in comp.rewards)


def test_erratum_4_36_printed_s_gives_six_percent() -> None:
    """(4.36) s = 0.09148 gives about 6 % of tau at dp = 30 (not 5 %), and is kept as printed."""
    spec = _case(C1).components["p"].penalties[1]
    assert spec.s == 0.09148
    shape = spec.build_shape()
    assert shape(30) / 0.1 == pytest.approx(0.06, abs=0.002)
    assert shape(30) / 0.1 != pytest.approx(0.05, abs=0.005)
    derived = spec.derived_shape()
    assert isinstance(derived, Logistic)
    assert derived.s == pytest.approx(math.log(19) / 30)
    assert derived(30) == pytest.approx(0.005)


def test_erratum_4_46_c_rounds_2_115() -> None:
    """(4.46) c = 2.12 rounds the derived 2.115; the printed value is kept."""
    spec = _case(C2).components["v"].penalties[0]
    assert spec.c == 2.12
    derived = spec.derived_shape()
    assert isinstance(derived, Logistic)
    assert derived.c == pytest.approx(2.115)
    assert spec.build_shape().c == 2.12  # the printed value is the one used
    assert abs(derived.c - 2.12) <= 0.005 + 1e-12  # a rounding, not a different condition


# --- rewards, other penalties, confidence and role change of each case study ---


def test_c1_rewards_penalties_and_enabling() -> None:
    """C1: reward 0.01, tau 0.1; w and F enabled by Bm, theta and p by Bm Bb."""
    case = _case(C1)
    enables = {n: [str(c) for c in case.fluid_place(n).terms[0].enable] for n in case.components}
    assert enables == {
        "w": ["bm >= 0.5"],
        "F": ["bm >= 0.5"],
        "theta": ["bm >= 0.5", "bb >= 0.5"],
        "p": ["bm >= 0.5", "bb >= 0.5"],
    }
    for name, comp in case.components.items():
        assert all(p.tau == 0.1 for p in comp.penalties), name
        assert len(comp.penalties) == 2, name
        place = case.fluid_place(name)
        assert {str(c) for t in place.terms for c in t.enable} == set(enables[name])


def test_c2_impact_and_rewards() -> None:
    """C2: impact empties in one step with no reward; a, v, F, delta earn 0.01 per step."""
    case = _case(C2)
    impact = case.components["i"]
    assert impact.critical and not impact.rewards
    assert [(p.shape, p.tau, p.enable) for p in impact.penalties] == [("constant", 1.0, ["impact"])]
    for name in ("a", "v", "F", "delta"):
        assert [r.tau for r in case.components[name].rewards] == [0.01], name
    assert case.components["a"].penalties[0].absolute
    assert case.components["delta"].enable == ["handle_force > 1.0"]


def test_c3_progress_terms() -> None:
    """C3: 0.005 per step over the expert's 8 s / 16.5 s, one-shot 0.6 entering section 2."""
    case = _case(C3)
    p = case.fluid_place("p")
    shapes = [t.shape for t in p.terms]
    assert shapes == [OneShot(0.6), Constant(0.005), Constant(0.005)]
    assert [[str(c) for c in t.enable] for t in p.terms] == [
        ["section >= 2"],
        ["section == 1", "section_time > 8"],
        ["section == 2", "section_time > 16.5"],
    ]
    for name in ("D", "f"):
        assert case.components[name].enable == ["in_environment"]
        assert [r.tau for r in case.components[name].rewards] == [0.01]


def test_c4_reward_and_enabling() -> None:
    """C4: reward 0.02 and the 0.2 logistic penalty, both enabled by Bm Bb (5.20)."""
    comp = _case(C4).components["a"]
    assert comp.critical and comp.initial == 1.0
    assert [(r.shape, r.tau) for r in comp.rewards] == [("constant", 0.02)]
    assert comp.enable == ["bm", "bb"]


def _phis(names: list[str], k: int) -> dict[str, float]:
    return {n: ((k * 7 + 3 * i) % 11) / 10 for i, n in enumerate(names)}


CONFIDENCE: dict[str, Callable[[dict[str, float]], float]] = {
    C1: lambda p: p["w"] * (0.3 + 0.7 * (0.4 * p["theta"] + 0.4 * p["p"] + 0.2 * p["F"])),
    C2: lambda p: (0.2 * p["v"] + 0.2 * p["F"] + 0.6 * p["delta"]) * p["i"] * p["a"],
    C3: lambda p: 0.5 * p["D"] + 0.3 * p["f"] + 0.2 * p["p"],
    C4: lambda p: p["a"],
}


@pytest.mark.parametrize("name", [C1, C2, C3, C4])
def test_confidence_equation(name: str) -> None:
    """C1 (4.38), C2 (4.52), C3 (4.61) and C4 (5.22) as printed."""
    case = _case(name)
    model = case.confidence_model()
    for k in range(12):
        phi = _phis(list(case.components), k)
        assert model(phi) == pytest.approx(CONFIDENCE[name](phi))


@pytest.mark.parametrize(("name", "c_thresh"), [(C1, 0.7), (C2, 0.8), (C3, 0.4), (C4, 0.7)])
def test_role_change_parameters(name: str, c_thresh: float) -> None:
    """Table 5.1 thresholds; (5.23) maxima, gains, step and horizon."""
    p = _case(name).role_change.params()
    assert p.c_thresh == c_thresh
    assert (p.w1max, p.w2max, p.w3max) == (100, 100, 100)
    assert (p.alpha, p.beta, p.t_step, p.horizon) == (-0.366, -7.33, 0.1, 2.0)


@pytest.mark.parametrize(
    ("name", "signals"),
    [
        (C4, {"path_error", "bm", "bb"}),
        (
            C2,
            {
                "velocity",
                "acceleration",
                "handle_force",
                "distance_left",
                "distance_right",
                "impact",
            },
        ),
        (
            C1,
            {"manipulability", "force", "blasting_angle", "path_variation", "bm", "bb"},
        ),
        (C3, {"control_error", "feedback_force", "section", "section_time", "in_environment"}),
    ],
)
def test_signal_names_are_the_public_interface(name: str, signals: set[str]) -> None:
    """The raw signals each case study declares, and reads, are exactly these."""
    case = _case(name)
    assert set(case.signals) == signals
    assert Pipeline(case).signals == signals


def test_role_change_gains_can_be_derived() -> None:
    """alpha_at / beta_at derive the gains from 95 % at a fraction of the range."""
    data = _raw(C4)
    data["role_change"] = {"c_thresh": 0.7, "alpha_at": 0.9, "beta_at": 0.95}
    p = parse_case_study(data).role_change.params()
    assert p.beta == pytest.approx(-7.33, rel=1e-3)
    assert p.alpha == pytest.approx(-0.366, rel=1e-3)


# --- validation: every broken config raises ConfigError naming file, key and reason ---


def _raw(name: str) -> dict[str, Any]:
    data = yaml.safe_load((CONFIG / f"{name}.yaml").read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return data


def _broken(tmp_path: Path, name: str, edit: Callable[[dict[str, Any]], None]) -> Path:
    data = _raw(name)
    edit(data)
    path = tmp_path / f"broken_{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _set(keys: str, value: Any) -> Callable[[dict[str, Any]], None]:
    """An edit setting the dotted path ``keys`` (integers index lists)."""

    def edit(data: dict[str, Any]) -> None:
        *head, last = [int(k) if k.isdigit() else k for k in keys.split(".")]
        node: Any = data
        for k in head:
            node = node[k]
        node[last] = value

    return edit


def _drop(keys: str) -> Callable[[dict[str, Any]], None]:
    def edit(data: dict[str, Any]) -> None:
        *head, last = keys.split(".")
        node: Any = data
        for k in head:
            node = node[int(k) if k.isdigit() else k]
        del node[last]

    return edit


def _no_coefficients(data: dict[str, Any]) -> None:
    term = data["components"]["a"]["penalties"][0]
    for k in ("c", "s", "zero_at", "max_at"):
        del term[k]


def _no_bell_h(data: dict[str, Any]) -> None:
    term = data["components"]["theta"]["penalties"][0]
    del term["h"], term["width"]


BROKEN = [
    # (id, config, edit, key the message must name, reason it must give)
    (
        "unknown-input",
        C4,
        _set("components.a.penalties.0.input", "speed"),
        "components.a.penalties[0].input",
        "unknown signal 'speed'",
    ),
    (
        "unknown-enable",
        C4,
        _set("components.a.enable", ["bm", "bx"]),
        "components.a.enable",
        "unknown signal 'bx'",
    ),
    (
        "unknown-term-enable",
        C3,
        _set("components.p.rewards.0.enable", ["sector >= 2"]),
        "components.p.rewards[0].enable",
        "unknown signal 'sector'",
    ),
    (
        "bad-condition",
        C4,
        _set("components.a.enable", ["bm >> 1"]),
        "components.a",
        "is not 'signal' or 'signal OP number'",
    ),
    (
        "bad-shape",
        C4,
        _set("components.a.penalties.0.shape", "gaussian"),
        "components.a.penalties[0].shape",
        "'gaussian'",
    ),
    (
        "missing-logistic-coefficients",
        C4,
        _no_coefficients,
        "components.a.penalties[0]",
        "needs 'c' and 's', or 'zero_at' and 'max_at'",
    ),
    (
        "missing-bell-h",
        C1,
        _no_bell_h,
        "components.theta.penalties[0]",
        "needs 'd', 'g' and 'h' or 'width'",
    ),
    (
        "logistic-without-input",
        C4,
        _drop("components.a.penalties.0.input"),
        "components.a.penalties[0]",
        "needs 'input'",
    ),
    (
        "negative-tau",
        C4,
        _set("components.a.rewards.0.tau", -0.02),
        "components.a.rewards[0].tau",
        "greater than or equal to 0",
    ),
    (
        "nan-coefficient",
        C4,
        _set("components.a.penalties.0.s", float("nan")),
        "components.a.penalties[0].s",
        "finite",
    ),
    (
        "string-coefficient",
        C4,
        _set("components.a.penalties.0.c", "seventy"),
        "components.a.penalties[0].c",
        "valid number",
    ),
    (
        "typo-key",
        C4,
        _set("components.a.penalty", []),
        "components.a.penalty",
        "unknown key; did you mean 'penalties'?",
    ),
    (
        "no-terms",
        C4,
        _set("components.a", {"critical": True}),
        "components.a",
        "at least one reward or penalty",
    ),
    (
        "initial-out-of-range",
        C4,
        _set("components.a.initial", 1.5),
        "components.a.initial",
        "less than or equal to 1",
    ),
    (
        "weights-missing-component",
        C1,
        _set("confidence.weights", {"theta": 0.5, "p": 0.5}),
        "confidence.weights",
        "exactly the non-critical components ['F', 'p', 'theta']",
    ),
    (
        "weights-name-critical",
        C1,
        _set("confidence.weights", {"theta": 0.4, "p": 0.4, "F": 0.1, "w": 0.1}),
        "confidence.weights",
        "exactly the non-critical components",
    ),
    (
        "weights-on-critical-only",
        C4,
        _set("confidence.weights", {"a": 1.0}),
        "confidence.weights",
        "exactly the non-critical components []",
    ),
    (
        "weights-sum",
        C3,
        _set("confidence.weights", {"D": 0.5, "f": 0.3, "p": 0.3}),
        "confidence",
        "sum to 1.1, expected 1",
    ),
    (
        "c-min-range",
        C1,
        _set("confidence.c_min", 1.3),
        "confidence.c_min",
        "less than or equal to 1",
    ),
    (
        "c-min-one-no-critical",
        C3,
        _set("confidence.c_min", 1.0),
        "confidence",
        "could never change",
    ),
    ("c-thresh-zero", C4, _set("role_change.c_thresh", 0.0), "role_change", "c_thresh = 0.0"),
    ("c-thresh-half", C4, _set("role_change.c_thresh", 0.5), "role_change", "c_thresh = 0.5"),
    ("c-thresh-one", C4, _set("role_change.c_thresh", 1.0), "role_change", "c_thresh = 1.0"),
    ("c-thresh-above", C4, _set("role_change.c_thresh", 1.2), "role_change", "c_thresh = 1.2"),
    ("c-thresh-below", C4, _set("role_change.c_thresh", -0.3), "role_change", "c_thresh = -0.3"),
    (
        "alpha-twice",
        C4,
        _set("role_change.alpha_at", 0.9),
        "role_change",
        "exactly one of 'alpha' and 'alpha_at'",
    ),
    ("alpha-positive", C4, _set("role_change.alpha", 0.366), "role_change.alpha", "less than 0"),
    ("missing-role-change", C4, _drop("role_change"), "role_change", "required key is missing"),
    ("missing-signals", C4, _drop("signals"), "signals", "required key is missing"),
    ("no-components", C4, _set("components", {}), "components", "at least one component"),
]


@pytest.mark.parametrize(
    ("name", "edit", "key", "reason"), [b[1:] for b in BROKEN], ids=[b[0] for b in BROKEN]
)
def test_broken_config_names_file_key_and_reason(
    tmp_path: Path, name: str, edit: Callable[[dict[str, Any]], None], key: str, reason: str
) -> None:
    """A broken config raises ConfigError naming the file, the key and the reason."""
    path = _broken(tmp_path, name, edit)
    with pytest.raises(ConfigError) as info:
        load_case_study(path)
    msg = str(info.value)
    assert str(path) in msg
    assert key in msg
    assert reason in msg


def test_bad_yaml_names_file_and_position(tmp_path: Path) -> None:
    """Unparseable YAML raises ConfigError naming the file and where it broke."""
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nsignals: {a: [1, 2\ncomponents: {}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid YAML") as info:
        load_case_study(path)
    assert str(path) in str(info.value)
    assert "line" in str(info.value)


@pytest.mark.parametrize(
    ("text", "kind"), [("- a\n- b\n", "list"), ("42\n", "int"), ("", "NoneType")]
)
def test_non_mapping_top_level(tmp_path: Path, text: str, kind: str) -> None:
    """A YAML file that is not a mapping raises ConfigError naming the file and what it got."""
    path = tmp_path / "list.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(
        ConfigError, match=f"expected a mapping at the top level, got {kind}"
    ) as info:
        load_case_study(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    """A config that cannot be read raises ConfigError naming it."""
    path = tmp_path / "absent.yaml"
    with pytest.raises(ConfigError, match="cannot read") as info:
        load_case_study(path)
    assert str(path) in str(info.value)


def test_every_error_is_reported(tmp_path: Path) -> None:
    """Several independent mistakes are all listed, one line each."""

    def edit(data: dict[str, Any]) -> None:
        data["components"]["a"]["rewards"][0]["tau"] = -1
        data["role_change"]["w1max"] = 0

    path = _broken(tmp_path, C4, edit)
    with pytest.raises(ConfigError) as info:
        load_case_study(path)
    lines = str(info.value).splitlines()
    assert len(lines) == 2
    assert all(line.startswith(f"{path}: ") for line in lines)
    assert any("components.a.rewards[0].tau" in line for line in lines)
    assert any("role_change.w1max" in line for line in lines)


def test_parse_names_its_source() -> None:
    """parse_case_study names the source it was given."""
    with pytest.raises(ConfigError, match=r"^params\.yaml: "):
        parse_case_study({"name": "x"}, source="params.yaml")


@pytest.mark.parametrize("name", [C1, C2, C3, C4])
def test_shipped_configs_load(name: str) -> None:
    """Every shipped case study loads and builds a pipeline."""
    case = _case(name)
    assert case.name == name
    pipe = Pipeline(case)
    assert set(pipe.places) == set(case.components)
