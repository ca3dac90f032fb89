"""Suite-wide fixtures."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.nodes import graph


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Which tests share an xdist worker (``--dist loadgroup``, as `make test` runs both
    halves): a live test (``dds``) runs in its file's worker, so a file's live cell starts
    once, unless it names its own group (the benchmark smoke's DDS stages, one group each);
    a unit test that shares a module-scoped fixture runs in its module's worker: spread over
    two workers, each built the fixture once, so the exit-code table ran its 55 commands twice
    (41 s and 33 s)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        module = item.nodeid.split("::", 1)[0]
        if item.get_closest_marker("dds") is not None:
            item.add_marker(pytest.mark.xdist_group(module))
            continue
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        defs = (d for ds in info.name2fixturedefs.values() for d in ds)
        if any(d.scope == "module" for d in defs):
            item.add_marker(pytest.mark.xdist_group(module))
    items[:] = _long_first(items)


def _group(item: pytest.Item) -> str:
    """The work unit xdist's loadgroup gives ``item``: its groups' names, else its node id."""
    names = sorted(
        str(m.args[0] if m.args else m.kwargs.get("name", "default"))
        for m in item.iter_markers("xdist_group")
    )
    return "_".join(names) or item.nodeid


def _seconds(item: pytest.Item) -> float:
    """What ``item`` is expected to take, for ordering only: its ``slow`` marker's
    ``seconds`` if it gives one, 5 s for another slow test, 0.5 s for the rest."""
    slow = list(item.iter_markers("slow"))
    given = [float(m.kwargs["seconds"]) for m in slow if "seconds" in m.kwargs]
    return max(given) if given else 5.0 if slow else 0.5


def _long_first(items: list[pytest.Item]) -> list[pytest.Item]:
    """Work units by their expected time, longest first, each unit's tests in their order
    (`make test` passes ``--no-loadscope-reorder``, so xdist keeps it), so that no worker is
    left with a long one at the end. xdist's own order (by test count) put the benchmark
    smoke's one-test stages of 60-80 s last in the live phase."""
    units: dict[str, list[pytest.Item]] = {}
    for item in items:
        units.setdefault(_group(item), []).append(item)
    ordered = sorted(units.values(), key=lambda unit: -sum(map(_seconds, unit)))
    return [item for unit in ordered for item in unit]


@pytest.fixture(autouse=True)
def _release_dds_domains() -> Iterator[None]:
    """DDS domains claimed with ``isolated_env`` during a test are released after it."""
    yield
    while graph._HELD:
        graph._HELD.pop().close()


@pytest.fixture(autouse=True)
def _dds_tests_are_marked(request: pytest.FixtureRequest) -> Iterator[None]:
    """A test that starts an rclpy context must be marked ``dds``: `make test` runs the
    unmarked tests on every core at once and the live ones apart (three at a time, those marked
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
