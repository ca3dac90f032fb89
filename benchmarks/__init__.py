"""pcrc benchmarks: classifier speed, per-hop and end-to-end latency against bare rclpy, replay
throughput, live load, scale and two hosts. Run with ``python -m benchmarks`` or ``pcrc bench``;
each module measures one thing and returns rows of :class:`benchmarks.table.Row`."""

from __future__ import annotations

__all__ = ["BENCHMARKS", "main"]

from benchmarks.runner import BENCHMARKS, main
