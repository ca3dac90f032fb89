"""A lab's .npz: strict validation (integers 0..127, --scale explicit, classes, groups)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.core.grip.data import LF, LR, read_npz, validate_frames, write_npz
from pcrc_nodes.core.grip.dataset import make_study
from pcrc_nodes.core.grip.errors import DataError


def _file(tmp_path: Path, **over: object) -> Path:
    lf = make_study(2, seed=1, frames=4).lf_of([1, 2])
    arrays: dict[str, object] = {
        "X": lf.X.reshape(-1, 10, 16),
        "y": lf.y,
        "grasp": lf.grasp,
        "subject": lf.subject,
    }
    arrays.update(over)
    p = tmp_path / "d.npz"
    np.savez(p, **{k: v for k, v in arrays.items() if v is not None})  # type: ignore[arg-type]
    return p


def test_valid_file_round_trips(tmp_path: Path) -> None:
    """A valid file reads back unchanged; write_npz writes the same schema with sets."""
    ds = read_npz(_file(tmp_path))
    assert ds.data.X.shape == (2 * 51 * 4, 160) and ds.set_ is None and not ds.warnings
    sets = np.where(np.arange(ds.data.n) % 2 == 0, LF, LR)
    again = read_npz(write_npz(tmp_path / "w.npz", ds.data, sets))
    assert np.array_equal(again.data.X, ds.data.X) and np.array_equal(again.data.y, ds.data.y)
    assert again.part(LR).n == ds.data.n // 2


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ("nan", "non-finite"),
        ("wrap", "outside 0..127"),
        ("negative", "outside 0..127"),
        ("volts", "not integers.*--scale"),
        ("one_class", "1 class"),
        ("one_grasp", "1 grasp group"),
        ("no_subject", "missing array.*subject"),
        ("bad_mark", "marks 1..17"),
        ("short_y", r"y must be \(408,\)"),
    ],
)
def test_bad_input_refused_with_reason(tmp_path: Path, change: str, match: str) -> None:
    """Each kind of corrupt input is refused with an error that says what is wrong."""
    lf = make_study(2, seed=1, frames=4).lf_of([1, 2])
    X = lf.X.astype(np.float64)
    over: dict[str, object] = {}
    if change == "nan":
        X[3, 7] = np.nan
        over["X"] = X
    elif change == "wrap":
        over["X"] = X + 200  # values a uint8 cast would silently wrap
    elif change == "negative":
        X[0, 0] = -1
        over["X"] = X
    elif change == "volts":
        over["X"] = X / 127 * 3.3  # volt-scale floats a cast would truncate to zeros
    elif change == "one_class":
        over["y"] = np.full(lf.n, 4)
    elif change == "one_grasp":
        over["grasp"] = np.zeros(lf.n, dtype=int)
    elif change == "no_subject":
        over["subject"] = None
    elif change == "bad_mark":
        over["y"] = np.where(lf.y == 1, 18, lf.y)
    elif change == "short_y":
        over["y"] = lf.y[:-1]
    with pytest.raises(DataError, match=match):
        read_npz(_file(tmp_path, **over))


def test_scale_is_explicit(tmp_path: Path) -> None:
    """Volt-scale frames load only with --scale, and land on the raw values."""
    lf = make_study(2, seed=1, frames=4).lf_of([1, 2])
    volts = lf.X.astype(np.float64) * (3.3 / 127)
    p = _file(tmp_path, X=volts)
    ds = read_npz(p, scale=127 / 3.3)
    assert np.array_equal(ds.data.X, lf.X)
    with pytest.raises(DataError, match=r"outside 0..127 after scaling by 1000"):
        read_npz(p, scale=1000.0)


def test_constant_frames_warned(tmp_path: Path) -> None:
    """All-zero frames (an unplugged sensor) load with a warning that counts them."""
    lf = make_study(2, seed=1, frames=4).lf_of([1, 2])
    X = lf.X.copy()
    X[10:13] = 0
    ds = read_npz(_file(tmp_path, X=X))
    assert len(ds.warnings) == 1 and "3 of 408 frames are constant" in ds.warnings[0]


def test_validate_frames_shapes() -> None:
    """(N, 10, 16) and (N, 160) are accepted; other shapes and empty arrays are not."""
    assert validate_frames(np.zeros((2, 10, 16)), "x").shape == (2, 160)
    with pytest.raises(DataError, match=r"\(N, 10, 16\)"):
        validate_frames(np.zeros((2, 16, 10)), "x")
    with pytest.raises(DataError, match="no frames"):
        validate_frames(np.zeros((0, 160)), "x")


def test_array_source_is_strict_too(tmp_path: Path) -> None:
    """The publisher's file source refuses NaN and volts, and takes volts with a scale."""
    from pcrc_nodes.core.grip.source import ArraySource

    frames = np.random.default_rng(0).integers(2, 30, (5, 10, 16))
    np.savez(tmp_path / "ok.npz", frames=frames)
    assert np.array_equal(ArraySource(tmp_path / "ok.npz").next_frame(), frames[0])
    bad = frames.astype(float)
    bad[2, 3, 4] = np.nan
    np.savez(tmp_path / "nan.npz", frames=bad)
    with pytest.raises(DataError, match="non-finite"):
        ArraySource(tmp_path / "nan.npz")
    np.savez(tmp_path / "volts.npz", frames=frames * (3.3 / 127))
    with pytest.raises(DataError, match="not integers"):
        ArraySource(tmp_path / "volts.npz")
    src = ArraySource(tmp_path / "volts.npz", scale=127 / 3.3)
    assert np.array_equal(src.next_frame(), frames[0])
