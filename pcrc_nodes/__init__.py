"""pcrc: robot confidence and confidence-based role change for pHRC, as a ROS 2 node suite."""

from __future__ import annotations

__all__ = ["__version__"]

__version__ = "0.2.0"
