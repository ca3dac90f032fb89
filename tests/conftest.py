"""Suite-wide fixtures."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.nodes import graph


@pytest.fixture(autouse=True)
def _release_dds_domains() -> Iterator[None]:
    """DDS domains claimed with ``isolated_env`` during a test are released after it."""
    yield
    while graph._HELD:
        graph._HELD.pop().close()
