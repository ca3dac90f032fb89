"""A lab's own orientation data: the ``.npz`` schema, strict validation, reading and writing.

Schema (one file, ``numpy.savez``):

* ``X`` -- (N, 10, 16) or (N, 160) raw TMMAS cell values P, finite integers 0..127
  (row-major: rows along the bar, columns around it, column 0 on mark 1);
* ``y`` -- (N,) marks 1..17, the label of each frame;
* ``grasp`` -- (N,) integer id of the grasp each frame belongs to (frames of one grasp are
  never split between training and test folds);
* ``subject`` -- (N,) integer id of the subject (scenario 2 leaves one subject out);
* ``set`` -- optional (N,) 1 = LF (hand aligned with a mark: training), 2 = LR (random
  orientations: test), the thesis's protocol (3.2.1). Without it every frame is both.

Frames in volts or another unit are refused unless a ``scale`` is given explicitly
(P = round(X * scale), which must then lie in 0..127). Nothing is clipped, wrapped or replaced.
"""

from __future__ import annotations

import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from pcrc_nodes.core.grip.dataset import OrientationSet
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.npz import NpzError, read_members
from pcrc_nodes.core.grip.sensor import COLS, N_POSITIONS, P_MAX, ROWS

__all__ = [
    "LF",
    "LR",
    "LabDataset",
    "constant_frames",
    "read_npz",
    "validate_frames",
    "write_npz",
]

LF, LR = 1, 2
_CELLS = ROWS * COLS


class LabDataset(NamedTuple):
    """Validated frames with their labels; ``set_`` is LF/LR per frame (LF|LR both when absent)."""

    data: OrientationSet
    set_: NDArray[np.int64] | None
    warnings: tuple[str, ...]

    def part(self, which: int) -> OrientationSet:
        """The LF or LR frames (every frame when the file has no ``set``)."""
        if self.set_ is None:
            return self.data
        return self.data.take(self.set_ == which)


def validate_frames(
    X: NDArray[np.generic], where: str, scale: float | None = None
) -> NDArray[np.uint8]:
    """Raw frames as (N, 160) uint8, refusing anything that is not finite integers 0..127.

    ``scale`` (explicit only) converts another unit: P = round(X * scale)."""
    a = np.asarray(X)
    if a.ndim == 3 and a.shape[1:] == (ROWS, COLS):
        a = a.reshape(len(a), _CELLS)
    if a.ndim != 2 or a.shape[1] != _CELLS:
        raise DataError(f"{where}: X must be (N, 10, 16) or (N, 160), got {a.shape}")
    if len(a) == 0:
        raise DataError(f"{where}: X holds no frames")
    if a.dtype.kind not in "biuf":
        raise DataError(f"{where}: X must be numeric, got dtype {a.dtype}")
    if a.dtype.kind in "biu" and scale is None:  # integers: no float copy (8 times the size)
        lo_i, hi_i = int(a.min()), int(a.max())
        if lo_i < 0 or hi_i > P_MAX:
            n_bad = int(np.count_nonzero((a < 0) | (a > P_MAX)))
            raise DataError(
                f"{where}: {n_bad} cell values outside 0..{P_MAX} (min {lo_i}, max {hi_i});"
                " nothing is clipped or wrapped"
            )
        return a.astype(np.uint8)
    v = a.astype(np.float64)
    bad = ~np.isfinite(v)
    if bad.any():
        rows = np.flatnonzero(bad.any(axis=1))
        raise DataError(
            f"{where}: {int(bad.sum())} non-finite cell values (NaN/inf) in {rows.size} frames,"
            f" first frame {int(rows[0])}"
        )
    if scale is not None:
        if not (np.isfinite(scale) and scale > 0):
            raise DataError(f"{where}: --scale must be a positive number, got {scale}")
        v = np.rint(v * scale)
    elif not np.all(v == np.rint(v)):
        frac = int(np.count_nonzero(v != np.rint(v)))
        raise DataError(
            f"{where}: {frac} cell values are not integers (max {v.max():.4g}): raw TMMAS values"
            " are integers 0..127; give --scale to convert another unit explicitly"
        )
    lo, hi = float(v.min()), float(v.max())
    if lo < 0 or hi > P_MAX:
        n_out = int(np.count_nonzero((v < 0) | (v > P_MAX)))
        hint = "" if scale is None else f" after scaling by {scale:g}"
        raise DataError(
            f"{where}: {n_out} cell values outside 0..{P_MAX}{hint} (min {lo:g}, max {hi:g});"
            " nothing is clipped or wrapped"
        )
    return v.astype(np.uint8)


def constant_frames(X: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Frames whose 160 cells all hold one value (an unplugged or shorted sensor)."""
    a = np.asarray(X).reshape(len(X), -1)
    out: NDArray[np.bool_] = np.all(a == a[:, :1], axis=1)
    return out


def _ints(f: Mapping[str, NDArray[Any]], key: str, n: int, where: str) -> NDArray[np.int64]:
    a = np.asarray(f[key])
    if a.shape != (n,):
        raise DataError(f"{where}: {key} must be ({n},) like X, got {a.shape}")
    if a.dtype.kind not in "biuf" or (
        a.dtype.kind == "f" and not np.all(np.isfinite(a) & (a == np.rint(a)))
    ):
        raise DataError(f"{where}: {key} must hold integers, got dtype {a.dtype}")
    return a.astype(np.int64)


def read_npz(
    path: str | Path,
    scale: float | None = None,
    *,
    min_classes: int = 2,
    min_groups: int = 2,
) -> LabDataset:
    """Read and validate a lab's ``.npz`` (schema above); DataError says what is wrong."""
    p = Path(path)
    where = str(p)
    try:
        f = read_members(p, ("X", "y", "grasp", "subject", "set"), optional=("set",))
    except FileNotFoundError:
        raise DataError(f"{where}: no such file") from None
    except (OSError, EOFError, zipfile.BadZipFile) as e:
        raise DataError(f"{where}: not a readable .npz ({e})") from None
    except NpzError as e:
        if str(e).endswith(": missing"):
            raise DataError(
                f"{where}: missing array {str(e).removesuffix(': missing')} (an orientation .npz"
                " holds X, y, grasp, subject; see docs/guides/grip-data.md)"
            ) from None
        raise DataError(f"{where}: unreadable array {e}") from None
    X = validate_frames(f["X"], where, scale)
    n = len(X)
    y = _ints(f, "y", n, where)
    grasp = _ints(f, "grasp", n, where)
    subject = _ints(f, "subject", n, where)
    set_ = _ints(f, "set", n, where) if "set" in f else None
    if not np.all((y >= 1) & (y <= N_POSITIONS)):
        bad = np.unique(y[(y < 1) | (y > N_POSITIONS)])
        raise DataError(f"{where}: y must hold marks 1..17, found {bad[:5].tolist()}")
    if set_ is not None and not np.all(np.isin(set_, (LF, LR))):
        raise DataError(f"{where}: set must hold 1 (LF) or 2 (LR)")
    classes = np.unique(y)
    if classes.size < min_classes:
        raise DataError(
            f"{where}: {classes.size} class(es) ({classes.tolist()}), at least {min_classes}"
            " marks are needed to train a classifier"
        )
    groups = np.unique(grasp)
    if groups.size < min_groups:
        raise DataError(
            f"{where}: {groups.size} grasp group(s), at least {min_groups} are needed"
            " (frames of one grasp are never split between training and test)"
        )
    warnings = []
    flat = constant_frames(X)
    if flat.any():
        warnings.append(
            f"{where}: {int(flat.sum())} of {n} frames are constant (every cell equal, e.g. an"
            f" unplugged sensor), first frame {int(np.flatnonzero(flat)[0])}"
        )
    data = OrientationSet(X, y, (y - 1).astype(np.float64), grasp, subject)
    return LabDataset(data, set_, tuple(warnings))


def write_npz(
    path: str | Path, data: OrientationSet, set_: NDArray[np.int64] | None = None
) -> Path:
    """Write frames in the schema above (X as (N, 10, 16) uint8)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    arrays = {
        "X": np.asarray(data.X, dtype=np.uint8).reshape(-1, ROWS, COLS),
        "y": np.asarray(data.y, dtype=np.int64),
        "grasp": np.asarray(data.grasp, dtype=np.int64),
        "subject": np.asarray(data.subject, dtype=np.int64),
    }
    if set_ is not None:
        arrays["set"] = np.asarray(set_, dtype=np.int64)
    with p.open("wb") as fh:
        # numpy's stub lets **arrays reach the allow_pickle: bool keyword
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
    return p
