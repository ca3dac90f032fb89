"""Many norms at once (one matmul) are np.linalg.norm's, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.observe.norms import row_norms


@pytest.mark.parametrize("k", [2, 3, 4, 6])
def test_row_norms_are_numpys_norms_bit_for_bit(k: int) -> None:
    """Each row's norm equals np.linalg.norm of the row (the same BLAS dot), on vectors of
    every scale, zero, subnormal and infinite ones included."""
    rng = np.random.default_rng(k)
    v = rng.standard_normal((20000, k)) * rng.choice([1e-300, 1e-8, 1.0, 1e8, 1e150], (20000, 1))
    v[0], v[1], v[2] = 0.0, 1e-310, 3.0
    v[3, 0] = np.inf
    want = [repr(float(np.linalg.norm(row))) for row in v]
    assert [repr(x) for x in row_norms(v).tolist()] == want


def test_row_norms_shapes() -> None:
    """An empty batch, zero-length rows, and a 1-D input refused."""
    assert row_norms(np.zeros((0, 3))).shape == (0,)
    assert row_norms(np.zeros((2, 0))).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError):
        row_norms(np.zeros(3))
