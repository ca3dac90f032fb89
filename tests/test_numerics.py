"""The BLAS kernel pin (pcrc_nodes.numerics): set where it gives the same bits and can still
take effect, left alone otherwise, and said which."""

from __future__ import annotations

import os
import subprocess
import sys

from pcrc_nodes.numerics import CORETYPE, ENV, pin_blas

AVX2 = {"sse2", "avx", "avx2", "fma"}


def test_pins_haswell_on_an_avx2_x86_64_before_numpy_loads() -> None:
    env: dict[str, str] = {}
    said = pin_blas(env, machine="x86_64", flags=AVX2 | {"avx512f"}, numpy_loaded=False)
    assert env == {ENV: CORETYPE}
    assert said == f"{ENV}={CORETYPE} pinned by pcrc"


def test_the_users_choice_wins() -> None:
    env = {ENV: "SkylakeX"}
    said = pin_blas(env, machine="x86_64", flags=AVX2, numpy_loaded=False)
    assert env == {ENV: "SkylakeX"}
    assert "set by the user" in said


def test_left_alone_where_it_cannot_work() -> None:
    for kw, why in (
        ({"machine": "aarch64", "flags": set(), "numpy_loaded": False}, "not x86-64"),
        ({"machine": "x86_64", "flags": {"sse2", "avx"}, "numpy_loaded": False}, "AVX2 or FMA"),
        ({"machine": "x86_64", "flags": AVX2, "numpy_loaded": True}, "imported before pcrc"),
    ):
        env: dict[str, str] = {}
        said = pin_blas(env, **kw)  # type: ignore[arg-type]
        assert env == {}
        assert why in said


def test_a_pcrc_process_and_its_children_run_the_pinned_kernels() -> None:
    """Importing pcrc_nodes first pins the kernels numpy then loads, and a child process
    inherits the pin."""
    code = (
        "import os, pcrc_nodes, numpy\n"
        "from pcrc_nodes.numerics import blas_pin\n"
        "from threadpoolctl import threadpool_info\n"
        "arch = {i.get('architecture') for i in threadpool_info() if i['internal_api'] == 'openblas'}\n"
        "print(blas_pin(), os.environ.get('OPENBLAS_CORETYPE'), sorted(arch))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != ENV}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr
    if "pinned by pcrc" in out.stdout:
        assert out.stdout.split()[-2:] == [CORETYPE, f"['{CORETYPE}']"]
    else:  # not an AVX2 x86-64 machine: nothing set
        assert "not pinned" in out.stdout
