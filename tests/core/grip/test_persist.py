"""Model files: arrays + JSON, identical predictions, pickles refused without running."""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.grip.classify import OrientationBayes, OrientationSVM
from pcrc_nodes.core.grip.dataset import make_study
from pcrc_nodes.core.grip.errors import ModelError
from pcrc_nodes.core.grip.persist import FORMAT_VERSION, load_model, save_model


class _Payload:
    """Unpickling this creates the marker file: what a crafted model file would run."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (exec, (f"open({str(self.marker)!r}, 'w').write('ran')",))


@pytest.fixture(scope="module")
def data() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    st = make_study(1, seed=0, frames=12)
    return st.lf[1].X.astype(float), st.lf[1].y, st.lr[1].X.astype(float)


@pytest.mark.parametrize(
    "model",
    [
        OrientationSVM(pca=True),
        OrientationSVM(),
        OrientationBayes(pca=True),
        OrientationBayes(likelihood="gaussian"),
    ],
    ids=["svm+pca", "svm", "bayes+pca", "bayes-gaussian"],
)
def test_round_trip_predicts_the_same(
    tmp_path: Path, data: tuple[np.ndarray, np.ndarray, np.ndarray], model: object
) -> None:
    """A saved and loaded model gives the same marks and probabilities as the fitted one."""
    X, y, Xt = data
    m = model.fit(X, y)  # type: ignore[attr-defined]
    save_model(tmp_path / "m.npz", m, {"variant": "x"})
    back, meta = load_model(tmp_path / "m.npz")
    assert meta["format_version"] == FORMAT_VERSION and meta["variant"] == "x"
    assert np.array_equal(back.predict(Xt), m.predict(Xt))
    assert np.allclose(back.predict_proba(Xt), m.predict_proba(Xt))
    if isinstance(m, OrientationSVM):
        assert np.array_equal(back.predict_fast(Xt[:1]), m.predict_fast(Xt[:1]))
    else:
        assert np.array_equal(back.predict_sequence(Xt), m.predict_sequence(Xt))
    with np.load(tmp_path / "m.npz", allow_pickle=False) as f:  # plain arrays, no objects
        assert all(f[k].dtype.kind in "biufU" for k in f.files)


def test_pickle_payload_refused_without_running(
    tmp_path: Path, data: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> None:
    """A crafted pickle (the old joblib format) is refused, and its payload never runs."""
    marker = tmp_path / "marker"
    evil = tmp_path / "model.npz"
    evil.write_bytes(pickle.dumps({"meta": {}, "model": _Payload(marker)}))
    with pytest.raises(ModelError, match="pickled models are refused"):
        load_model(evil)
    assert not marker.exists()
    # The same payload as an object array inside an .npz is refused too.
    boxed = tmp_path / "boxed.npz"
    save_model(boxed, OrientationBayes().fit(data[0], data[1]), {})
    with np.load(boxed, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    arrays["classes_"] = np.array([_Payload(marker)])
    np.savez(boxed, **arrays)
    with pytest.raises(ModelError, match="classes_: dtype object"):
        load_model(boxed)
    assert not marker.exists()
    pickle.loads(pickle.dumps(_Payload(marker)))  # the payload is real: unpickling runs it
    assert marker.read_text() == "ran"


def _edit_meta(path: Path, **changes: object) -> None:
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    meta = json.loads(str(arrays["meta.json"])) | changes
    arrays["meta.json"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)


def test_versions_refuse_only_real_incompatibility(
    tmp_path: Path, data: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> None:
    """Other pcrc/scikit-learn versions load; an unknown format version or bad shapes do not."""
    X, y, Xt = data
    p = tmp_path / "m.npz"
    m = OrientationSVM(pca=True).fit(X, y)
    save_model(p, m, {})
    _edit_meta(p, pcrc_version="0.0.1", sklearn_version="0.20", numpy_version="1.0")
    assert np.array_equal(load_model(p)[0].predict(Xt), m.predict(Xt))
    _edit_meta(p, format_version=FORMAT_VERSION + 1)
    with pytest.raises(ModelError, match="format version 3"):
        load_model(p)
    save_model(p, m, {})
    with np.load(p, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    arrays["intercept_"] = arrays["intercept_"][:-1]
    np.savez(p, **arrays)
    with pytest.raises(ModelError, match=r"inconsistent.*intercept_"):
        load_model(p)


def test_garbage_files_refused(tmp_path: Path) -> None:
    """A missing file, a text file, a truncated zip and an .npz without metadata are refused."""
    with pytest.raises(ModelError, match="no such model file"):
        load_model(tmp_path / "none.npz")
    (tmp_path / "t.npz").write_text("hello")
    with pytest.raises(ModelError, match="not a pcrc model file"):
        load_model(tmp_path / "t.npz")
    np.savez(tmp_path / "a.npz", x=np.zeros(3))
    with pytest.raises(ModelError, match=r"no meta\.json"):
        load_model(tmp_path / "a.npz")
    with zipfile.ZipFile(tmp_path / "z.npz", "w") as z:
        z.writestr("meta.json.npy", b"\x93NUMPY garbage")
    with pytest.raises(ModelError):
        load_model(tmp_path / "z.npz")
