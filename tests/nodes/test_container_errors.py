"""A configuration error of one member of a composed group names that member (its own
process would have been named by the supervisor; in a group the one line must say whose)."""

from __future__ import annotations

import pytest

from pcrc_nodes.errors import ConfigError
from pcrc_nodes.nodes import container, registry


class _Broken:
    """A node class whose construction fails the way a bad config file does."""

    def __init__(self, **_kw: object) -> None:
        raise ConfigError("case study nope.yaml: no such file")


class _Named:
    """A node class whose error names the node already (as a bad parameter's does)."""

    def __init__(self, **_kw: object) -> None:
        raise ConfigError("parameter /anbot/tracker_F.stale_after = 1000.0: expected a float")


@pytest.mark.parametrize(
    ("cls", "line"),
    [
        ("_Broken", "tracker_F: case study nope.yaml: no such file"),
        ("_Named", "parameter /anbot/tracker_F.stale_after = 1000.0: expected a float"),
    ],
)
def test_a_members_config_error_names_it(
    monkeypatch: pytest.MonkeyPatch, cls: str, line: str
) -> None:
    """The member's name leads the error line unless the error names it already."""
    monkeypatch.setitem(registry.COMPOSABLE, "pcrc-fake", f"{__name__}:{cls}")
    member = container.Member("tracker_F", "pcrc-fake", ())
    with pytest.raises(ConfigError) as info:
        member.factory()()
    assert str(info.value) == line
