"""Hand-orientation classifiers: single-frame latency and batch throughput per variant."""

from __future__ import annotations

import gc
import time
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from benchmarks.table import Level, Row, percentiles, pick

__all__ = ["run"]

NAME = "orientation"
#: the thesis's single-frame times, scenario 1 (table 3.3), ms
THESIS_S1_MS = {"svm": 0.32, "svm+pca": 0.05, "bayes": 0.78, "bayes+pca": 0.15}
GOAL_BATCH_MS = 0.05
GOAL_P99_MS = 0.5


def run(level: Level, command: str) -> list[Row]:
    """Train the four variants on one generated subject (scenario 1) and time them."""
    from pcrc_nodes.core.grip.dataset import make_subjects, record_lf, record_lr
    from pcrc_nodes.core.grip.evaluate import Variant, build
    from pcrc_nodes.core.grip.sensor import Sensor

    frames = pick(level, 20, 60, 200)
    per_position = pick(level, 20, 60, 200)
    n_single = pick(level, 60, 300, 2000)
    sensor = Sensor(0)
    subject = make_subjects(1, 0)[0]
    lf = record_lf(sensor, subject, 0, 3, frames)
    lr = record_lr(sensor, subject, 0, 17, frames)
    from pcrc_nodes.core.grip.dataset import sample_per_position

    train = sample_per_position(lf, per_position, np.random.default_rng(0))
    Xt = np.ascontiguousarray(lr.X.astype(np.float64))
    rows: list[Row] = []
    for v in Variant:
        model, params = build(v, train, train.grasp, tune=False)
        with threadpool_limits(1):  # BLAS on one thread: what a sensor-rate node should run
            batch_ms, p50, p99, acc = _measure(model, v.is_svm, Xt, lr, n_single)
        batch_dflt, _, p99_dflt, _ = _measure(model, v.is_svm, Xt, lr, n_single // 3)
        rows.append(
            Row(
                name=f"orientation {v.value}",
                values={
                    "batch_ms": batch_ms,
                    "single_p50_ms": p50,
                    "single_p99_ms": p99,
                    "thesis_ms": THESIS_S1_MS[v.value],
                    "batch_ms_blas_default": batch_dflt,
                    "single_p99_ms_blas_default": p99_dflt,
                    "exact_acc": acc,
                    "inputs": float(model.n_components_),
                    "support_vectors": float(getattr(model, "n_support_vectors_", 0)),
                },
                unit="ms/frame",
                goal=f"batch < {GOAL_BATCH_MS} ms, p99 single < {GOAL_P99_MS} ms",
                met=batch_ms < GOAL_BATCH_MS and p99 < GOAL_P99_MS,
                command=command,
                note=f"S1, one subject, {len(train.y)} training frames, {len(Xt)} test frames"
                f" ({params or 'untuned'}); goal figures with BLAS limited to 1 thread,"
                " *_blas_default with the default thread pool",
            )
        )
    return rows


def _measure(
    model: Any, is_svm: bool, Xt: np.ndarray, lr: Any, n_single: int
) -> tuple[float, float, float, float]:
    """(batch ms/frame, single p50 ms, single p99 ms, exact accuracy); GC off while timing."""
    gc.collect()
    gc.disable()
    try:
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            y = model.predict_fast(Xt) if is_svm else model.predict_sequence(Xt, lr.grasp)
            best = min(best, time.perf_counter() - t0)
        acc = float(np.mean(np.asarray(y) == lr.y))
        idx = np.arange(n_single) % len(Xt)
        times = np.empty(n_single)
        if is_svm:
            for k, i in enumerate(idx):
                one = Xt[i : i + 1]
                t0n = time.perf_counter_ns()
                model.predict_fast(one)
                times[k] = time.perf_counter_ns() - t0n
        else:
            phi = model.prior()
            for k, i in enumerate(idx):
                x = Xt[i]
                t0n = time.perf_counter_ns()
                phi = model.update(phi, x)
                times[k] = time.perf_counter_ns() - t0n
    finally:
        gc.enable()
    p50, p99 = percentiles(times / 1e6)
    return best / len(Xt) * 1e3, p50, p99, acc
