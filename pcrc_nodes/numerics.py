"""The same bits on every x86-64 machine: which OpenBLAS kernels numpy and scipy use.

OpenBLAS picks its kernels for the CPU it finds when it loads. Its kernels for AVX-512 CPUs
(``SkylakeX``, ``Cooperlake``, ``SapphireRapids``) add products with fused multiply-adds and in
another order than its ``Haswell`` kernels (AVX2), so a dot product of two 3-vectors, a 4x4
transform or a determinant can differ in its last bit from one machine to the next, and so can
every signal, decision and CSV computed from them. pcrc's replay promises the same outputs for
the same bag, so a pcrc process pins the Haswell kernels (the ones every x86-64 CPU with AVX2 and
FMA runs) before numpy loads: the shipped bags' digests (``tests/bags/golden.json``) hold on a
Haswell and on a Sapphire Rapids machine alike.

The pin is an environment variable, so the processes pcrc starts (nodes, test workers, Ray
workers) inherit it. It is left alone when ``OPENBLAS_CORETYPE`` is set already (the user's
choice wins), on a CPU without AVX2 and FMA (Haswell kernels would not run there), off x86-64,
and when numpy was imported before pcrc (too late to take effect: :func:`blas_pin` says so).
Nothing here imports numpy.
"""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

__all__ = ["CORETYPE", "ENV", "blas_pin", "pin_blas"]

#: the environment variable OpenBLAS reads when it loads
ENV = "OPENBLAS_CORETYPE"
#: the kernel family pcrc pins
CORETYPE = "Haswell"
_X86 = ("x86_64", "amd64")

#: what :func:`pin_blas` did in this process, for :func:`blas_pin`
_outcome = "not tried"


def _cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> set[str]:
    """The CPU's feature flags (empty where /proc/cpuinfo cannot be read)."""
    try:
        text = cpuinfo.read_text(encoding="ascii", errors="replace")
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.partition(":")[2].split())
    return set()


def pin_blas(
    environ: dict[str, str] | os._Environ[str] = os.environ,
    *,
    machine: str | None = None,
    flags: set[str] | None = None,
    numpy_loaded: bool | None = None,
) -> str:
    """Set ``OPENBLAS_CORETYPE=Haswell`` in ``environ`` where that gives reproducible bits and
    can still take effect; returns what was done, in words. The keyword arguments stand in for
    this machine and process in tests; only a call on this process's own environment is what
    :func:`blas_pin` reports."""
    global _outcome
    machine = (machine or platform.machine()).lower()
    loaded = ("numpy" in sys.modules) if numpy_loaded is None else numpy_loaded
    if environ.get(ENV):
        outcome = f"{ENV}={environ[ENV]} set by the user"
    elif machine not in _X86:
        outcome = f"not pinned: {machine} is not x86-64"
    elif loaded:
        outcome = "not pinned: numpy was imported before pcrc"
    elif not {"avx2", "fma"} <= (_cpu_flags() if flags is None else flags):
        outcome = "not pinned: the CPU lacks AVX2 or FMA"
    else:
        environ[ENV] = CORETYPE
        outcome = f"{ENV}={CORETYPE} pinned by pcrc"
    if environ is os.environ:
        _outcome = outcome
    return outcome


def blas_pin() -> str:
    """What pinning the BLAS kernels came to in this process (see :func:`pin_blas`)."""
    return _outcome
