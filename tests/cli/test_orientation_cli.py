"""`pcrc orientation train|test|evaluate`, and model files refused on version mismatch."""

from __future__ import annotations

from pathlib import Path

import joblib
import numpy as np
import pytest
from click.testing import CliRunner

from pcrc_nodes.cli.main import cli, main
from pcrc_nodes.core.grip.errors import ModelError
from pcrc_nodes.core.grip.persist import load_model

SMALL = ["--n-subjects", "2", "--per-position", "20"]


def test_train_saves_model_with_metadata(tmp_path: Path) -> None:
    """train fits on generated LF data and writes the model with versions and parameters."""
    out = tmp_path / "m.joblib"
    r = CliRunner().invoke(
        cli, ["orientation", "train", "--variant", "svm+pca", "--no-tune", *SMALL, "-o", str(out)]
    )
    assert r.exit_code == 0, r.output
    model, meta = load_model(out)
    assert meta["variant"] == "svm+pca"
    assert meta["frames"] == 17 * 20
    assert {"pcrc_version", "sklearn_version", "ms_single"} <= set(meta)
    assert model.n_components_ == meta["inputs"] < 160
    r = CliRunner().invoke(
        cli, ["orientation", "test", str(out), "--subject", "1", "--n-subjects", "2"]
    )
    assert r.exit_code == 0, r.output
    assert "within-1" in r.output


def test_train_with_cv_on_array_file(tmp_path: Path) -> None:
    """train reads an .npz of frames and picks C/gamma by grouped CV."""
    from pcrc_nodes.core.grip.dataset import make_study

    lf = make_study(1, seed=2, frames=20).lf[1]
    data = tmp_path / "frames.npz"
    np.savez(data, X=lf.X, y=lf.y, grasp=lf.grasp)
    out = tmp_path / "m.joblib"
    r = CliRunner().invoke(
        cli, ["orientation", "train", "--variant", "svm", "--data", str(data), "-o", str(out)]
    )
    assert r.exit_code == 0, r.output
    assert "C=" in r.output
    _, meta = load_model(out)
    assert meta["source"] == str(data)


def test_version_mismatch_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A model saved by another scikit-learn is refused with a clear error (exit 2)."""
    out = tmp_path / "m.joblib"
    main(["orientation", "train", "--variant", "bayes", *SMALL, "-o", str(out)])
    blob = joblib.load(out)
    blob["meta"]["sklearn_version"] = "0.0.1"
    joblib.dump(blob, out)
    with pytest.raises(ModelError, match=r"sklearn 0\.0\.1"):
        load_model(out)
    with pytest.raises(SystemExit) as e:
        main(["orientation", "test", str(out), "--n-subjects", "2"])
    assert e.value.code == 2
    assert "retrain" in capsys.readouterr().err


def test_bad_array_file(tmp_path: Path) -> None:
    """An array file without y is an input error naming the file."""
    bad = tmp_path / "bad.npz"
    np.savez(bad, X=np.zeros((3, 160)))
    with pytest.raises(SystemExit) as e:
        main(["orientation", "train", "--data", str(bad), "-o", str(tmp_path / "m")])
    assert e.value.code == 2


def test_evaluate_prints_both_tables_beside_thesis() -> None:
    """evaluate prints scenario 1 and 2 tables with the thesis's numbers, and per-subject rows."""
    r = CliRunner().invoke(
        cli,
        [
            "orientation",
            "evaluate",
            "--subjects",
            "3",
            "--frames",
            "15",
            "--per-position",
            "15",
            "--no-tune",
        ],
    )
    assert r.exit_code == 0, r.output
    assert "Scenario 1" in r.output and "Scenario 2" in r.output
    assert "[69.83]" in r.output and "[7.59]" in r.output  # thesis SVM S1, Bayes+PCA S2
    assert "per subject" in r.output
    assert "Synthetic" in r.output
