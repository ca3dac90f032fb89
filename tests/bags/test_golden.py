"""Every shipped bag reads, replays and evaluates bit for bit as it did before the replay
pipeline was rebuilt (digests in tests/bags/golden.json, from :mod:`tests.bags.golden`)."""

from __future__ import annotations

import json

import pytest

from pcrc_nodes.numerics import blas_pin
from tests.bags.golden import GOLDEN, GOLDEN_IO, compute, compute_io

WANT: dict[str, dict[str, str]] = json.loads(GOLDEN.read_text(encoding="utf-8"))


def test_every_shipped_bag_has_digests() -> None:
    """The digests cover all 14 shipped bags."""
    from pcrc_nodes.bags.scenarios import shipped_keys

    assert sorted(WANT) == sorted(shipped_keys())
    assert len(WANT) == 14


def test_the_blas_kernels_are_pinned() -> None:
    """The digests hold for OpenBLAS's Haswell kernels (pcrc_nodes.numerics); its AVX-512
    kernels differ in the last bit of a 3-vector's norm, so a run that did not pin them says why
    here rather than in 10 digest mismatches."""
    assert "pinned by pcrc" in blas_pin() or "set by the user" in blas_pin(), blas_pin()


@pytest.mark.parametrize("key", sorted(WANT))
def test_outputs_are_bit_identical(key: str) -> None:
    """Samples, signals, decisions, `pcrc evaluate` CSVs (every case study) and Jexo series."""
    got = compute([key])[key]
    assert {n: got.get(n) for n in WANT[key]} == WANT[key]


WANT_IO: dict[str, dict[str, str]] = json.loads(GOLDEN_IO.read_text(encoding="utf-8"))


@pytest.mark.parametrize("key", sorted(WANT_IO))
def test_other_readers_are_bit_identical(key: str) -> None:
    """The view's panel series and exported MCAP bytes, the report's command track and grip
    extract's frames (digests written by the code before the one bag opener)."""
    got = compute_io([key])[key]
    assert {n: got.get(n) for n in WANT_IO[key]} == WANT_IO[key]
