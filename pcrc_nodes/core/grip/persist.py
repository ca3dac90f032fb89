"""Saving and loading orientation models with their metadata (joblib).

A model file holds the fitted estimator and a metadata mapping: pcrc and scikit-learn versions,
variant, training data, hyperparameters. Loading refuses a file written by another pcrc or
scikit-learn version, since pickled estimators are not portable across versions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import joblib
import sklearn

from pcrc_nodes import __version__
from pcrc_nodes.core.grip.classify import OrientationBayes, OrientationSVM
from pcrc_nodes.core.grip.errors import ModelError

__all__ = ["FORMAT", "load_model", "save_model"]

FORMAT = "pcrc-orientation-model/1"
Model = OrientationSVM | OrientationBayes


def save_model(path: str | Path, model: Model, meta: dict[str, Any]) -> dict[str, Any]:
    """Write ``model`` and its metadata (versions added); returns the metadata written."""
    full = dict(meta) | {
        "format": FORMAT,
        "pcrc_version": __version__,
        "sklearn_version": sklearn.__version__,
        "estimator": type(model).__name__,
    }
    joblib.dump({"meta": full, "model": model}, Path(path))
    return full


def load_model(path: str | Path) -> tuple[Model, dict[str, Any]]:
    """Read a model file; ModelError names the file and what is wrong with it."""
    p = Path(path)
    try:
        blob = joblib.load(p)
    except FileNotFoundError:
        raise ModelError(f"{p}: no such model file") from None
    except Exception as e:  # joblib/pickle raise many kinds on a foreign or damaged file
        raise ModelError(f"{p}: not a readable model file ({type(e).__name__}: {e})") from None
    if not isinstance(blob, dict) or not isinstance(blob.get("meta"), dict):
        raise ModelError(f"{p}: not a pcrc orientation model (no metadata)")
    meta: dict[str, Any] = blob["meta"]
    if meta.get("format") != FORMAT:
        raise ModelError(f"{p}: format {meta.get('format')!r}, expected {FORMAT!r}")
    for key, have in (("pcrc_version", __version__), ("sklearn_version", sklearn.__version__)):
        if meta.get(key) != have:
            raise ModelError(
                f"{p}: saved with {key.split('_')[0]} {meta.get(key)}, this is {have};"
                " retrain with `pcrc orientation train`"
            )
    model = blob.get("model")
    if not isinstance(model, OrientationSVM | OrientationBayes):
        raise ModelError(f"{p}: holds a {type(model).__name__}, not an orientation classifier")
    return model, meta
