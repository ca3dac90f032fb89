"""Shared control leaves the thesis exact: on every shipped bag, an arbiter with the robot share
beside it decides bit for bit as one without, and the default share alpha is the authority bit."""

from __future__ import annotations

import pytest

from pcrc_nodes.bags.reader import read_bag
from pcrc_nodes.bags.replay import replay
from pcrc_nodes.bags.scenarios import BAGS, case_for
from pcrc_nodes.core.chain.arbiter import ArbiterCore
from pcrc_nodes.core.chain.share import ShareArbiter
from pcrc_nodes.core.model.control import Authority, ControlValue
from pcrc_nodes.core.safety.gate import AuthorityGate
from tests.bags.test_shipped_bags import SHIPPED

_NS = 1_000_000_000


def _core(case) -> ArbiterCore:  # type: ignore[no-untyped-def]
    gate = AuthorityGate({"confidence": _NS // 2}, require_switch=False)
    return ArbiterCore(ControlValue(case.role_change.params()), gate, round(0.1 * _NS))


@pytest.mark.parametrize("key", SHIPPED)
def test_default_share_changes_no_authority(key: str) -> None:
    """Every decision equal to the bare arbiter's; alpha 1 exactly when it says ROBOT."""
    case = case_for(key)
    assert case.shared_control.params().is_switch
    results = replay(read_bag(BAGS / key), case)
    bare, wrapped = _core(case), _core(case)
    share = ShareArbiter(wrapped, case.shared_control.params())
    assert bare.start(0) == (d := wrapped.start(0))
    assert share.value(d, 0).alpha == 1.0
    n = 0
    for r in results:
        now = round(r.t * _NS) + 1
        for core in (bare, wrapped):
            core.confidence(round(r.t * _NS), r.state.C, now)
        a, b = bare.tick(now), wrapped.tick(now)
        assert a == b
        if b is not None:
            v = share.value(b, now)
            assert v.alpha == (1.0 if b.authority is Authority.ROBOT else 0.0)
            assert v.scale == 1.0
            n += 1
    assert n == len(results)
