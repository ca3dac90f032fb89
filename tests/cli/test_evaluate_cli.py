"""`pcrc evaluate CONFIG INPUT.csv -o OUT.csv` end to end, on C4 CSVs built in tmp_path."""

from __future__ import annotations

import csv
import math
import re
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from pcrc_nodes.cli.main import main
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.pipeline import Pipeline

ROOT = Path(__file__).resolve().parents[2]
C4 = ROOT / "config" / "anbot_role_change.yaml"
COLUMNS = [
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

Row = tuple[float, float, float, float]  # t, path_error, bm, bb


def _write_input(path: Path, rows: Sequence[Row], header: str = "t,path_error,bm,bb") -> Path:
    lines = [header, *(f"{t:.6f},{e:.6g},{bm:g},{bb:g}" for t, e, bm, bb in rows)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _read_output(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
        return list(reader.fieldnames or []), rows


def _run(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[str, str]:
    main(["evaluate", *map(str, args)])
    out = capsys.readouterr()
    return out.out, out.err


def _fail(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str]:
    with pytest.raises(SystemExit) as info:
        main(["evaluate", *map(str, args)])
    code = info.value.code
    assert isinstance(code, int)
    return code, capsys.readouterr().err


def _drift(t: float) -> float:
    """Path error drifting out to 0.12 m from 3 s to 7 s, held, and back on the path at 10 s."""
    if t < 3.0:
        return 0.005
    if t < 10.0:
        return min(0.12, 0.005 + 0.03 * (t - 3.0))
    return 0.005


def _samples(t0: float, hz: float, duration: float, error: Callable[[float], float]) -> list[Row]:
    n = round(duration * hz)
    return [(t0 + k / hz, error(k / hz), 1.0, 1.0) for k in range(n + 1)]


def test_output_columns_exactly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The output has exactly t, phi.a, C, C_bar, C_dot_bar, C_ddot_bar, omega1..3, Omega, authority."""
    src = _write_input(tmp_path / "in.csv", _samples(0.0, 10, 3.0, _drift))
    _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    header, rows = _read_output(tmp_path / "out.csv")
    assert header == COLUMNS
    assert len(rows) == 31
    assert {r["authority"] for r in rows} <= {"HUMAN", "ROBOT"}


def test_tick_grid_and_zero_order_hold(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Ticks are t0 + k 0.1 from first to last sample; each sees its latest sample at or before it."""
    t0 = 12.34
    # samples half-way between ticks; the error jumps at t0 + 1.05, the switch drops at t0 + 2.0
    rows: list[Row] = [(t0, 0.0, 1.0, 1.0)]
    rows += [(t0 + 0.05 + 0.1 * k, 0.0 if k < 10 else 0.07, 1.0, 1.0) for k in range(20)]
    rows += [(t0 + 2.0, 0.07, 0.0, 1.0), (t0 + 2.47, 0.07, 0.0, 1.0)]
    src = _write_input(tmp_path / "in.csv", rows)
    _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    _, out = _read_output(tmp_path / "out.csv")
    ticks = [float(r["t"]) for r in out]
    assert ticks == pytest.approx([t0 + 0.1 * k for k in range(25)], abs=1e-6)
    phi = [float(r["phi.a"]) for r in out]
    assert phi[:11] == [1.0] * 11  # t0 .. t0 + 1.0 still see error 0
    step = 0.02 - 0.2 / (1 + math.exp(-117.778 * (0.07 - 0.075)))
    assert phi[11] == pytest.approx(1.0 + step, rel=1e-6)  # t0 + 1.1 sees the sample at t0 + 1.05
    assert phi[19] == pytest.approx(1.0 + 9 * step, rel=1e-6)
    assert 0.4 < phi[19] < 0.7
    assert phi[20:] == [phi[19]] * 5  # from t0 + 2.0 (a sample exactly on the tick) Bm = 0


def test_output_matches_the_model_stepped_by_hand(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Every output number equals the pipeline stepped on an independently held 50 Hz input."""
    rows = _samples(5.0, 50, 14.0, _drift)
    src = _write_input(tmp_path / "in.csv", rows)
    _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    _, out = _read_output(tmp_path / "out.csv")
    pipe = Pipeline(load_case_study(C4))
    stamps = [float(f"{r[0]:.6f}") for r in rows]
    assert len(out) == 141
    for k, line in enumerate(out):
        tick = stamps[0] + 0.1 * k
        i = max(j for j, s in enumerate(stamps) if s <= tick + 1e-9)
        _, e, bm, bb = rows[i]
        r = pipe.step(tick, {"path_error": float(f"{e:.6g}"), "bm": bm, "bb": bb})
        s = r.state
        expected = [r.phi["a"], s.C, s.C_bar, s.C_dot_bar, s.C_ddot_bar]
        expected += [s.omega1, s.omega2, s.omega3, s.Omega]
        got = [float(line[c]) for c in COLUMNS[1:-1]]
        assert got == pytest.approx(expected, rel=1e-8, abs=1e-9)
        assert line["authority"] == s.authority.value


def test_drift_hands_control_to_robot_and_back(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A drifting path error with both switches held gives ROBOT; returning to the path gives HUMAN."""
    src = _write_input(tmp_path / "in.csv", _samples(0.0, 50, 25.0, _drift))
    stdout, _ = _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    _, out = _read_output(tmp_path / "out.csv")
    auth = [r["authority"] for r in out]
    changes = [k for k in range(1, len(auth)) if auth[k] != auth[k - 1]]
    assert auth[0] == auth[-1] == "HUMAN"
    assert [auth[k] for k in changes] == ["ROBOT", "HUMAN"]
    to_robot, to_human = (float(out[k]["t"]) for k in changes)
    assert 3.0 < to_robot < 10.0 < to_human < 25.0
    robot_omega = [float(r["Omega"]) for r in out if r["authority"] == "ROBOT"]
    assert all(o < 0 for o in robot_omega)
    # the summary names the same changes and the time under robot control
    assert re.search(rf"t =\s+{to_robot:.1f} s\s+-> ROBOT", stdout)
    assert re.search(rf"t =\s+{to_human:.1f} s\s+-> HUMAN", stdout)
    assert f"robot in control    {to_human - to_robot:.1f} s" in stdout


def test_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The summary prints duration, minimum confidence, role changes with times and robot time."""
    src = _write_input(tmp_path / "in.csv", _samples(100.0, 10, 25.0, _drift))
    stdout, _ = _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    _, out = _read_output(tmp_path / "out.csv")
    c_min = min(float(r["C"]) for r in out)
    t_min = next(float(r["t"]) for r in out if float(r["C"]) == c_min)
    robot_ticks = sum(r["authority"] == "ROBOT" for r in out)
    lines = stdout.splitlines()
    assert (
        lines[0] == f"ANBOT confidence-based role change (C4): 251 ticks -> {tmp_path / 'out.csv'}"
    )
    assert "duration            25.0 s" in lines
    assert f"minimum confidence  {c_min:.4f} at t = {t_min:.1f} s" in lines
    assert "role changes        2" in lines
    assert sum("-> ROBOT" in line or "-> HUMAN" in line for line in lines) == 2
    share = 100 * robot_ticks * 0.1 / 25.0
    assert f"robot in control    {robot_ticks * 0.1:.1f} s ({share:.1f} %)" in lines


def test_following_the_path_keeps_the_human_in_control(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Experiment 1: errors within 0.03 m give phi = 1, Omega = 100 throughout, no role change."""
    src = _write_input(
        tmp_path / "in.csv", _samples(0.0, 50, 20.0, lambda t: 0.03 * abs(math.sin(t)))
    )
    stdout, _ = _run(capsys, C4, src, "-o", tmp_path / "out.csv")
    _, out = _read_output(tmp_path / "out.csv")
    assert {r["phi.a"] for r in out} == {"1"}
    assert {r["Omega"] for r in out} == {"100"}
    assert "role changes        0" in stdout
    assert "robot in control    0.0 s (0.0 %)" in stdout


BAD_INPUT = [
    ("missing-column", "t,path_error,bm\n0,0,1\n0.1,0,1\n", "line 1", "bb"),
    ("non-numeric", "t,path_error,bm,bb\n0,0,1,1\n0.1,far,1,1\n", "line 3", "'path_error'"),
    ("non-increasing", "t,path_error,bm,bb\n0,0,1,1\n0.2,0,1,1\n0.1,0,1,1\n", "line 4", "'t'"),
    ("nan", "t,path_error,bm,bb\n0,0,1,1\n0.1,0,1,1\n0.2,0,NaN,1\n", "line 4", "'bm'"),
]


@pytest.mark.parametrize(
    ("text", "line", "column"), [b[1:] for b in BAD_INPUT], ids=[b[0] for b in BAD_INPUT]
)
def test_bad_input_exits_2_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, line: str, column: str
) -> None:
    """Bad input exits with code 2, names the line and column, and writes no output at all."""
    src = tmp_path / "in.csv"
    src.write_text(text, encoding="utf-8")
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    code, err = _fail(capsys, C4, src, "-o", out_dir / "out.csv")
    assert code == 2
    assert err.startswith("pcrc: error: ")
    assert str(src) in err
    assert line in err
    assert column in err
    assert list(out_dir.iterdir()) == []


def test_bad_input_keeps_earlier_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A failed run leaves an existing output file untouched."""
    out = tmp_path / "out.csv"
    out.write_text("from an earlier run\n", encoding="utf-8")
    src = tmp_path / "in.csv"
    src.write_text("t,path_error,bm,bb\n0,0,1,1\n0,0,1,1\n", encoding="utf-8")
    code, _ = _fail(capsys, C4, src, "-o", out)
    assert code == 2
    assert out.read_text(encoding="utf-8") == "from an earlier run\n"


def test_bad_config_exits_2_naming_file_and_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A broken config exits 2 with the ConfigError naming the file and the key, and writes nothing."""
    cfg = tmp_path / "c4.yaml"
    cfg.write_text(C4.read_text(encoding="utf-8").replace("c_thresh: 0.7", "c_thresh: 0.5"))
    src = _write_input(tmp_path / "in.csv", _samples(0.0, 10, 1.0, _drift))
    code, err = _fail(capsys, cfg, src, "-o", tmp_path / "out.csv")
    assert code == 2
    assert f"{cfg}: role_change: c_thresh = 0.5" in err
    assert not (tmp_path / "out.csv").exists()


def test_missing_output_option_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """-o is required."""
    src = _write_input(tmp_path / "in.csv", _samples(0.0, 10, 1.0, _drift))
    code, err = _fail(capsys, C4, src)
    assert code == 2
    assert "-o" in err


def test_console_entry_point_in_a_subprocess(tmp_path: Path) -> None:
    """The entry point run as its own process exits 0 on good input and 2 on bad."""
    src = _write_input(tmp_path / "in.csv", _samples(0.0, 20, 12.0, _drift))
    cmd = [sys.executable, "-c", "from pcrc_nodes.cli.main import main; main()", "evaluate"]
    ok = subprocess.run(
        [*cmd, str(C4), str(src), "-o", str(tmp_path / "out.csv")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert ok.returncode == 0, ok.stderr
    assert "-> ROBOT" in ok.stdout
    assert _read_output(tmp_path / "out.csv")[0] == COLUMNS
    bad = tmp_path / "bad.csv"
    bad.write_text("t,path_error,bm,bb\n0,0,1,1\n0.1,,1,1\n", encoding="utf-8")
    fail = subprocess.run(
        [*cmd, str(C4), str(bad), "-o", str(tmp_path / "bad_out.csv")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert fail.returncode == 2
    assert "line 3, column 'path_error'" in fail.stderr
    assert not (tmp_path / "bad_out.csv").exists()


# ---------------------------------------------------------------- issue 14: hostile input


def test_a_named_mcap_means_that_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`evaluate C dir/other.mcap` evaluates other.mcap, not the bag metadata.yaml lists (the
    probe got the listed bag's results with exit 0)."""
    import shutil

    c3 = ROOT / "config" / "teleop_maze.yaml"
    bag = tmp_path / "maze_expert"
    shutil.copytree(ROOT / "bags" / "maze_expert", bag)
    shutil.copy(ROOT / "bags" / "maze_novice" / "maze_novice.mcap", bag / "other.mcap")
    _run(capsys, c3, bag / "other.mcap", "-o", tmp_path / "other.csv")
    _run(capsys, c3, ROOT / "bags" / "maze_novice", "-o", tmp_path / "novice.csv")
    _run(capsys, c3, bag, "-o", tmp_path / "expert.csv")
    other = (tmp_path / "other.csv").read_text()
    assert other == (tmp_path / "novice.csv").read_text()
    assert other != (tmp_path / "expert.csv").read_text()


def test_output_through_a_symlink_writes_its_target(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """-o naming a symlink writes the file it points to; the link stays a link."""
    src = _write_input(tmp_path / "in.csv", [(i / 10, 0.01, 1, 1) for i in range(30)])
    (tmp_path / "results").mkdir()
    target = tmp_path / "results" / "run.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "latest.csv"
    link.symlink_to(target)
    _run(capsys, C4, src, "-o", link)
    assert link.is_symlink() and link.resolve() == target
    cols, rows = _read_output(target)
    assert cols == COLUMNS and len(rows) == 30
    assert target.stat().st_mode & 0o777 == 0o640  # the file's mode is kept
    assert not list((tmp_path / "results").glob(".run.csv.*"))  # no temporary left


def test_tick_cap_refuses_before_allocating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """t = 0 then 1e9 (ns given as s): refused at once with the units hint, not 1e10 ticks
    (the probe saw 44 MB/s of growth and no end)."""
    import resource
    import time

    src = tmp_path / "ns.csv"
    src.write_text("t,path_error,bm,bb\n0,0.01,1,1\n1e9,0.01,1,1\n")
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.monotonic()
    code, err = _fail(capsys, C4, src, "-o", tmp_path / "o.csv")
    took = time.monotonic() - t0
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0
    assert code == 2
    assert "t spans 1e+09 s = 1e+10 ticks of 0.1 s, over the cap of 10000000" in err
    assert "nanoseconds given as seconds?" in err
    assert not (tmp_path / "o.csv").exists()
    print(f"refused in {took * 1000:.0f} ms, peak RSS grew {grown_kib} KiB")
    assert grown_kib < 50_000


def test_max_ticks_option_allows_a_long_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--max-ticks moves the cap: 101 ticks pass with the default and fail with 100."""
    src = _write_input(tmp_path / "in.csv", [(0.0, 0.01, 1, 1), (10.0, 0.01, 1, 1)])
    _run(capsys, C4, src, "-o", tmp_path / "a.csv")
    code, err = _fail(capsys, C4, src, "-o", tmp_path / "b.csv", "--max-ticks", "100")
    assert code == 2 and "101 ticks" in err and "cap of 100" in err
