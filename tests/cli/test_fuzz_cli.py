"""A fuzz pass over the CLI (issue 14): Hypothesis-generated CSV files, case-study YAML and
argument combinations run through `pcrc` in process. Whatever the input, the command either
succeeds or exits with one clear error line (status 1 or 2): never a traceback, never the
internal-error status 70. Bounded: a fixed number of examples, each a few milliseconds."""

from __future__ import annotations

import contextlib
import io
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from pcrc_nodes.cli.main import EXIT_INTERNAL, main

ROOT = Path(__file__).resolve().parents[2]
C4 = ROOT / "config" / "anbot_role_change.yaml"
C4_DATA = yaml.safe_load(C4.read_text(encoding="utf-8"))

_FUZZ = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,  # the same examples on every run: a CI failure reproduces
)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A directory for the generated files, with a small valid CSV and a bag copy."""
    d = tmp_path_factory.mktemp("fuzz")
    rows = "".join(f"{i / 10:.1f},{0.001 * i:.4f},1,1\n" for i in range(30))
    (d / "good.csv").write_text("t,path_error,bm,bb\n" + rows, encoding="utf-8")
    shutil.copytree(ROOT / "bags" / "maze_expert", d / "bag")
    yield d


def _pcrc(args: list[str]) -> tuple[int, str]:
    """Run `pcrc ARGS` in process: (exit status, stderr). Any exception other than SystemExit
    escaping main() is a failure (it would be a traceback)."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            main(args)
            code = 0
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    return code, err.getvalue()


def _check(code: int, err: str) -> None:
    event(f"exit {code}")
    assert "Traceback" not in err, err
    assert code != EXIT_INTERNAL, err
    assert code in (0, 1, 2), (code, err)
    if code != 0:
        lines = [x for x in err.splitlines() if x.startswith(("Error: ", "pcrc: error: "))]
        assert len(lines) == 1, err
        assert len(lines[0]) < 2000, lines[0][:300]  # never a re-serialised huge value


_cells = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).map(str),
    st.sampled_from(["", " ", "nan", "-inf", "1e999", "0x10", "1_0", "t", '"', '""', "1,2"]),
    st.text(max_size=12),
)
_headers = st.lists(
    st.sampled_from(["t", "path_error", "bm", "bb", "x", "", "T", " t", "bm "]),
    min_size=0,
    max_size=6,
).map(",".join)


def _numeric_rows(steps: list[tuple[float, float, int, int]]) -> list[str]:
    t, out = 0.0, []
    for dt, e, bm, bb in steps:
        t += dt
        out.append(f"{t!r},{e!r},{bm},{bb}")
    return out


_numeric = st.lists(
    st.tuples(
        st.one_of(st.floats(0.0, 2.0), st.floats(-1.0, 1e12)),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-1, 2),
        st.integers(0, 1),
    ),
    min_size=1,
    max_size=30,
).map(_numeric_rows)


@_FUZZ
@given(
    header=st.sampled_from(["t,path_error,bm,bb", "path_error,t,bb,bm,extra"]) | _headers,
    rows=st.one_of(
        _numeric,
        _numeric,
        st.lists(st.lists(_cells, min_size=0, max_size=6).map(",".join), max_size=12),
    ),
    raw=st.binary(max_size=64),
    use_raw=st.sampled_from([False, False, False, True]),
)
def test_generated_csv_never_gives_a_traceback(
    scratch: Path, header: str, rows: list[str], raw: bytes, use_raw: bool
) -> None:
    """CSV text and bytes of any shape: a result or one error line."""
    src = scratch / "fuzz.csv"
    if use_raw:
        src.write_bytes(header.encode() + b"\n" + raw)
    else:
        src.write_text("\n".join([header, *rows]) + "\n", encoding="utf-8")
    _check(*_pcrc(["evaluate", str(C4), str(src), "-o", str(scratch / "out.csv")]))


_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
)
_values = st.recursive(
    _scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)


def _paths(data: object, prefix: tuple[object, ...] = ()) -> list[tuple[object, ...]]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, (*prefix, i))
    return out


_C4_PATHS = _paths(C4_DATA)[1:]


def _replaced(path: tuple[object, ...], value: object) -> object:
    import copy

    data = copy.deepcopy(C4_DATA)
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    return data


@_FUZZ
@given(
    mode=st.sampled_from(["mutate", "mutate", "document", "text"]),
    path=st.sampled_from(_C4_PATHS),
    value=_values,
    text=st.text(max_size=80),
)
def test_generated_case_study_yaml_never_gives_a_traceback(
    scratch: Path, mode: str, path: tuple[object, ...], value: object, text: str
) -> None:
    """The shipped C4 config with any one value replaced by anything, whole generated YAML
    documents, and arbitrary text: a result or one error line naming the file."""
    cfg = scratch / "fuzz.yaml"
    if mode == "mutate":
        cfg.write_text(yaml.safe_dump(_replaced(path, value)), encoding="utf-8")
    elif mode == "document":
        cfg.write_text(yaml.safe_dump(value), encoding="utf-8")
    else:
        cfg.write_text(text, encoding="utf-8")
    code, err = _pcrc(
        ["evaluate", str(cfg), str(scratch / "good.csv"), "-o", str(scratch / "o.csv")]
    )
    _check(code, err)
    if code != 0:
        assert str(cfg) in err or "Error: " in err


_tokens = st.sampled_from(
    [
        "evaluate",
        "bag",
        "info",
        "reindex",
        "report",
        "scenarios",
        "list",
        "orientation",
        "-o",
        "--output",
        "--max-ticks",
        "--config",
        "--help",
        "0",
        "-1",
        "1e9",
        "nan",
        "x",
        "",
        "{c4}",
        "{csv}",
        "{bag}",
        "{mcap}",
        "{dir}",
        "{missing}",
        "{out}",
    ]
)


@_FUZZ
@given(argv=st.lists(_tokens, min_size=1, max_size=7))
def test_argument_combinations_never_give_a_traceback(scratch: Path, argv: list[str]) -> None:
    """Any sequence of the commands' words, options and paths (valid, missing, directories,
    inputs as outputs): success, usage error or one error line; the inputs survive."""
    subs = {
        "{c4}": str(C4),
        "{csv}": str(scratch / "good.csv"),
        "{bag}": str(scratch / "bag"),
        "{mcap}": str(scratch / "bag" / "maze_expert.mcap"),
        "{dir}": str(scratch),
        "{missing}": str(scratch / "missing" / "x.csv"),
        "{out}": str(scratch / "out" / "o.csv"),
    }
    args = [subs.get(a, a) for a in argv]
    reads_files = args[0] == "bag" and len(args) > 1 and args[1] in ("info", "reindex")
    if args[0] in ("bag", "scenarios", "orientation") and "--help" not in args and not reads_files:
        return  # no DDS in process, no long jobs: only the bag verbs that read files
    before = (scratch / "good.csv").read_bytes(), (scratch / "bag" / "metadata.yaml").read_bytes()
    _check(*_pcrc(args))
    after = (scratch / "good.csv").read_bytes(), (scratch / "bag" / "metadata.yaml").read_bytes()
    if args[:2] != ["bag", "reindex"]:
        assert after == before
