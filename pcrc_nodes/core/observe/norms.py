"""Euclidean norms of many small vectors at once, bit for bit as ``np.linalg.norm`` gives each.

``np.linalg.norm(v)`` of a float vector is ``sqrt(v.dot(v))``, the dot BLAS's (``cblas_ddot``),
whose last bit plain float arithmetic cannot promise (some OpenBLAS kernels fuse its products
into multiply-adds). :func:`row_norms` takes that same dot for every row with one ``matmul`` of
(n, 1, k) by (n, k, 1) stacks, which numpy hands, row by row, to the same BLAS dot; a test pins
the identity on vectors of every scale.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["row_norms"]


def row_norms(rows: ArrayLike) -> NDArray[np.float64]:
    """``[np.linalg.norm(r) for r in rows]`` of a float (n, k) array, as one array."""
    a = np.ascontiguousarray(rows, dtype=np.float64)
    if a.ndim != 2:
        raise ValueError(f"row_norms takes an (n, k) array, got shape {a.shape}")
    if not a.shape[1]:
        return np.zeros(len(a))
    out: NDArray[np.float64] = np.sqrt(np.matmul(a[:, None, :], a[:, :, None])[:, 0, 0])
    return out
