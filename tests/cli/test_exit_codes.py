"""Exit codes that tell the truth: every bad-input case the adversarial probe found (issue 14)
runs as a `pcrc` process (forked from one that imported pcrc once; a few rows also as a
`pcrc` process of its own, which must agree) and must exit with the status in the table, one clear error
line and no traceback (0 success, 1 a tool could not do it, 2 bad input / configuration /
usage). Inputs are left untouched."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.helpers.crafted import (
    data_file,
    lying_record_bag,
    lying_string_bag,
    model_array,
    model_file,
    model_meta,
    npy,
    npy_header,
    truncated_bag,
)
from tests.helpers.dds import claim_domain, subprocess_env
from tests.helpers.forkserver import ForkServer
from tests.helpers.processes import run_pcrc

pytestmark = pytest.mark.slow  # about 40 CLI subprocesses


ROOT = Path(__file__).resolve().parents[2]
C4 = ROOT / "config" / "anbot_role_change.yaml"
C3 = ROOT / "config" / "teleop_maze.yaml"
EXP2 = ROOT / "bags" / "anbot_exp2"
JEXO = ROOT / "bags" / "jexo_guided"

#: lines that count as the one error line
_ERROR = re.compile(r"^(Error: |pcrc: error: |pcrc node: error: )")


@dataclass(frozen=True)
class Case:
    """One row: the arguments (built in a scratch directory), the status, the message."""

    name: str
    args: Callable[[Path], list[str | Path]]
    code: int
    message: str  # regex the error line must match
    dds: bool = False  # needs a DDS domain of its own


def _csv(d: Path, name: str, body: bytes) -> Path:
    p = d / name
    p.write_bytes(b"t,path_error,bm,bb\n" + body)
    return p


def _good_csv(d: Path) -> Path:
    return _csv(d, "in.csv", b"".join(b"%.1f,0.01,1,1\n" % (i / 10) for i in range(50)))


def _copy_config(d: Path, replace: tuple[str, str] | None = None) -> Path:
    text = C4.read_text(encoding="utf-8")
    if replace is not None:
        assert replace[0] in text
        text = text.replace(*replace)
    p = d / "c4.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def _bag(d: Path) -> Path:
    dst = d / "maze_expert"
    if not dst.exists():
        shutil.copytree(ROOT / "bags" / "maze_expert", dst)
    return dst


def _laughs(d: Path) -> Path:
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 10):
        refs = ",".join([f"*a{i - 1}"] * 10)
        lines.append(f"a{i}: &a{i} [{refs}]")
    p = d / "laughs.yaml"
    p.write_text("\n".join(lines) + "\nname: x\n", encoding="utf-8")
    return p


def _cell(d: Path, tweak: Callable[[str], str]) -> Path:
    p = d / "cell_x.yaml"
    text = (ROOT / "config" / "cells" / "teleop_maze.yaml").read_text(encoding="utf-8")
    p.write_text(tweak(text.replace("config/", f"{ROOT}/config/")), encoding="utf-8")
    return p


def _not_executable(d: Path) -> Path:
    exe = d / "not_exec"
    exe.write_text("#!/bin/sh\n", encoding="utf-8")
    exe.chmod(0o644)
    return _cell(d, lambda t: t.replace("executable: pcrc-aggregator", f"executable: {exe}"))


def _dir_cell(d: Path) -> Path:
    p = d / "cell_dir.yaml"
    p.mkdir(exist_ok=True)
    return p


def _bad_expect(d: Path) -> Path:
    bag = _bag(d)
    (d / "maze_expert.expect.yaml").write_text("role_changes: [unclosed\n", encoding="utf-8")
    return bag


CASES = [
    # ---- pcrc evaluate: never destroy input (item 3)
    Case("-o is the input CSV", lambda d: ["evaluate", C4, _good_csv(d), "-o", d / "in.csv"],
         2, r"-o .*in\.csv: that is an input"),
    Case("-o is the config", lambda d: ["evaluate", _copy_config(d), _good_csv(d), "-o", d / "c4.yaml"],
         2, r"that is an input"),
    Case("-o is the bag's .mcap", lambda d: ["evaluate", C3, _bag(d), "-o", _bag(d) / "maze_expert.mcap"],
         2, r"that is an input"),
    Case("-o is the bag's metadata", lambda d: ["evaluate", C3, _bag(d) / "maze_expert.mcap", "-o", _bag(d) / "metadata.yaml"],
         2, r"that is an input"),
    Case("-o a symlink to the input", lambda d: ["evaluate", C4, _good_csv(d), "-o", _link(d, "in.csv")],
         2, r"that is an input"),
    Case("-o a hard link to the input", lambda d: ["evaluate", C4, _good_csv(d), "-o", _hardlink(d, "in.csv")],
         2, r"that is an input"),
    Case("-o on a read-only place", lambda d: ["evaluate", C4, _good_csv(d), "-o", "/sys/pcrc_out.csv"],
         2, r"/sys/pcrc_out\.csv: cannot write: (Permission denied|Read-only file system)"),
    Case("-o where nothing can be written", lambda d: ["evaluate", C4, _good_csv(d), "-o", _good_csv(d) / "x.csv"],
         2, r"cannot write: .*in\.csv is not a directory"),
    # ---- limits (item 4)
    Case("t in nanoseconds", lambda d: ["evaluate", C4, _csv(d, "ns.csv", b"0,0.01,1,1\n1e9,0.01,1,1\n"), "-o", d / "o.csv"],
         2, r"t spans 1e\+09 s .* nanoseconds given as seconds\?"),
    Case("t in milliseconds", lambda d: ["evaluate", C4, _csv(d, "ms.csv", b"0,0.01,1,1\n3.6e6,0.01,1,1\n"), "-o", d / "o.csv"],
         2, r"milliseconds given as seconds\?"),
    Case("t_step 1e-9", lambda d: ["evaluate", _copy_config(d, ("t_step: 0.1", "t_step: 1.0e-9")), _good_csv(d), "-o", d / "o.csv"],
         2, r"role_change\.t_step: expected greater than or equal to 0\.001, got 1e-09 \(float\)"),
    Case("billion laughs", lambda d: ["evaluate", _laughs(d), _good_csv(d), "-o", d / "o.csv"],
         2, r"more than 200000 YAML nodes once aliases are expanded"),
    # ---- not text, too long (the probe's tracebacks)
    Case("non-UTF-8 CSV", lambda d: ["evaluate", C4, _csv(d, "latin.csv", b"0,0.01,1,1\n0.1,\xe9,1,1\n"), "-o", d / "o.csv"],
         2, r"line 3: not UTF-8 text \(byte 0xe9\)"),
    Case("non-UTF-8 YAML", lambda d: ["evaluate", _latin_yaml(d), _good_csv(d), "-o", d / "o.csv"],
         2, r"line 1: not UTF-8 text"),
    Case("CSV field over 128 KiB", lambda d: ["evaluate", C4, _csv(d, "long.csv", b"0,\"" + b"9" * 200_000 + b"\",1,1\n"), "-o", d / "o.csv"],
         2, r"line \d+: not valid CSV: field larger than field limit"),
    Case("a directory as config", lambda d: ["evaluate", d, _good_csv(d), "-o", d / "o.csv"],
         2, r"Error: Invalid value for 'CONFIG'.*is a directory"),
    Case("a directory that is no bag", lambda d: ["evaluate", C4, _empty_dir(d), "-o", d / "o.csv"],
         2, r"not a readable rosbag2 bag"),
    Case("a .db3 that the metadata does not list", lambda d: ["evaluate", C3, _stray_db3(d), "-o", d / "o.csv"],
         2, r"run 'pcrc bag reindex"),
    Case("a malformed .expect.yaml", lambda d: ["report", _bad_expect(d), "-o", d / "rep"],
         2, r"maze_expert\.expect\.yaml: not valid YAML"),
    # ---- cells (pcrc up)
    Case("a cell path that is a directory", lambda d: ["up", _dir_cell(d)],
         2, r"is a directory, not a cell file"),
    Case("an executable that is not one", lambda d: ["up", _not_executable(d)],
         2, r"executable .*not_exec.* is neither beside this Python nor on PATH"),
    # ---- bags (items 5, 6)
    Case("record -e '['", lambda d: ["bag", "record", "-a", "-e", "[", "-o", d / "r"],
         2, r"Invalid value for '-e' / '--exclude': '\[' is not a regular expression"),
    Case("record --flush-period -1", lambda d: ["bag", "record", "-a", "--flush-period", "-1", "-o", d / "r"],
         2, r"Invalid value for '--flush-period'"),
    Case("play --rate nan", lambda d: ["bag", "play", _bag(d), "--rate", "nan"],
         2, r"Invalid value for '-r' / '--rate': must be a positive finite number, got nan"),
    Case("play --rate inf", lambda d: ["bag", "play", _bag(d), "--rate", "inf"],
         2, r"must be a positive finite number, got inf"),
    Case("play --clock 0", lambda d: ["bag", "play", _bag(d), "--clock", "0"],
         2, r"Invalid value for '--clock'"),
    Case("play --topics not in the bag", lambda d: ["bag", "play", _bag(d), "--topics", "/nope"],
         1, r"no topic /nope in the bag; it has .*/maze/pcrc/signals", dds=True),
    Case("report on a ROS 1 bag", lambda d: ["report", _ros1_bag(d), "-o", d / "rep_ros1"],
         2, r"old\.bag: a ROS 1 bag; pcrc reads rosbag2 bags .* rosbags-convert"),
    Case("info on a directory that is no bag", lambda d: ["bag", "info", _empty_dir(d)],
         1, r"cannot open bag"),
    Case("reindex a directory without a bag file", lambda d: ["bag", "reindex", _empty_dir(d)],
         1, r"reindex needs exactly one \.mcap or \.db3 file, found none"),
    Case("reindex a file that is no MCAP", lambda d: ["bag", "reindex", _fake_mcap(d)],
         1, r"not an MCAP file \(bad magic\)"),
    # ---- topic tools
    Case("topic echo with an invalid name", lambda d: ["topic", "echo", "bad name", "--timeout", "1"],
         2, r"'bad name' is not a valid topic name: topic name must not contain characters", dds=True),
    Case("topic hz with an invalid name", lambda d: ["topic", "hz", "/a//b", "--timeout", "1"],
         2, r"'/a//b' is not a valid topic name: topic name must not contain repeated '/'", dds=True),
    # ---- nan and negative seconds (each waited forever before: found by probing the options)
    Case("topic hz --timeout nan", lambda d: ["topic", "hz", "/x", "--timeout", "nan"],
         2, r"Invalid value for '--timeout': expected a finite number of seconds >= 0, got 'nan'"),
    Case("topic list --spin-time nan", lambda d: ["topic", "list", "--spin-time", "nan"],
         2, r"Invalid value for '--spin-time'"),
    Case("node list --spin-time -1", lambda d: ["node", "list", "--spin-time", "-1"],
         2, r"Invalid value for '--spin-time'"),
    Case("bag record -d nan", lambda d: ["bag", "record", "/x", "-d", "nan", "-o", d / "r"],
         2, r"Invalid value for '-d' / '--duration'"),
    Case("up --duration inf", lambda d: ["up", "teleop_maze", "--duration", "inf"],
         2, r"Invalid value for '--duration'"),
    Case("sim --rate nan", lambda d: ["sim", "maze", "-s", "expert", "--rate", "nan"],
         2, r"Invalid value for '--rate': expected a finite rate > 0"),
    # ---- authority keys
    Case("a key file that does not exist", lambda d: ["sim", "maze", "-s", "expert", "--ros-args", "-p", "sign_switches:=true", "-p", f"authority_key_file:={d / 'nope'}"],
         2, r"pcrc node: error: cell_simulator: authority key file .*nope: cannot read: No such file", dds=True),
    Case("a key file others can read", lambda d: ["sim", "maze", "-s", "expert", "--ros-args", "-p", "sign_switches:=true", "-p", f"authority_key_file:={_loose_key(d)}"],
         2, r"mode 644 lets others read it; run chmod 600", dds=True),
    # ---- sim
    Case("sim with an unknown scenario", lambda d: ["sim", "maze", "-s", "nope"],
         2, r"pcrc node: error: .*nope", dds=True),
    # ---- damaged files (issue 22, finding 5: each was exit 70, or an empty reason)
    Case("report on a bag cut off by a killed recorder", lambda d: ["report", truncated_bag(EXP2, d / "cut"), "-o", d / "rep"],
         2, r"cut.*(not a readable rosbag2 bag|unreadable MCAP)"),
    Case("evaluate on a bag cut off by a killed recorder", lambda d: ["evaluate", C4, truncated_bag(EXP2, d / "cut"), "-o", d / "o.csv"],
         2, r"cut.*not a readable rosbag2 bag"),
    Case("report on a CDR sequence length of 2**32-1", lambda d: ["report", _lying_commands(d), "-o", d / "rep"],
         2, r"seq: not a readable rosbag2 bag: SerdeError: Invalid sequence length 4294967295"),
    Case("view --bag on a CDR string length of 2**32-1", lambda d: ["view", "--bag", lying_string_bag(EXP2, d / "str"), "-o", d / "v.mcap"],
         2, r"str: not a readable rosbag2 bag: \w+"),
    Case("view --bag on a message record of 2**40 bytes", lambda d: ["view", "--bag", lying_record_bag(JEXO, d / "rec"), "-o", d / "v.mcap"],
         2, r"rec: not a readable rosbag2 bag: \w+"),
    Case("model with a declared shape of 72.8 TiB", lambda d: ["orientation", "test", "--model", _model(d, support_vectors_=npy_header((10**13,))), "--n-subjects", "2"],
         2, r"support_vectors_: shape \(10000000000000,\) of float64 needs 80000000000000 bytes"),
    Case("model with meta.json nested 100 000 deep", lambda d: ["orientation", "test", "--model", _model(d, **{"meta.json": npy("[" * 100_000 + "]" * 100_000)}), "--n-subjects", "2"],
         2, r"meta\.json nests deeper than 32 levels"),
    Case("model with float classes_", lambda d: ["orientation", "test", "--model", _model(d, classes_=npy(model_array("classes_") + 0.5)), "--n-subjects", "2"],
         2, r"classes_ must be distinct integer marks, got dtype float64"),
    Case("model with a NaN support vector", lambda d: ["orientation", "test", "--model", _model(d, support_vectors_=npy(_nan_sv())), "--n-subjects", "2"],
         2, r"array support_vectors_ holds NaN or inf"),
    Case("model with NaN in meta.json", lambda d: ["orientation", "test", "--model", _model(d, **{"meta.json": npy(_nan_meta())}), "--n-subjects", "2"],
         2, r"meta\.json: NaN is not a finite number"),
    Case("data with a declared shape of 10**12 frames", lambda d: ["orientation", "test", "--model", _model(d), "--data", data_file(d / "big.npz", X=npy_header((10**12, 160), "|u1"))],
         2, r"big\.npz: unreadable array X: shape \(1000000000000, 160\) of uint8 needs"),
    Case("data that is not a zip", lambda d: ["orientation", "test", "--model", _model(d), "--data", _not_zip(d)],
         2, r"notzip\.npz: not a readable \.npz"),
]  # fmt: skip


def _lying_commands(d: Path) -> Path:
    """The closed-loop bag with every Float64MultiArray command claiming 2**32-1 dimensions."""
    src = ROOT / "bags" / "anbot_closed_loop"
    f64 = "std_msgs/msg/Float64MultiArray"
    return lying_string_bag(src, d / "seq", msgtype=f64, offset=4, every=True)


def _model(d: Path, **replace: bytes) -> Path:
    return model_file(d / "model.npz", **replace)


def _nan_sv() -> object:
    sv = model_array("support_vectors_").copy()
    sv[0, 0] = float("nan")
    return sv


def _nan_meta() -> str:
    import json

    fitted = dict(model_meta()["fitted"])  # type: ignore[call-overload]
    return json.dumps(model_meta(fitted=fitted | {"gamma_": float("nan")}))


def _not_zip(d: Path) -> Path:
    p = d / "notzip.npz"
    p.write_bytes(b"PK\x03\x04" + b"\x00" * 40)
    return p


def _loose_key(d: Path) -> Path:
    p = d / "loose.key"
    p.write_bytes(b"0123456789abcdef0123")
    p.chmod(0o644)
    return p


def _link(d: Path, name: str) -> Path:
    p = d / f"link_{name}"
    p.unlink(missing_ok=True)
    p.symlink_to(d / name)
    return p


def _hardlink(d: Path, name: str) -> Path:
    p = d / f"hard_{name}"
    p.unlink(missing_ok=True)
    p.hardlink_to(d / name)
    return p


def _latin_yaml(d: Path) -> Path:
    p = d / "latin.yaml"
    p.write_bytes(b"name: caf\xe9\n")
    return p


def _ros1_bag(d: Path) -> Path:
    p = d / "old.bag"  # rosbags would read its bz2 / lz4 chunks without a bound
    p.write_bytes(b"#ROSBAG V2.0\n" + b"\x00" * 64)
    return p


def _empty_dir(d: Path) -> Path:
    p = d / "empty"
    p.mkdir(exist_ok=True)
    return p


def _stray_db3(d: Path) -> Path:
    bag = _bag(d)
    p = bag / "other.db3"
    p.write_bytes(b"SQLite format 3\x00")
    return p


def _fake_mcap(d: Path) -> Path:
    p = d / "fake"
    p.mkdir(exist_ok=True)
    (p / "fake.mcap").write_bytes(b"t,x\n0,1\n")
    return p


def _digests(d: Path) -> dict[str, str]:
    out = {}
    for p in sorted(d.rglob("*")):
        if p.is_file() and not p.is_symlink():
            out[str(p.relative_to(d))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@dataclass(frozen=True)
class Outcome:
    """What one row's subprocess did, and the scratch directory's files before and after."""

    code: int
    stdout: str
    stderr: str
    before: dict[str, str]
    after: dict[str, str]


#: what the rows' commands import, loaded once by the fork server before it forks them
PRELOAD = (
    "numpy",
    "yaml",
    "pydantic",
    "rclpy",
    "rclpy.node",
    "rosbags.rosbag2",
    "pcrc_nodes.core.model.casestudy",
    "pcrc_nodes.core.stream.evaluate",
    "pcrc_nodes.core.grip.classify",  # scikit-learn, about 1.1 s
    "pcrc_nodes.report.commands",  # matplotlib
    "pcrc_nodes.view.export",
)
#: rows also run as a ``pcrc`` process of its own (interpreter start included), which must
#: give the forked child's outcome
SCRIPT_ROWS = ("t in nanoseconds", "record -e '['")

Runner = Callable[..., subprocess.CompletedProcess[str]]


def _run(case: Case, d: Path, run: Runner) -> Outcome:
    args = [str(a) for a in case.args(d)]
    before = _digests(d)
    if case.dds:
        with claim_domain() as domain:
            res = run(args, timeout=120.0, env=subprocess_env(domain, dict(os.environ)))
    else:
        env = {**os.environ, "ROS_DOMAIN_ID": "0", "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
        res = run(args, timeout=120.0, env=env)
    return Outcome(res.returncode, res.stdout, res.stderr, before, _digests(d))


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Outcome]:
    """Every row run once, in a child forked from one process that imported pcrc once (each
    ``pcrc`` process spends about 0.5 s of CPU on its imports), four at a time."""
    with ForkServer(PRELOAD) as server, ThreadPoolExecutor(max_workers=4) as pool:
        futures = {
            c.name: pool.submit(_run, c, tmp_path_factory.mktemp("case"), server.run) for c in CASES
        }
        return {name: f.result() for name, f in futures.items()}


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_exit_code_table(case: Case, outcomes: dict[str, Outcome]) -> None:
    """The row's status, exactly one error line matching its message, no traceback, and
    every input file byte for byte as before."""
    o = outcomes[case.name]
    assert "Traceback" not in o.stderr + o.stdout, o.stderr[-3000:]
    assert o.code == case.code, f"exit {o.code}: {o.stderr[-2000:]}"
    lines = [x for x in o.stderr.splitlines() if _ERROR.match(x)]
    assert len(lines) == 1, o.stderr[-2000:]
    assert re.search(case.message, lines[0]), lines[0]
    assert {k: v for k, v in o.after.items() if k in o.before} == o.before  # inputs untouched
    print(f"{case.name}: exit {o.code}: {lines[0]}")


@pytest.mark.parametrize("name", SCRIPT_ROWS)
def test_the_script_gives_the_forked_outcome(
    name: str, outcomes: dict[str, Outcome], tmp_path: Path
) -> None:
    """A row run by the ``pcrc`` entry point in a fresh interpreter exits with the forked
    child's status and prints its error line."""
    case = next(c for c in CASES if c.name == name)
    o = _run(case, tmp_path, run_pcrc)
    forked = outcomes[name]
    assert "Traceback" not in o.stderr + o.stdout, o.stderr[-3000:]
    assert o.code == forked.code == case.code, o.stderr[-2000:]
    lines = [x for x in o.stderr.splitlines() if _ERROR.match(x)]
    assert len(lines) == 1 and re.search(case.message, lines[0]), o.stderr[-2000:]
