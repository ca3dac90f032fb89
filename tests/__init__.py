"""pcrc's tests. Importing pcrc_nodes first pins the BLAS kernels (pcrc_nodes.numerics) before
anything loads numpy, for pytest and for ``python -m tests.…`` alike: the golden digests were
written with those kernels."""

import pcrc_nodes  # noqa: F401
