"""`pcrc config check FILE...` and `pcrc config schema KIND`, in process."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from pcrc_nodes.cli.main import main
from pcrc_nodes.core.config.kinds import KINDS

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(
    [
        *ROOT.glob("config/*.yaml"),
        *ROOT.glob("config/cells/*.yaml"),
        *ROOT.glob("config/drivers/*.yaml"),
        *ROOT.glob("config/params/*.yaml"),
        *ROOT.glob("bags/*.expect.yaml"),
    ]
)


def _run(argv: list[str]) -> int:
    try:
        main(argv)
    except SystemExit as e:
        return int(e.code or 0)
    return 0


def test_every_shipped_file_checks_ok(capsys: pytest.CaptureFixture[str]) -> None:
    """Every shipped config, cell, driver, parameter and expectations file is valid."""
    assert _run(["config", "check", *map(str, SHIPPED)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == len(SHIPPED) and all(": ok (" in line for line in out)


def test_a_broken_file_gives_its_lines_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A typo and a quoted number: two located lines on stderr, exit 2, no traceback."""
    text = (ROOT / "config/anbot_role_change.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "c4.yaml"
    bad.write_text(
        text.replace("    penalties:", "    penaltys:").replace("tau: 0.02}", 'tau: "0.02"}'),
        encoding="utf-8",
    )
    assert _run(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{bad}: components.a.rewards[0].tau: expected a valid number, got '0.02' (str)",
        f"{bad}: components.a.penaltys: unknown key; did you mean 'penalties'?",
    ]


def test_the_blasting_geometry_of_a_parameter_file_is_checked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A parameter file with a blasting section is checked as the replay reads it."""
    text = (ROOT / "config/params/anbot.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "anbot.yaml"
    bad.write_text(text.replace("wall_u: [1.0, 0.0, 0.0]", "wall_u: [1.0, 0.0, 0.5]"))
    assert _run(["config", "check", str(bad)]) == 2
    assert "/**/blasting.ros__parameters: wall: wall axes u and v must be unit vectors" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_schema_is_json_schema_and_accepts_a_shipped_file(
    kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Each kind's schema is a valid JSON Schema that a shipped file of that kind satisfies
    and that refuses an unknown top-level key, as the model does."""
    assert _run(["config", "schema", kind, "-o", str(tmp_path / "s.json")]) == 0
    schema = json.loads((tmp_path / "s.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(schema)
    sample = {
        "case-study": "config/anbot_grit_blasting.yaml",
        "cell": "config/cells/anbot_role_change.yaml",
        "driver": "config/drivers/ur_robot_driver.yaml",
        "params": "config/grip.yaml",
        "blasting": "config/params/anbot.yaml",
        "expectations": "bags/anbot_exp2.expect.yaml",
        "jexo-expectations": "bags/jexo_guided.expect.yaml",
    }[kind]
    doc = yaml.safe_load((ROOT / sample).read_text(encoding="utf-8"))
    if kind == "blasting":
        doc = doc["/**/blasting"]["ros__parameters"]
    jsonschema.validate(doc, schema)
    if kind != "params":  # a parameter file's keys are node names: any key goes
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({**doc, "colour": "blue"}, schema)
