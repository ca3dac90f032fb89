"""The config layer's entry points: strict types, located lines, ConfigError and nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import Field

from pcrc_nodes.core.config.base import Finite, StrictModel, load, location, validate
from pcrc_nodes.errors import ConfigError


class _Inner(StrictModel):
    """A nested model for the tests."""

    gain: Finite = 1.0
    on: bool = False


class _Outer(StrictModel):
    """A model with a list and a mapping of nested models."""

    name: str
    items: list[_Inner] = Field(default_factory=list)
    by_name: dict[str, _Inner] = Field(default_factory=dict)


def test_location_is_dotted_with_indices() -> None:
    """Keys join with dots, list indices go in brackets, the root has a name."""
    assert location(("components", "a", "penalties", 0, "s")) == "components.a.penalties[0].s"
    assert location((0, "x")) == "[0].x"
    assert location(()) == "(top level)"


@pytest.mark.parametrize(
    ("data", "line"),
    [
        (
            {"name": "n", "items": [{"gain": "1"}]},
            "items[0].gain: expected a valid number, got '1' (str)",
        ),
        (
            {"name": "n", "items": [{"on": "yes"}]},
            "items[0].on: expected a valid boolean, got 'yes' (str; write true or false)",
        ),
        ({"name": "n", "items": [{"on": 1}]}, "items[0].on: expected a valid boolean, got 1 (int)"),
        ({"name": 3}, "name: expected a valid string, got 3 (int)"),
        (
            {"name": "n", "by_name": {"k": {"gian": 2}}},
            "by_name.k.gian: unknown key; did you mean 'gain'?",
        ),
        ({"name": "n", "items": [{"zzz": 2}]}, "items[0].zzz: unknown key; allowed: gain, on"),
        (
            {"name": "n", "items": [{"gain": float("inf")}]},
            "items[0].gain: expected a finite number, got inf (float)",
        ),
        ({}, "name: required key is missing"),
    ],
)
def test_strict_types_and_located_lines(data: dict[str, object], line: str) -> None:
    """No coercion of strings to numbers or booleans, nor of ints to booleans; each problem
    is one line naming the source and the dotted key."""
    with pytest.raises(ConfigError) as info:
        validate(data, _Outer, "f.yaml")
    assert str(info.value).splitlines() == [f"f.yaml: {line}"]


def test_int_for_float_is_accepted_as_a_float() -> None:
    """Pydantic's strict mode takes an int where a float is expected (nothing is lost)."""
    got = validate({"name": "n", "items": [{"gain": 2}]}, _Outer)
    assert got.items[0].gain == 2.0 and isinstance(got.items[0].gain, float)


def test_models_are_frozen() -> None:
    """A loaded config cannot be changed in place."""
    got = validate({"name": "n"}, _Outer)
    with pytest.raises(Exception, match="frozen"):
        got.name = "m"  # type: ignore[misc]


def test_every_problem_is_its_own_line() -> None:
    """Several mistakes give several lines."""
    with pytest.raises(ConfigError) as info:
        validate({"name": 1, "items": [{"gain": "x"}, {"on": "y"}]}, _Outer, "f.yaml")
    assert len(str(info.value).splitlines()) == 3


def test_huge_values_are_not_printed_whole() -> None:
    """A long list in the wrong place is described by its length."""
    with pytest.raises(ConfigError) as info:
        validate({"name": list(range(10_000))}, _Outer, "f.yaml")
    assert "a list of 10000 items" in str(info.value)
    assert len(str(info.value)) < 200


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("- a\n", "expected a mapping at the top level, got list"),
        ("", "expected a mapping at the top level, got NoneType"),
        ("a: [1\n", "not valid YAML"),
        ("a: &x [1, 2]\nb: *x\nname: n\n", "b: unknown key"),
    ],
)
def test_load_reads_through_safe_yaml(tmp_path: Path, text: str, match: str) -> None:
    """load() gives ConfigError naming the file for a non-mapping, broken YAML or bad keys."""
    p = tmp_path / "c.yaml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError, match=match) as info:
        load(p, _Outer)
    assert str(info.value).startswith(str(p))


def test_load_refuses_an_alias_bomb(tmp_path: Path) -> None:
    """The safe_yaml node limit applies to every model loaded through load()."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="alias bomb"):
        load(p, _Outer)


def test_load_names_a_directory_and_a_missing_file(tmp_path: Path) -> None:
    """A directory or an absent file is a ConfigError naming it."""
    with pytest.raises(ConfigError, match="is a directory"):
        load(tmp_path, _Outer)
    with pytest.raises(ConfigError, match="cannot read"):
        load(tmp_path / "absent.yaml", _Outer)


def test_yaml_1_1_booleans_are_not_booleans_in_pcrc_files(tmp_path: Path) -> None:
    """An unquoted yes/no/on/off is a string in pcrc's own files, so a bool key refuses it
    (YAML 1.1 would have read 'no' as False)."""
    p = tmp_path / "c.yaml"
    p.write_text("name: n\nitems:\n  - {on: no}\n  - {on: true}\n", encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load(p, _Outer)
    assert str(info.value) == (
        f"{p}: items[0].on: expected a valid boolean, got 'no' (str; write true or false)"
    )


def test_parameter_files_keep_ros_booleans(tmp_path: Path) -> None:
    """A ROS 2 parameter file reads yes/on as true, as ROS 2's own parser does."""
    from pcrc_nodes.core.config.cell import ParameterFile

    p = tmp_path / "params.yaml"
    p.write_text("/**/node:\n  ros__parameters: {flag: yes, other: on}\n", encoding="utf-8")
    params = load(p, ParameterFile).root["/**/node"].ros__parameters
    assert params == {"flag": True, "other": True}


def test_libyaml_reads_every_shipped_file_as_the_python_parser_does() -> None:
    """The configs are parsed by libyaml where PyYAML has it (its wheels do), and every shipped
    YAML file gives the same values as PyYAML's pure-Python parser, booleans read both ways."""
    import yaml

    from pcrc_nodes.core.config import safe_yaml
    from pcrc_nodes.launch.cell import ROOT

    assert yaml.__with_libyaml__ and safe_yaml._SafeLoader is yaml.CSafeLoader
    files = sorted((ROOT / "config").rglob("*.yaml"))
    assert len(files) >= 20
    for f in files:
        text = f.read_text(encoding="utf-8")
        assert safe_yaml.load_yaml(f) == yaml.load(text, Loader=yaml.SafeLoader), f
        strict = safe_yaml.load_yaml(f, strict_bools=True)
        assert strict == safe_yaml.load_yaml_text(text, strict_bools=True), f


def test_libyaml_nesting_limit_is_the_same_one_line_error() -> None:
    """libyaml's own nesting limit (1000 levels) gives pcrc's message, one line."""
    from pcrc_nodes.core.config.safe_yaml import load_yaml_text

    with pytest.raises(ConfigError) as info:
        load_yaml_text("a: " + "[" * 5000 + "]" * 5000 + "\n", "deep.yaml")
    assert str(info.value) == "deep.yaml: YAML nested too deeply"
