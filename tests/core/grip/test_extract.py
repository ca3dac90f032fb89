"""Labelled frames cut from a recorded bag by a labels CSV."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.bags.grip import extract_bag as extract
from pcrc_nodes.core.grip.errors import DataError
from pcrc_nodes.core.grip.extract import read_labels
from tests.helpers.grip_lab import record_session


def test_extract_returns_exactly_the_labelled_frames(tmp_path: Path) -> None:
    """Every labelled frame comes back with its mark, grasp, subject and set; gaps are left out."""
    bag, labels, truth, sets = record_session(tmp_path, subjects=2, frames=4)
    ex = extract(bag, labels)
    assert np.array_equal(ex.data.X, truth.X)
    assert np.array_equal(ex.data.y, truth.y)
    assert np.array_equal(ex.data.grasp, truth.grasp)
    assert np.array_equal(ex.data.subject, truth.subject)
    assert ex.set_ is not None and np.array_equal(ex.set_, sets)
    assert ex.frames_in_bag == truth.n + 3 * len(ex.per_row) and set(ex.per_row) == {4}
    assert ex.rejected == {}


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("start_s,end_s,position,grasp\n0,1,2,3\n", "missing column.*subject"),
        ("start_s,end_s,position,grasp,subject\n0,1,18,1,1\n", r":2: position = 18"),
        ("start_s,end_s,position,grasp,subject\n2,1,3,1,1\n", r":2: need 0 <= start_s < end_s"),
        ("start_s,end_s,position,grasp,subject\n0,x,3,1,1\n", r"end_s = 'x' is not a number"),
        ("start_s,end_s,position,grasp,subject\n0,2,3,1,1\n1,3,4,2,1\n", r":3: range 1..3 s over"),
        ("start_s,end_s,position,grasp,subject,set\n0,2,3,1,1,XX\n", "expected LF or LR"),
        ("start_s,end_s,position,grasp,subject\n0,2,3.5,1,1\n", "must be an integer"),
        (
            "start_s,end_s,position,grasp,subject,set\n0,1,3,1,1,LF\n1,2,4,2,1,\n",
            ":3: set is empty",
        ),
    ],
)
def test_bad_labels_name_line_and_column(tmp_path: Path, text: str, match: str) -> None:
    """A bad labels CSV is refused with the file, line and column of the problem."""
    p = tmp_path / "labels.csv"
    p.write_text(text)
    with pytest.raises(DataError, match=match):
        read_labels(p)


def test_range_without_frames_and_missing_topic(tmp_path: Path) -> None:
    """A label range past the bag's end, or a bag without frames, is a clear error."""
    bag, labels, _, _ = record_session(tmp_path, subjects=1, frames=2)
    late = tmp_path / "late.csv"
    late.write_text("start_s,end_s,position,grasp,subject\n500,501,3,1,1\n")
    with pytest.raises(DataError, match=r"no frames in the range of line\(s\) 2"):
        extract(bag, late)
    with pytest.raises(DataError, match="no sensor_msgs/msg/Image topic '/other'"):
        extract(bag, labels, topic="/other")


def test_suggest_ranges_finds_each_grasp(tmp_path: Path) -> None:
    """--suggest's ranges: one per recorded grasp, each covering that grasp's frames only."""
    from pcrc_nodes.bags.grip import read_frames
    from pcrc_nodes.core.grip.extract import suggest_ranges

    bag, labels, _, _ = record_session(tmp_path, subjects=1, frames=6, gap=6)
    stamps, frames, _, _ = read_frames(bag)
    found = suggest_ranges(stamps, frames, min_s=0.05)
    truth = [(r.start_s, r.end_s) for r in read_labels(labels)]
    assert len(found) == len(truth)
    for (a, b), (ta, tb) in zip(found, truth, strict=True):
        assert abs(a - ta) < 1e-6 and abs(b - tb) < 1e-6


HEAD = "start_s,end_s,position,grasp,subject\n"


@pytest.mark.parametrize(
    ("body", "match"),
    [
        ("0,1,1,99999999999999999999999,1\n", r"grasp = 1e\+23 is out of range"),  # was exit 70
        ("0,1,1,1,-3000000000\n", r"subject = -3e\+09 is out of range"),
        ("0,1,1,1," + "9" * 100_000 + "\n", r"\(100000 characters\)' is not finite"),
        ("0,1,1," + "x" * 5000 + ",1\n", r"grasp = 'x{40}\.\.\. \(5000 characters\)' is not a"),
        ("nan,inf,1,1,1\n", "start_s = 'nan' is not finite"),
        ("1e300,1e301,1e300,1,1\n", r"position = 1e\+300 is out of range"),
    ],
)
def test_crafted_label_csvs_are_one_line_errors(tmp_path: Path, body: str, match: str) -> None:
    """Crafted labels (numbers past int32, 100 000-digit numbers, NaN, 1e300): a DataError naming
    the file, line and column, with a long value cut short, never an internal error."""
    f = tmp_path / "labels.csv"
    f.write_text(HEAD + body, encoding="utf-8")
    with pytest.raises(DataError, match=match) as e:
        read_labels(f)
    assert "\n" not in str(e.value) and len(str(e.value)) < 300
