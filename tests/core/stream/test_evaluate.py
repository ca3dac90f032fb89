"""Offline evaluation core: CSV reading with row/column errors, tick grid, atomic output."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study
from pcrc_nodes.core.model.pipeline import hold_on_grid
from pcrc_nodes.core.stream.evaluate import (
    Samples,
    evaluate_csv,
    evaluate_samples,
    hold_stream,
    output_columns,
    read_signals_csv,
    result_rows,
    write_results_csv,
)
from pcrc_nodes.errors import InputError

CONFIG = Path(__file__).resolve().parents[3] / "config"
C4_SIGNALS = ("path_error", "bm", "bb")


def _c4() -> CaseStudy:
    return load_case_study(CONFIG / "anbot_role_change.yaml")


def _write(tmp_path: Path, text: str, name: str = "in.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_time_and_wanted_columns(tmp_path: Path) -> None:
    """t and the named signals are read as floats; other columns are ignored."""
    path = _write(tmp_path, "note,t,bb,path_error,bm\nx,0.0,1,0.01,1\ny,0.02,0,0.5e-2,1\n")
    s = read_signals_csv(path, C4_SIGNALS)
    assert list(s.times) == [0.0, 0.02]
    assert list(s.rows) == [
        {"path_error": 0.01, "bm": 1.0, "bb": 1.0},
        {"path_error": 0.005, "bm": 1.0, "bb": 0.0},
    ]


def test_tolerates_spaces_and_blank_lines(tmp_path: Path) -> None:
    """Padded headers and cells, and blank lines, are accepted."""
    path = _write(tmp_path, " t , path_error ,bm,bb\n 0 , 0.1 ,1,1\n\n,,,\n0.1,0.2,1,1\n")
    s = read_signals_csv(path, C4_SIGNALS)
    assert list(s.times) == [0.0, 0.1]
    assert s.rows[1]["path_error"] == 0.2


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("t,path_error,bm\n0,0,1\n", "line 1: missing column(s) bb"),
        ("time,path_error,bm,bb\n0,0,1,1\n", "line 1: missing column(s) t"),
        (
            "t,path_error,bm,bb\n0,0,1,1\n0.1,abc,1,1\n",
            "line 3, column 'path_error': 'abc' is not a number",
        ),
        ("t,path_error,bm,bb\n0,0,1,1\n0.1,0,1\n", "line 3, column 'bb': '' is not a number"),
        (
            "t,path_error,bm,bb\n0,0,1,1\n0.1,nan,1,1\n",
            "line 3, column 'path_error': 'nan' is not finite",
        ),
        ("t,path_error,bm,bb\n0,0,1,1\n0.1,0,inf,1\n", "line 3, column 'bm': 'inf' is not finite"),
        ("t,path_error,bm,bb\nNaN,0,1,1\n", "line 2, column 't': 'NaN' is not finite"),
        (
            "t,path_error,bm,bb\n0,0,1,1\n0.1,0,1,1\n0.1,0,1,1\n",
            "line 4, column 't': 0.1 does not increase",
        ),
        ("t,path_error,bm,bb\n0.5,0,1,1\n0.4,0,1,1\n", "line 3, column 't': 0.4 does not increase"),
        (
            "t,path_error,bm,bb\n0.75,0,1,1\n0.7500000000000001,0,1,1\n",
            "line 3, column 't': 0.7500000000000001 is the same nanosecond as the previous 0.75",
        ),
        ("t,path_error,bm,bb\n", "no data rows"),
        ("", "empty file"),
    ],
    ids=[
        "missing-signal",
        "missing-t",
        "non-numeric",
        "short-row",
        "nan",
        "inf",
        "nan-time",
        "repeated-time",
        "decreasing-time",
        "same-nanosecond",
        "header-only",
        "empty",
    ],
)
def test_bad_input_names_line_and_column(tmp_path: Path, text: str, where: str) -> None:
    """Malformed input raises InputError naming the file, the line and the column."""
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        read_signals_csv(path, C4_SIGNALS)
    assert str(info.value).startswith(f"{path}: ")
    assert where in str(info.value)


def test_unreadable_input(tmp_path: Path) -> None:
    """A missing input file raises InputError naming it."""
    with pytest.raises(InputError, match="cannot read"):
        read_signals_csv(tmp_path / "absent.csv", C4_SIGNALS)


def test_tick_grid_from_first_to_last_sample() -> None:
    """Ticks are t0 + k 0.1 from the first sample to the last, whatever the input rate."""
    times = [3.0 + 0.02 * k for k in range(101)]  # 3.0 .. 5.0 at 50 Hz
    rows = [{"path_error": 0.0, "bm": 1.0, "bb": 1.0}] * len(times)
    res = evaluate_samples(_c4(), Samples(times, rows))
    assert [r.t for r in res] == pytest.approx([3.0 + 0.1 * k for k in range(21)])


def test_tick_grid_stops_at_last_sample() -> None:
    """A last sample between ticks ends the grid at the tick before it."""
    times = [0.0, 0.07, 0.25]
    rows = [{"path_error": 0.0, "bm": 1.0, "bb": 1.0}] * 3
    assert [r.t for r in evaluate_samples(_c4(), Samples(times, rows))] == pytest.approx(
        [0.0, 0.1, 0.2]
    )


def test_output_columns_c4() -> None:
    """C4 output columns, in order."""
    assert output_columns(_c4()) == [
        "t",
        "phi.a",
        "C",
        "C_bar",
        "C_dot_bar",
        "C_ddot_bar",
        "omega1",
        "omega2",
        "omega3",
        "Omega",
        "authority",
    ]


def test_output_columns_c1_list_every_component() -> None:
    """One phi.<component> column per component, in config order."""
    case = load_case_study(CONFIG / "anbot_grit_blasting.yaml")
    cols = output_columns(case)
    assert cols[1:5] == ["phi.w", "phi.theta", "phi.p", "phi.F"]
    assert cols[5:] == output_columns(_c4())[2:]


def test_result_rows_format() -> None:
    """Rows carry t, the levels, the control state and the authority as text."""
    times = [0.0, 0.1]
    rows = [{"path_error": 0.0, "bm": 1.0, "bb": 1.0}] * 2
    out = list(result_rows(evaluate_samples(_c4(), Samples(times, rows))))
    assert out[0] == ["0.000000", "1", "1", "1", "0", "0", "0", "0", "100", "100", "HUMAN"]
    assert out[1][0] == "0.100000"


def test_write_results_csv(tmp_path: Path) -> None:
    """The output file has the header and one row per tick."""
    times = [0.1 * k for k in range(11)]
    rows = [{"path_error": 0.0, "bm": 1.0, "bb": 1.0}] * len(times)
    res = evaluate_samples(_c4(), Samples(times, rows))
    out = tmp_path / "sub" / "out.csv"
    write_results_csv(out, _c4(), res)
    with out.open(newline="", encoding="utf-8") as fh:
        table = list(csv.reader(fh))
    assert table[0] == output_columns(_c4())
    assert len(table) == 12
    assert list(tmp_path.joinpath("sub").iterdir()) == [out]


def test_write_results_csv_is_atomic(tmp_path: Path) -> None:
    """A failure while writing leaves neither a partial file nor a temporary one."""
    times = [0.0, 0.1]
    rows = [{"path_error": 0.0, "bm": 1.0, "bb": 1.0}] * 2
    res: list = list(evaluate_samples(_c4(), Samples(times, rows)))
    res.append("not a tick result")
    out = tmp_path / "out.csv"
    with pytest.raises(AttributeError):
        write_results_csv(out, _c4(), res)
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_previous_output(tmp_path: Path) -> None:
    """A failed write leaves an earlier output file as it was."""
    out = tmp_path / "out.csv"
    out.write_text("earlier\n", encoding="utf-8")
    with pytest.raises(AttributeError):
        write_results_csv(out, _c4(), [None])  # type: ignore[list-item]
    assert out.read_text(encoding="utf-8") == "earlier\n"
    assert list(tmp_path.iterdir()) == [out]


@settings(max_examples=60, deadline=None)
@given(
    gaps=st.lists(st.floats(0.001, 0.7), min_size=1, max_size=40),
    t_step=st.sampled_from([0.02, 0.1, 0.25]),
)
def test_hold_stream_equals_hold_on_grid(gaps: list[float], t_step: float) -> None:
    """The streaming grid gives exactly the ticks and held rows of the in-memory one."""
    times = [0.0]
    for g in gaps:
        times.append(times[-1] + g)
    rows = [{"x": float(i)} for i in range(len(times))]
    want = list(hold_on_grid(times, rows, t_step))
    got = list(hold_stream(zip(times, rows, strict=True), t_step))
    assert got == want


def test_streamed_evaluation_equals_the_in_memory_one(tmp_path: Path) -> None:
    """evaluate_csv (two streaming passes) gives the results of read + evaluate_samples."""
    lines = ["t,path_error,bm,bb"]
    lines += [f"{i * 0.037:.3f},{0.002 * (i % 40):.4f},1,{int(i % 90 > 5)}" for i in range(400)]
    path = _write(tmp_path, "\n".join(lines) + "\n")
    case = _c4()
    want = evaluate_samples(case, read_signals_csv(path, C4_SIGNALS))
    got = list(evaluate_csv(case, path, C4_SIGNALS))
    assert [list(r) for r in result_rows(got)] == [list(r) for r in result_rows(want)]
    assert len(got) == len(want) > 100
