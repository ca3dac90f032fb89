"""Claim a ROS_DOMAIN_ID no other cooperating process holds (tests, benchmarks, demos).

Each domain id in 1..100 has a lock file; a claim is an exclusive non-blocking ``flock`` on it,
released when the block ends or the process dies, so parallel runs never share a DDS domain.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["DDS_VARS", "DOMAIN_IDS", "LOCK_DIR", "claim_domain", "claimed_environment"]

#: domain ids handed out (0 stays free for people's own graphs)
DOMAIN_IDS = range(1, 101)
#: where the lock files live (shared by every user of `claim_domain` on the machine)
LOCK_DIR = Path(tempfile.gettempdir()) / "pcrc-ros-domains"


@contextmanager
def claim_domain() -> Iterator[int]:
    """Yield a domain id held by no other claimant, for the block's length."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").lstrip("gw") or "0"
    first = (os.getpid() * 7 + int(worker) * 13) % len(DOMAIN_IDS)
    for k in range(len(DOMAIN_IDS)):
        domain = DOMAIN_IDS[(first + k) % len(DOMAIN_IDS)]
        fd = os.open(LOCK_DIR / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        try:
            yield domain
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
        return
    raise RuntimeError(f"every ROS domain in {DOMAIN_IDS} is claimed (see {LOCK_DIR})")


#: environment variables that decide which DDS participants meet
DDS_VARS = (
    "ROS_DOMAIN_ID",
    "ROS_AUTOMATIC_DISCOVERY_RANGE",
    "ROS_LOCALHOST_ONLY",
    "ROS_STATIC_PEERS",
    "FASTDDS_BUILTIN_TRANSPORTS",
)


@contextmanager
def claimed_environment(**extra: str) -> Iterator[int]:
    """Claim a domain and put it, with localhost discovery (unless ``extra`` says otherwise),
    in ``os.environ`` for the block; rclpy contexts created inside and child processes started
    with the inherited environment all join it. The environment is restored after."""
    saved = {k: os.environ.get(k) for k in (*DDS_VARS, *extra)}
    with claim_domain() as domain:
        for k in DDS_VARS:
            os.environ.pop(k, None)
        os.environ["ROS_DOMAIN_ID"] = str(domain)
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        os.environ.update(extra)
        try:
            yield domain
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
