"""pcrc: robot confidence and confidence-based role change for pHRC, as a ROS 2 node suite."""

from __future__ import annotations

from pcrc_nodes.numerics import pin_blas

# before anything loads numpy: the same OpenBLAS kernels, so the same bits, on every x86-64 CPU
pin_blas()

__all__ = ["__version__"]

__version__ = "0.2.0"
