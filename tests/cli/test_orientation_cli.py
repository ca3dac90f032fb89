"""`pcrc orientation`: a lab's own data end to end (extract, train, test, evaluate S1/S2),
generated data, and clear errors for bad files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from pcrc_nodes.cli.main import cli, main
from pcrc_nodes.core.grip.persist import load_model
from tests.helpers.grip_lab import record_session

SMALL = ["--n-subjects", "2", "--per-position", "20"]


def _run(args: list[str]) -> str:
    r = CliRunner(env={"COLUMNS": "200"}).invoke(
        cli, ["orientation", *args], catch_exceptions=False
    )
    assert r.exit_code == 0, r.output
    return r.output


@pytest.fixture(scope="module")
def lab(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A recorded session of 3 subjects, extracted and trained on (the README's commands)."""
    tmp = tmp_path_factory.mktemp("lab")
    bag, labels, truth, _ = record_session(tmp, subjects=3, frames=5)
    data = tmp / "lab.npz"
    out = _run(["extract", str(bag), "--labels", str(labels), "-o", str(data)])
    assert f"{truth.n} of" in out and "3 subjects" in out and "LF 255 / LR 90" in out
    model = tmp / "model.npz"
    out = _run(["train", "--data", str(data), "--variant", "svm+pca", "-o", str(model)])
    assert "C=" in out  # tuned by grouped CV over the subjects
    return data, model


@pytest.mark.slow  # trains on a generated lab data set
def test_train_on_lab_data_saves_safe_model(lab: tuple[Path, Path]) -> None:
    """train --data fits on the file's LF frames and records where the model came from."""
    data, model = lab
    m, meta = load_model(model)
    assert meta["source"] == str(data) and meta["synthetic"] is False
    assert meta["frames"] == 255 and meta["subjects"] == [1, 2, 3]
    assert list(m.classes_) == list(range(1, 18))


def test_test_prints_per_class_subject_and_confusion(
    lab: tuple[Path, Path], tmp_path: Path
) -> None:
    """test --model --data prints exact/within-1 overall, per class and per subject, and a PNG."""
    data, model = lab
    png = tmp_path / "c.png"
    out = _run(["test", "--model", str(model), "--data", str(data), "--confusion", str(png)])
    assert "90 frames: exact" in out and "within-1" in out
    assert "Per class" in out and "Per subject" in out
    assert all(f"S{s}" in out for s in (1, 2, 3))
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("scenario", ["1", "2"])
def test_evaluate_lab_data_scenarios(lab: tuple[Path, Path], tmp_path: Path, scenario: str) -> None:
    """evaluate --data --scenario 1|2 runs the protocol on the lab's frames, per subject and class."""
    data, _ = lab
    png = tmp_path / "e.png"
    out = _run(
        [
            "evaluate",
            "--data",
            str(data),
            "--scenario",
            scenario,
            "--no-tune",
            "--variant",
            "svm",
            "--variant",
            "bayes",
            "--confusion",
            str(png),
        ]
    )
    assert f"Your data {data}" in out and "LF frames train, LR frames test" in out
    assert f"Scenario {scenario} per subject" in out and f"Scenario {scenario} per class" in out
    assert "Synthetic" not in out and png.exists()


def test_evaluate_without_sets_holds_out_grasps(tmp_path: Path) -> None:
    """A file without LF/LR sets: scenario 1 holds out whole grasps, scenario 2 whole subjects."""
    _, _, truth, _ = record_session(tmp_path, subjects=2, frames=4)
    data = tmp_path / "d.npz"
    np.savez(data, X=truth.X, y=truth.y, grasp=truth.grasp, subject=truth.subject)
    out = _run(
        [
            "evaluate",
            "--data",
            str(data),
            "--no-tune",
            "--variant",
            "svm+pca",
            "--confusion",
            str(tmp_path / "x.png"),
        ]
    )
    assert "scenario 1 holds out whole grasps" in out and "Scenario 2" in out


def test_one_subject_cannot_run_scenario_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Scenario 2 on a one-subject file is a usage error, not a traceback."""
    _, _, truth, _ = record_session(tmp_path, subjects=1, frames=3)
    data = tmp_path / "d.npz"
    np.savez(data, X=truth.X, y=truth.y, grasp=truth.grasp, subject=truth.subject)
    with pytest.raises(SystemExit) as e:
        main(["orientation", "evaluate", "--data", str(data), "--scenario", "2"])
    assert e.value.code == 2 and "scenario 2 needs 2 or more" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        ({"X": np.zeros((3, 160))}, "missing array"),
        (
            {
                "X": np.full((4, 160), 0.5),
                "y": [1, 2, 1, 2],
                "grasp": [1, 1, 2, 2],
                "subject": [1, 1, 1, 1],
            },
            "not integers",
        ),
        (
            {
                "X": np.full((4, 160), 300),
                "y": [1, 2, 1, 2],
                "grasp": [1, 1, 2, 2],
                "subject": [1, 1, 1, 1],
            },
            "outside 0..127",
        ),
        (
            {
                "X": np.ones((4, 160)),
                "y": [3, 3, 3, 3],
                "grasp": [1, 1, 2, 2],
                "subject": [1, 1, 1, 1],
            },
            "at least 2",
        ),
    ],
)
def test_bad_array_file_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], arrays: dict[str, object], message: str
) -> None:
    """Bad data files exit 2 with a message naming the file and the problem, no traceback."""
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)  # type: ignore[arg-type]
    with pytest.raises(SystemExit) as e:
        main(["orientation", "train", "--data", str(bad), "-o", str(tmp_path / "m.npz")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and message in err and str(bad) in err and "Traceback" not in err


def test_pickled_model_refused_by_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """test on a pickle file exits 2 and says pickled models are refused."""
    import pickle

    evil = tmp_path / "m.npz"
    evil.write_bytes(pickle.dumps({"meta": {"format": "x"}}))
    with pytest.raises(SystemExit) as e:
        main(["orientation", "test", "--model", str(evil), "--n-subjects", "2"])
    assert e.value.code == 2 and "pickled models are refused" in capsys.readouterr().err


def test_generated_data_train_test_and_generate(tmp_path: Path) -> None:
    """Without --data the commands say the data are synthetic; generate writes the schema."""
    model = tmp_path / "m.npz"
    out = _run(["train", "--variant", "bayes", *SMALL, "-o", str(model)])
    assert "synthetic" in out
    out = _run(
        [
            "test",
            str(model),
            "--subject",
            "1",
            "--n-subjects",
            "2",
            "--confusion",
            str(tmp_path / "t.png"),
        ]
    )
    assert "generated LR-S1 (synthetic)" in out
    data = tmp_path / "g.npz"
    _run(["generate", "--subjects", "2", "--frames", "3", "-o", str(data)])
    with np.load(data) as f:
        assert f["X"].shape == (2 * 51 * 3 + 2 * 17 * 3, 10, 16) and set(f["set"]) == {1, 2}


@pytest.mark.slow  # the whole orientation evaluation
def test_evaluate_generated_prints_both_tables_beside_thesis(tmp_path: Path) -> None:
    """evaluate on generated data prints scenario 1 and 2 with the thesis's numbers."""
    out = _run(
        [
            "evaluate",
            "--subjects",
            "3",
            "--frames",
            "15",
            "--per-position",
            "15",
            "--no-tune",
            "--no-per-class",
            "--confusion",
            str(tmp_path / "e.png"),
        ]
    )
    assert "Scenario 1" in out and "Scenario 2" in out
    assert "[69.83]" in out and "[7.59]" in out  # thesis SVM S1, Bayes+PCA S2
    assert "per subject" in out and "Synthetic" in out


def test_reactions_say_injected_and_sweep() -> None:
    """reactions label the preset's values as injected; --sweep prints injected -> recovered."""
    out = _run(["reactions", "--sessions", "1", "--duration", "15"])
    assert "preset 'thesis'" in out and "INJECTED" in out
    assert "lead ms injected -> recovered" in out
    out = _run(["reactions", "--sweep", "--sessions", "1", "--duration", "12"])
    assert "Injected -> recovered" in out
    assert out.count("lag ") == 6  # one row per injected setting
