"""`pcrc fit`, `pcrc sweep` and `pcrc fit-study` end to end: recovery of hidden parameters,
one line per bad input, the same result on every engine."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.cli.main import main
from pcrc_nodes.core.fit.space import apply, load_space
from pcrc_nodes.core.fit.trial import evaluate_one
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.fit.engine import InlineEngine, LocalEngine, RayEngine
from pcrc_nodes.fit.fitting import folds_by_subject, search, storage_url
from pcrc_nodes.fit.inputs import load_study
from pcrc_nodes.fit.study import TRUE_PARAMETERS

ROOT = Path(__file__).resolve().parents[2]
C4 = ROOT / "config" / "anbot_role_change.yaml"
EXAMPLE = ROOT / "config" / "fit" / "c4_study"

#: recovery tolerances, stated in docs/guides/fit.md
C_THRESH_TOL = 0.03
ZERO_AT_TOL = 0.005


def _fail(capsys: pytest.CaptureFixture[str], *args: str | Path) -> str:
    with pytest.raises(SystemExit) as info:
        main([str(a) for a in args])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A generated study: 4 operators x 2 sessions x 90 s (12 min), labels from the truth."""
    out = tmp_path_factory.mktemp("study") / "c4"
    main(["fit-study", str(out), "--operators", "4", "--per-operator", "2", "--duration", "90"])
    return out


def test_recovery_of_hidden_parameters(
    study: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Injected c_thresh 0.78 and boundary zero_at 0.04 -> recovered within 0.03 and 0.005 m;
    held-out agreement >= 0.98 of the true parameters' on every fold; the fitted YAML passes
    `pcrc config check`."""
    capsys.readouterr()
    fitted = tmp_path / "fitted.yaml"
    main(
        [
            "fit", str(C4), "--sessions", str(study / "sessions"),
            "--labels", str(study / "labels.yaml"), "--space", str(study / "space.yaml"),
            "-o", str(fitted), "--out-dir", str(tmp_path / "out"), "--trials", "40",
            "--folds", "2", "--workers", "1", "--quiet",
        ]
    )  # fmt: skip
    out = capsys.readouterr().out
    got = load_case_study(fitted)
    assert abs(got.role_change.c_thresh - TRUE_PARAMETERS["role_change.c_thresh"]) < C_THRESH_TOL
    zero_at = got.components["a"].penalties[0].zero_at
    assert zero_at is not None
    assert abs(zero_at - TRUE_PARAMETERS["components.a.penalties[0].zero_at"]) < ZERO_AT_TOL
    assert "# fitted: study fitted-all trial" in fitted.read_text(encoding="utf-8")
    # held-out agreement of each fold against the true parameters' on the same sessions
    case = load_case_study(C4)
    st = load_study(case, [study / "sessions"], study / "labels.yaml", None)
    assert st.labels is not None
    truth = apply(case, TRUE_PARAMETERS)
    held = [float(x) for x in re.findall(r"held-out ([0-9.]+) \(original", out)]
    folds = folds_by_subject(st.labels, 2)
    assert len(held) == len(folds) == 2
    for f, h in zip(folds, held, strict=True):
        true_score = np.mean(
            [evaluate_one(truth, st.signals[i], st.labels[i]).agreement.score for i in f.test]  # type: ignore[union-attr]
        )
        assert h >= 0.98 * true_score, (f.name, h, true_score)
    main(["config", "check", str(fitted)])
    assert (tmp_path / "out" / "fitted.report" / "index.html").is_file()
    assert (tmp_path / "out" / "fitted.report" / "history.png").is_file()


def test_fit_resumes_from_its_study(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A second run with more trials continues the stored study instead of starting again."""
    args = [
        "fit", str(C4), "--sessions", str(EXAMPLE / "sessions"),
        "--labels", str(EXAMPLE / "labels.yaml"), "--space", str(EXAMPLE / "space.yaml"),
        "-o", str(tmp_path / "f.yaml"), "--out-dir", str(tmp_path / "out"), "--folds", "0",
        "--workers", "1", "--quiet", "--name", "r",
    ]  # fmt: skip
    main([*args, "--trials", "3"])
    import optuna

    storage = storage_url(tmp_path / "out" / "r.db")
    assert len(optuna.load_study(study_name="r-all", storage=storage).trials) == 3
    main([*args, "--trials", "5"])
    assert len(optuna.load_study(study_name="r-all", storage=storage).trials) == 5


def _bad_args(tmp_path: Path) -> dict[str, tuple[list[str | Path], str]]:
    ex = tmp_path / "ex"
    shutil.copytree(EXAMPLE, ex)
    outside = ex / "labels_outside.yaml"
    text = (ex / "labels.yaml").read_text(encoding="utf-8")
    outside.write_text(text.replace("[42.5, 56.5]", "[42.5, 66.5]", 1), encoding="utf-8")
    missing = ex / "labels_missing.yaml"
    missing.write_text(text.replace("op01_s01.csv", "op09_s01.csv", 1), encoding="utf-8")
    not_schema = ex / "space_kA.yaml"
    not_schema.write_text("parameters:\n  role_change.kA: {low: 1, high: 50}\n", encoding="utf-8")
    breaks = ex / "space_breaks.yaml"
    breaks.write_text(
        "parameters:\n  role_change.c_thresh: {low: 0.6, high: 1.0}\n", encoding="utf-8"
    )
    base: list[str | Path] = ["fit", C4, "--out-dir", tmp_path / "out", "--trials", "2"]
    s, lab, sp = ex / "sessions", ex / "labels.yaml", ex / "space.yaml"
    return {
        "missing session": (
            [*base, "--sessions", ex / "nope", "--labels", lab, "--space", sp, "-o", tmp_path / "f.yaml"],
            "--sessions",
        ),
        "missing labelled session": (
            [*base, "--sessions", s, "--labels", missing, "--space", sp, "-o", tmp_path / "f.yaml"],
            "op09_s01.csv not found",
        ),
        "label outside its session": (
            [*base, "--sessions", s, "--labels", outside, "--space", sp, "-o", tmp_path / "f.yaml"],
            "is outside the session",
        ),
        "parameter not in the schema": (
            [*base, "--sessions", s, "--labels", lab, "--space", not_schema, "-o", tmp_path / "f.yaml"],
            "role_change.kA' is not a numeric parameter",
        ),
        "range breaking a constraint": (
            [*base, "--sessions", s, "--labels", lab, "--space", breaks, "-o", tmp_path / "f.yaml"],
            "1 breaks a case-study constraint",
        ),
        "output is an input": (
            [*base, "--sessions", s, "--labels", lab, "--space", sp, "-o", lab],
            "that is an input",
        ),
        "unreachable Ray address": (
            [*base, "--sessions", s, "--labels", lab, "--space", sp, "-o", tmp_path / "f.yaml",
             "--engine", "ray", "--address", "127.0.0.1:9"],
            "Ray cluster not reachable",
        ),
        "sweep parameter not in the schema": (
            ["sweep", C4, "--sessions", s, "--param", "role_change.nope=1:2:3"],
            "not a numeric parameter",
        ),
        "sweep bad grid": (
            ["sweep", C4, "--sessions", s, "--param", "role_change.c_thresh=0.6:0.9"],
            "expected NAME=LO:HI:N",
        ),
    }  # fmt: skip


@pytest.mark.parametrize(
    "case",
    [
        "missing session",
        "missing labelled session",
        "label outside its session",
        "parameter not in the schema",
        "range breaking a constraint",
        "output is an input",
        "unreachable Ray address",
        "sweep parameter not in the schema",
        "sweep bad grid",
    ],
)
def test_bad_input_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    """Each bad input exits 2 with one line naming the problem; nothing is written."""
    args, message = _bad_args(tmp_path)[case]
    labels_before = (tmp_path / "ex" / "labels.yaml").read_bytes()
    err = _fail(capsys, *args)
    assert message in err, err
    assert (tmp_path / "ex" / "labels.yaml").read_bytes() == labels_before
    assert not (tmp_path / "f.yaml").exists()


def _study_inputs() -> tuple[object, object, list[tuple[object, object]]]:
    case = load_case_study(C4)
    space = load_space(str(EXAMPLE / "space.yaml"), case)
    st = load_study(case, [EXAMPLE / "sessions"], EXAMPLE / "labels.yaml", None)
    assert st.labels is not None
    return case, space, list(zip(st.signals, st.labels, strict=True))


def _best(engine, case, space, n: int, tmp: Path, tag: str):  # type: ignore[no-untyped-def]
    try:
        r = search(
            engine, case, space, list(range(n)), trials=8, seed=3,
            storage=storage_url(tmp / f"{tag}.db"), study_name=tag,
        )  # fmt: skip
    finally:
        engine.close()
    values = [t.value for t in r.study.trials]
    return r.best_params, r.best_value, values


def test_local_workers_give_the_inline_result(tmp_path: Path) -> None:
    """2 local worker processes and one in-process evaluation: the same trials, same values."""
    case, space, work = _study_inputs()
    one = _best(InlineEngine(work, 0.5), case, space, len(work), tmp_path, "inline")  # type: ignore[arg-type]
    two = _best(LocalEngine(work, 0.5, 2), case, space, len(work), tmp_path, "local")  # type: ignore[arg-type]
    assert one == two


@pytest.mark.slow
def test_ray_engine_gives_the_local_result(tmp_path: Path) -> None:
    """A local Ray with 2 workers and 2 local worker processes: the same trials, same values."""
    case, space, work = _study_inputs()
    local = _best(LocalEngine(work, 0.5, 2), case, space, len(work), tmp_path, "local")  # type: ignore[arg-type]
    ray = _best(RayEngine(work, 0.5, 2), case, space, len(work), tmp_path, "ray")  # type: ignore[arg-type]
    assert local == ray


def test_sweep_tables_and_heatmaps(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A 3 x 2 grid gives per-session and pooled tables, heatmaps, and agreement with labels."""
    out = tmp_path / "sw"
    main(
        [
            "sweep", str(C4), "--sessions", str(EXAMPLE / "sessions"),
            "--labels", str(EXAMPLE / "labels.yaml"), "--param", "role_change.c_thresh=0.6:0.8:3",
            "--param", "components.a.penalties[0].zero_at=0.03:0.05:2", "-o", str(out),
            "--workers", "1", "--quiet", "--cache-dir", str(tmp_path / "cache"),
        ]
    )  # fmt: skip
    pooled = (out / "pooled.csv").read_text(encoding="utf-8").splitlines()
    assert len(pooled) == 1 + 6 and pooled[0].endswith("agreement,rejected")
    sessions = (out / "sessions.csv").read_text(encoding="utf-8").splitlines()
    assert len(sessions) == 1 + 6 * 6
    for m in ("robot_share", "changes_per_session", "min_confidence", "agreement"):
        assert (out / f"{m}.png").is_file()
        assert (out / f"per_session_{m}.png").is_file()
    assert "pooled over 6 session(s)" in capsys.readouterr().out
