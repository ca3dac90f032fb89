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


@pytest.fixture(autouse=True)
def _dds_tests_are_marked(request: pytest.FixtureRequest) -> Iterator[None]:
    """A test that starts an rclpy context must be marked ``dds``: `make test` runs the
    unmarked tests on every core at once and the live ones apart (two at a time, those marked
    ``solo`` one at a time), and `make check` leaves the live ones out."""
    if request.node.get_closest_marker("dds") is not None:
        yield
        return
    from rclpy.context import Context

    started: list[bool] = []
    original = Context.init

    def init(self: Context, *args: object, **kwargs: object) -> None:
        started.append(True)
        original(self, *args, **kwargs)  # type: ignore[arg-type]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Context, "init", init)
        yield
    if started:
        pytest.fail("this test starts an rclpy context (DDS): mark it with pytest.mark.dds")
