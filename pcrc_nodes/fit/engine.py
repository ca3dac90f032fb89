"""Where the session evaluations of a trial run: local worker processes (the default) or Ray
tasks. A trial sends the candidate case study (as plain data) and gets one
:class:`~pcrc_nodes.core.fit.trial.Outcome` per session back, in session order, so the result
does not depend on the engine or the number of workers."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol

from pcrc_nodes.core.fit.chain import Model, Signals
from pcrc_nodes.core.fit.labels import Timeline
from pcrc_nodes.core.fit.trial import Outcome, evaluate_one
from pcrc_nodes.core.model.casestudy import CaseStudy, parse_case_study
from pcrc_nodes.errors import InputError

__all__ = ["Engine", "InlineEngine", "LocalEngine", "RayEngine", "make_engine"]

#: s to wait for a Ray cluster to accept a connection or a local one to start
RAY_START_TIMEOUT = 60.0

Work = tuple[Signals, Timeline | None]


class Engine(Protocol):
    """Evaluates a candidate over every session of the study."""

    def run(self, case: CaseStudy, indices: Sequence[int]) -> list[Outcome]: ...

    def close(self) -> None: ...


def _chunks(indices: Sequence[int], n: int) -> list[list[int]]:
    """``indices`` in ``n`` contiguous chunks of nearly equal size (no empty one)."""
    n = max(1, min(n, len(indices)))
    size, extra = divmod(len(indices), n)
    out, i = [], 0
    for c in range(n):
        j = i + size + (1 if c < extra else 0)
        out.append(list(indices[i:j]))
        i = j
    return out


def _run_chunk(
    work: Sequence[Work], case_data: dict[str, Any], chunk: Sequence[int], event_weight: float
) -> list[Outcome]:
    model = Model.of(parse_case_study(case_data, "<candidate>"))
    return [evaluate_one(model, work[i][0], work[i][1], event_weight) for i in chunk]


class InlineEngine:
    """Every evaluation in this process (one worker)."""

    def __init__(self, work: Sequence[Work], event_weight: float) -> None:
        self.work = list(work)
        self.event_weight = event_weight

    def run(self, case: CaseStudy, indices: Sequence[int]) -> list[Outcome]:
        model = Model.of(case)
        return [evaluate_one(model, *self.work[i], self.event_weight) for i in indices]

    def close(self) -> None:
        pass


_WORK: list[Work] = []


def _init_worker(work: list[Work]) -> None:
    global _WORK
    _WORK = work


def _worker_chunk(
    case_data: dict[str, Any], chunk: list[int], event_weight: float
) -> list[Outcome]:
    return _run_chunk(_WORK, case_data, chunk, event_weight)


class LocalEngine:
    """Worker processes on this machine, each holding every session's signals (sent once)."""

    def __init__(self, work: Sequence[Work], event_weight: float, workers: int) -> None:
        self.workers = max(1, workers)
        self.event_weight = event_weight
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers, initializer=_init_worker, initargs=(list(work),)
        )

    def run(self, case: CaseStudy, indices: Sequence[int]) -> list[Outcome]:
        data = case.model_dump(mode="json", exclude_none=True)
        futures = [
            self._pool.submit(_worker_chunk, data, c, self.event_weight)
            for c in _chunks(indices, self.workers)
        ]
        return [o for f in futures for o in f.result()]

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def _check_reachable(address: str, timeout: float) -> None:
    """InputError in one line unless ``host:port`` accepts a TCP connection in ``timeout``."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise InputError(f"--address {address!r}: expected HOST:PORT of a Ray cluster's head")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as e:
        raise InputError(
            f"--address {address}: Ray cluster not reachable ({e.strerror or e})"
        ) from None


class _StartTimeoutError(Exception):
    """Ray's start-up ran over its deadline."""


@contextlib.contextmanager
def _deadline(seconds: float) -> Iterator[None]:
    """Raise _StartTimeoutError in the main thread after ``seconds`` (SIGALRM). ray.init must run in
    the main thread (from another one its GCS connection failed and Ray ended the process), and
    it has no overall deadline of its own; elsewhere than the main thread there is no bound."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def fire(_signum: int, _frame: object) -> None:
        raise _StartTimeoutError

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


class RayEngine:
    """Ray tasks: on the cluster at ``address``, or on a local Ray started with ``workers``
    CPUs. Each session's signals go to the object store once."""

    def __init__(
        self,
        work: Sequence[Work],
        event_weight: float,
        workers: int,
        address: str | None = None,
        timeout: float = RAY_START_TIMEOUT,
    ) -> None:
        try:
            import ray
        except ImportError:
            raise InputError(
                "--engine ray: Ray is not installed (pip install 'pcrc[ray]')"
            ) from None
        self._ray = ray
        if address is not None:
            _check_reachable(address, min(timeout, 5.0))
        t0 = time.monotonic()
        kwargs: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": False,
            "configure_logging": False,
        }
        if address is None:
            kwargs.update(num_cpus=workers, address="local")
            os.environ.setdefault("RAY_DEDUP_LOGS", "0")
        else:
            kwargs["address"] = address
        try:
            with _deadline(timeout):
                ray.init(**kwargs)
        except _StartTimeoutError:
            with contextlib.suppress(Exception):
                ray.shutdown()
            raise InputError(f"--engine ray: Ray did not start within {timeout:g} s") from None
        except Exception as e:  # Ray raises many kinds: each becomes one line
            why = str(e).strip().splitlines() or [type(e).__name__]
            raise InputError(f"--engine ray: cannot start or join Ray: {why[0]}") from None
        self.start_s = time.monotonic() - t0
        self.workers = max(1, int(ray.cluster_resources().get("CPU", workers)))
        self.event_weight = event_weight
        self._refs = [ray.put(w) for w in work]
        self._task = ray.remote(num_cpus=1)(_ray_chunk)

    def run(self, case: CaseStudy, indices: Sequence[int]) -> list[Outcome]:
        data = case.model_dump(mode="json", exclude_none=True)
        futures = [
            self._task.remote(data, c, self.event_weight, *[self._refs[i] for i in c])
            for c in _chunks(indices, self.workers * 2)
        ]
        return [o for part in self._ray.get(futures) for o in part]

    def close(self) -> None:
        self._ray.shutdown()


def _ray_chunk(
    case_data: dict[str, Any], chunk: list[int], event_weight: float, *work: Work
) -> list[Outcome]:
    model = Model.of(parse_case_study(case_data, "<candidate>"))
    return [evaluate_one(model, w[0], w[1], event_weight) for w in work]


def make_engine(
    name: str,
    work: Sequence[Work],
    event_weight: float,
    workers: int | None = None,
    address: str | None = None,
) -> Engine:
    """The engine ``name`` ('local' or 'ray') over ``work``; ``workers`` defaults to all cores."""
    n = workers or os.cpu_count() or 1
    if name == "ray":
        return RayEngine(work, event_weight, n if workers else 2, address)
    if address is not None:
        raise InputError("--address needs --engine ray")
    if n == 1:
        return InlineEngine(work, event_weight)
    return LocalEngine(work, event_weight, n)
