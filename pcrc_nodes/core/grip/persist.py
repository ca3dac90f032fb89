"""Saving and loading orientation models as plain arrays: no pickle, nothing executed on load.

A model file is one ``.npz`` holding the compiled classifier as numeric arrays (the SVM's
support vectors, dual coefficients and intercepts, the PCA mean and projection, the Bayes
likelihood tables) and one JSON document (``meta.json``: format version, estimator,
hyperparameters, training data, the versions that wrote it). It is read with
``numpy.load(allow_pickle=False)``, so a crafted file (a pickle, or an .npz with an object
array) is refused before anything in it can run.

Compatibility: what matters is the layout of the arrays, not the library versions. A file is
refused only if its format version is one this pcrc does not know, or its arrays do not fit
together; a file written by another pcrc, scikit-learn or numpy version loads.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import sklearn
from numpy.typing import NDArray

from pcrc_nodes import __version__
from pcrc_nodes.core.grip.classify import OrientationBayes, OrientationSVM
from pcrc_nodes.core.grip.errors import ModelError
from pcrc_nodes.core.grip.npz import NpzError, member_names, read_members

__all__ = ["FORMAT", "FORMAT_VERSION", "load_model", "save_model"]

FORMAT = "pcrc-orientation-model"
#: Version 2: arrays + JSON (version 1 was a joblib pickle and is refused: it is unsafe to load).
FORMAT_VERSION = 2
Model = OrientationSVM | OrientationBayes

_META = "meta.json"
_SVM_ARRAYS = (
    "classes_",
    "support_vectors_",
    "sv_sq_",
    "weights_",
    "dual_coef_",
    "sv_starts_",
    "pair_i_",
    "pair_j_",
    "intercept_",
    "vote_i_",
    "vote_j_",
)
_BAYES_ARRAYS = {
    "histogram": ("classes_", "lo_", "width_", "log_table_"),
    "gaussian": ("classes_", "inv_var_t_", "mu_inv_t_", "log_const_"),
}
_PCA_ARRAYS = ("mean_", "projection_")
_SVM_HYPER = ("C", "gamma_scale", "pca", "variance", "tol")
_BAYES_HYPER = ("pca", "variance", "likelihood", "bins", "alpha", "floor")


def _arrays_of(model: Model) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
    if isinstance(model, OrientationSVM):
        if model.classes_.size < 2:
            raise ModelError("a one-class SVM has nothing to save: train on at least 2 marks")
        names: tuple[str, ...] = _SVM_ARRAYS
        hyper = {k: getattr(model, k) for k in _SVM_HYPER}
        scalars = {"gamma_": float(model.gamma_), "n_support_vectors_": model.n_support_vectors_}
    else:
        names = _BAYES_ARRAYS[model.likelihood]
        hyper = {k: getattr(model, k) for k in _BAYES_HYPER}
        scalars = {}
    if model.projection_ is not None:
        names = names + _PCA_ARRAYS
    arrays = {k: np.ascontiguousarray(getattr(model, k)) for k in names}
    scalars |= {"n_components_": int(model.n_components_), "n_features_in_": model.n_features_in_}
    return arrays, {"hyperparameters": hyper, "fitted": scalars}


def save_model(path: str | Path, model: Model, meta: dict[str, Any]) -> dict[str, Any]:
    """Write ``model`` and its metadata (format and versions added); returns the metadata."""
    arrays, inner = _arrays_of(model)
    full = (
        dict(meta)
        | {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "estimator": type(model).__name__,
            "pcrc_version": __version__,
            "sklearn_version": sklearn.__version__,
            "numpy_version": np.__version__,
        }
        | inner
    )
    text = json.dumps(full, sort_keys=True, default=_json_default)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with p.open("wb") as fh:
        # numpy's stub lets **arrays reach the allow_pickle: bool keyword
        np.savez_compressed(fh, **{_META: np.array(text)}, **arrays)  # type: ignore[arg-type]
    written: dict[str, Any] = json.loads(text)
    return written


def _json_default(o: object) -> object:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"{type(o).__name__} is not JSON serialisable")


#: the most bytes ``meta.json`` may hold, and how deep its JSON may nest
_META_BYTES = 1 << 20
_META_DEPTH = 32


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


def _depth(text: str) -> int:
    """How deep the JSON ``text`` nests (brackets outside strings), without parsing it."""
    depth = most = 0
    in_str = esc = False
    for ch in text:
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
            most = max(most, depth)
        elif ch in "]}":
            depth -= 1
    return most


def _meta(p: Path) -> dict[str, Any]:
    try:
        raw = read_members(p, [_META], text=[_META])[_META]
    except FileNotFoundError:
        raise ModelError(f"{p}: no such model file") from None
    except (OSError, EOFError, zipfile.BadZipFile) as e:
        # A pickle (e.g. an old joblib model) lands here: it is no zip of arrays.
        raise ModelError(
            f"{p}: not a pcrc model file ({e}); pickled models are refused, retrain with"
            " `pcrc orientation train`"
        ) from None
    except NpzError as e:
        if str(e) == f"{_META}: missing":
            raise ModelError(f"{p}: not a pcrc orientation model (no {_META})") from None
        raise ModelError(f"{p}: {e}") from None
    if raw.shape != () or raw.nbytes > 4 * _META_BYTES:
        raise ModelError(f"{p}: {_META} must be one JSON string of at most {_META_BYTES} bytes")
    text = str(raw)
    if _depth(text) > _META_DEPTH:
        raise ModelError(f"{p}: {_META} nests deeper than {_META_DEPTH} levels")
    try:
        meta = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as e:
        raise ModelError(f"{p}: {_META} is not valid JSON ({e})") from None
    except (ValueError, RecursionError) as e:
        raise ModelError(f"{p}: {_META}: {e}") from None
    if not isinstance(meta, dict):
        raise ModelError(f"{p}: {_META} must be a JSON object")
    return meta


def _array_names(meta: dict[str, Any]) -> tuple[str, ...]:
    """The arrays a model of ``meta``'s kind holds (KeyError / ValueError if it names none)."""
    hyper = meta["hyperparameters"]
    est = meta.get("estimator")
    if est == "OrientationSVM":
        names: tuple[str, ...] = _SVM_ARRAYS
    elif est == "OrientationBayes":
        names = _BAYES_ARRAYS[str(hyper["likelihood"])]
    else:
        raise ValueError(f"estimator {est!r}, expected OrientationSVM or OrientationBayes")
    return names + _PCA_ARRAYS if bool(hyper["pca"]) else names


def _read(p: Path) -> tuple[dict[str, Any], dict[str, NDArray[Any]]]:
    """The metadata and the arrays it calls for, nothing else (other members are not read)."""
    meta = _meta(p)
    if meta.get("format") != FORMAT:
        raise ModelError(f"{p}: format {meta.get('format')!r}, expected {FORMAT!r}")
    version = meta.get("format_version")
    if version != FORMAT_VERSION:
        raise ModelError(
            f"{p}: model format version {version!r}, this pcrc reads version {FORMAT_VERSION};"
            " retrain with `pcrc orientation train`"
        )
    try:
        names = _array_names(meta)
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise ModelError(f"{p}: inconsistent model file ({type(e).__name__}: {e})") from None
    try:
        extra = sorted(set(member_names(p)) - {_META, *names})
        if extra:
            raise ModelError(f"{p}: refused, members pcrc does not write: {', '.join(extra)}")
        arrays = read_members(p, names)
    except (OSError, EOFError, zipfile.BadZipFile) as e:
        raise ModelError(f"{p}: unreadable model file ({e})") from None
    except NpzError as e:
        raise ModelError(f"{p}: refused, array {e}") from None
    for k, a in arrays.items():
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            raise ModelError(f"{p}: array {k} holds NaN or inf")
    return meta, arrays


def load_model(path: str | Path) -> tuple[Model, dict[str, Any]]:
    """Read a model file; ModelError names the file and what is wrong with it."""
    p = Path(path)
    meta, arrays = _read(p)
    try:
        model = _rebuild(meta, arrays)
        _check(model)
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise ModelError(f"{p}: inconsistent model file ({type(e).__name__}: {e})") from None
    return model, meta


def _rebuild(meta: dict[str, Any], arrays: dict[str, NDArray[Any]]) -> Model:
    hyper = dict(meta["hyperparameters"])
    fitted = dict(meta["fitted"])
    est = meta.get("estimator")
    model: Model
    if est == "OrientationSVM":
        model = OrientationSVM(**{k: hyper[k] for k in _SVM_HYPER})
        names: tuple[str, ...] = _SVM_ARRAYS
        model.gamma_ = float(fitted["gamma_"])
        model.n_support_vectors_ = int(fitted["n_support_vectors_"])
        model.svc_ = None  # the compiled arrays replace the scikit-learn object
    elif est == "OrientationBayes":
        model = OrientationBayes(**{k: hyper[k] for k in _BAYES_HYPER})
        names = _BAYES_ARRAYS[str(hyper["likelihood"])]
    else:
        raise ValueError(f"estimator {est!r}, expected OrientationSVM or OrientationBayes")
    if bool(hyper["pca"]):
        names = names + _PCA_ARRAYS
    else:
        model.mean_ = model.projection_ = None
    model.pca_ = None
    for k in names:
        setattr(model, k, np.asarray(arrays[k]))
    for k in ("sv_starts_", "pair_i_", "pair_j_"):
        if hasattr(model, k):
            setattr(model, k, np.asarray(getattr(model, k), dtype=np.intp))
    model.n_components_ = int(fitted["n_components_"])
    model.n_features_in_ = int(fitted["n_features_in_"])
    return model


def _check(m: Model) -> None:
    """The arrays fit together (a damaged or hand-edited file is refused, not mis-predicted)."""
    n_class, d, n_in = m.classes_.size, m.n_components_, m.n_features_in_
    if n_class < 2 or m.classes_.ndim != 1:
        raise ValueError(f"classes_ must list at least 2 classes, got {m.classes_.shape}")
    if m.projection_ is not None and (
        m.projection_.shape != (n_in, d) or m.mean_ is None or m.mean_.shape != (n_in,)
    ):
        raise ValueError(f"PCA projection {m.projection_.shape}, expected ({n_in}, {d})")
    if m.projection_ is None and d != n_in:
        raise ValueError(f"{d} components without PCA, expected {n_in}")
    if isinstance(m, OrientationSVM):
        n_sv, n_pairs = m.support_vectors_.shape[0], n_class * (n_class - 1) // 2
        shapes = {
            "support_vectors_": (n_sv, d),
            "sv_sq_": (n_sv,),
            "weights_": (n_sv, n_pairs),
            "dual_coef_": (n_class - 1, n_sv),
            "sv_starts_": (n_class,),
            "pair_i_": (n_pairs,),
            "pair_j_": (n_pairs,),
            "intercept_": (n_pairs,),
            "vote_i_": (n_pairs, n_class),
            "vote_j_": (n_pairs, n_class),
        }
        if m.n_support_vectors_ != n_sv:
            raise ValueError(f"{m.n_support_vectors_} support vectors declared, {n_sv} stored")
    elif m.likelihood == "histogram":
        shapes = {"lo_": (d,), "width_": (d,), "log_table_": (d, int(m.bins), n_class)}
    else:
        shapes = {"inv_var_t_": (d, n_class), "mu_inv_t_": (d, n_class), "log_const_": (n_class,)}
    for k, want in shapes.items():
        have = getattr(m, k).shape
        if have != want:
            raise ValueError(f"{k} is {have}, expected {want}")
    if m.classes_.dtype.kind not in "iu" or np.unique(m.classes_).size != n_class:
        raise ValueError(f"classes_ must be distinct integer marks, got dtype {m.classes_.dtype}")
    if isinstance(m, OrientationSVM):
        n_sv = m.support_vectors_.shape[0]
        starts = np.asarray(m.sv_starts_)
        if n_class and (starts[0] != 0 or (np.diff(starts) < 0).any() or starts[-1] > n_sv):
            raise ValueError("sv_starts_ must rise from 0 within the support vectors")
        for k in ("pair_i_", "pair_j_"):
            idx = np.asarray(getattr(m, k))
            if idx.size and (idx.min() < 0 or idx.max() >= n_class):
                raise ValueError(f"{k} must index the {n_class} classes")
