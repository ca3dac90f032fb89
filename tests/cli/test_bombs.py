"""Decompression bombs (issue 22, finding 4): every reader refuses a crafted file under a 1 GiB
address-space cap with exit 2 and one line, and its peak RSS stays under 1 GiB. The files are
built here: the shipped anbot_exp2 bag with chunks that inflate to 3 GiB (claiming their old
size, or 3 GiB), or six chunks that honestly inflate to 200 MiB each; bags that use rosbag2's
own zstd compression (per message, or per file) to inflate to 3 GiB; model and data files
with a deflated member of 1.25 GiB of zeros."""

from __future__ import annotations

import re
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.helpers.crafted import (
    GIB,
    Limited,
    bomb_bag,
    data_file,
    deflated_zeros,
    model_file,
    npz_members,
    rosbag2_compressed_bomb,
    run_limited,
    write_zip,
)

ROOT = Path(__file__).resolve().parents[2]
EXP2 = ROOT / "bags" / "anbot_exp2"
C4 = ROOT / "config" / "anbot_role_change.yaml"
_ERROR = re.compile(r"^pcrc: error: ")
# sixteen commands, two at a time, on a busy machine (about 20 s of CPU: not in make check)
pytestmark = [pytest.mark.timeout(1200), pytest.mark.slow]
_BOMB = 5 * GIB // 4  # more than the whole address space the command may use


def _bags(d: Path) -> dict[str, Path]:
    return {
        "bomb": bomb_bag(EXP2, d / "bomb", 3 * GIB),
        "liar": bomb_bag(EXP2, d / "liar", 3 * GIB, claim=3 * GIB),
        "filler": bomb_bag(EXP2, d / "filler", 200 * 2**20, claim=200 * 2**20, which=tuple(range(6))),
        # rosbag2's own compression (not MCAP chunks): rosbags inflates a message in memory,
        # and a file-compressed bag file to a temporary file on disk, trusting the frame
        "r2_message": rosbag2_compressed_bomb(d / "r2_message", "message", 3 * GIB),
        "r2_file": rosbag2_compressed_bomb(d / "r2_file", "file", 3 * GIB),
    }  # fmt: skip


def _with_bomb(path: Path, base: dict[str, bytes], name: str) -> Path:
    members = {k: v for k, v in base.items() if k != name}
    return write_zip(path, members, raw={name: (_BOMB, deflated_zeros(_BOMB))})


def _files(d: Path) -> dict[str, Path]:
    model = npz_members(model_file(d / "model.npz"))
    data = npz_members(data_file(d / "data.npz"))
    return {
        "model": d / "model.npz",
        "model_extra": _with_bomb(d / "model_extra.npz", model, "extra.npy"),
        "model_member": _with_bomb(d / "model_member.npz", model, "support_vectors_.npy"),
        "data_member": _with_bomb(d / "data_member.npz", data, "X.npy"),
    }


@dataclass(frozen=True)
class Bomb:
    """One row: the command on a crafted file and the reason its one error line gives."""

    name: str
    args: Callable[[dict[str, Path], Path], list[str]]
    message: str


def _evaluate(bag: str) -> Callable[[dict[str, Path], Path], list[str]]:
    return lambda f, d: ["evaluate", str(C4), str(f[bag]), "-o", str(d / f"{bag}.csv")]


def _report(bag: str) -> Callable[[dict[str, Path], Path], list[str]]:
    return lambda f, d: ["report", str(f[bag]), "-o", str(d / f"rep_{bag}")]


def _view(bag: str) -> Callable[[dict[str, Path], Path], list[str]]:
    return lambda f, d: ["view", "--bag", str(f[bag]), "-o", str(d / f"{bag}.view.mcap")]


def _test(model: str, data: str | None = None) -> Callable[[dict[str, Path], Path], list[str]]:
    extra = ["--data", data] if data else ["--n-subjects", "2"]
    return lambda f, d: [
        "orientation", "test", "--model", str(f[model]),
        *([extra[0], str(f[extra[1]])] if data else extra),
        "--confusion", str(d / f"{model}.png"),
    ]  # fmt: skip


_MORE = r"decompresses to more than the \d+ bytes it claims"
_CAP = r"claims 3221225472 bytes decompressed, more than the limit of 268435456"
_RATIO = r"more than 200 times the file's \d+ bytes \(MAX_INFLATION\)"
MAZE = ROOT / "config" / "teleop_maze.yaml"
_MESSAGE = r"a compressed message decompresses to more than 268435456 bytes \(MAX_CHUNK_BYTES\)"
_FILE = r"a file-compressed bag file decompresses to more than 200 times its \d+ bytes"


def _evaluate_maze(bag: str) -> Callable[[dict[str, Path], Path], list[str]]:
    return lambda f, d: ["evaluate", str(MAZE), str(f[bag]), "-o", str(d / f"{bag}.csv")]


BOMBS = [
    Bomb("evaluate: chunk inflates to 3 GiB", _evaluate("bomb"), _MORE),
    Bomb("evaluate: chunk claims 3 GiB", _evaluate("liar"), _CAP),
    Bomb("evaluate: six chunks of 200 MiB", _evaluate("filler"), _RATIO),
    Bomb("report: chunk inflates to 3 GiB", _report("bomb"), _MORE),
    Bomb("report: chunk claims 3 GiB", _report("liar"), _CAP),
    Bomb("report: six chunks of 200 MiB", _report("filler"), _RATIO),
    Bomb("view --bag: chunk inflates to 3 GiB", _view("bomb"), _MORE),
    Bomb("view --bag: chunk claims 3 GiB", _view("liar"), _CAP),
    Bomb("view --bag: six chunks of 200 MiB", _view("filler"), _RATIO),
    Bomb("evaluate: rosbag2 message compression, 3 GiB", _evaluate_maze("r2_message"), _MESSAGE),
    Bomb("evaluate: rosbag2 file compression, 3 GiB", _evaluate_maze("r2_file"), _FILE),
    Bomb("report: rosbag2 message compression, 3 GiB", _report("r2_message"), _MESSAGE),
    Bomb("report: rosbag2 file compression, 3 GiB", _report("r2_file"), _FILE),
    Bomb("orientation test: model with a 1.25 GiB extra member", _test("model_extra"),
         r"model_extra\.npz: refused, members pcrc does not write: extra"),
    Bomb("orientation test: model array of 1.25 GiB", _test("model_member"),
         r"support_vectors_: 1342177280 bytes decompressed, more than the limit of 134217728"),
    Bomb("orientation test --data: X of 1.25 GiB", _test("model", "data_member"),
         r"X: 1342177280 bytes decompressed, more than the limit"),
]  # fmt: skip


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Limited]:
    """Every row run once under the cap, two at a time (the machine has two cores)."""
    d = tmp_path_factory.mktemp("bombs")
    files = _bags(d) | _files(d)
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {
            b.name: pool.submit(run_limited, b.args(files, d), address_space=GIB) for b in BOMBS
        }
        return {name: f.result() for name, f in futures.items()}


@pytest.mark.parametrize("bomb", BOMBS, ids=[b.name for b in BOMBS])
def test_bomb_is_refused_under_a_memory_cap(bomb: Bomb, outcomes: dict[str, Limited]) -> None:
    """Exit 2, one error line with the reason, no traceback, peak RSS under 1 GiB."""
    o = outcomes[bomb.name]
    print(f"{bomb.name}: exit {o.code}, peak RSS {o.max_rss / 2**20:.0f} MiB, {o.seconds:.1f} s")
    assert "Traceback" not in o.stderr, o.stderr[-3000:]
    assert o.code == 2, f"exit {o.code}: {o.stderr[-2000:]}"
    lines = [x for x in o.stderr.splitlines() if _ERROR.match(x)]
    assert len(lines) == 1, o.stderr[-2000:]
    assert re.search(bomb.message, lines[0]), lines[0]
    assert "/bombs" in lines[0]  # the line names the file
    assert o.max_rss < GIB
