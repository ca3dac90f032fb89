"""The robot share alpha and the speed scale g (pcrc_nodes/core/model/share.py): the map, its
limit (the thesis's switch), the rate limit and the gate's override, tick by tick and as
Hypothesis properties."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.model.control import Authority, ControlParams, ControlState, ControlValue
from pcrc_nodes.core.model.share import RobotShare, ShareParams, alpha_of, speed_scale


def _state(t: float, omega: float, c_bar: float = 1.0, held: Authority | None = None):
    return ControlState(t, c_bar, c_bar, 0.0, 0.0, 0.0, 0.0, omega, omega, held)


def test_defaults_are_the_switch() -> None:
    """Band 0, no rate limit, g_min 1: alpha is the model's bit, g is 1."""
    p = ShareParams()
    assert p.is_switch
    assert alpha_of(_state(0.0, 0.0), p) == 0.0  # Omega = 0: the human (5.1)
    assert alpha_of(_state(0.0, -1e-12), p) == 1.0
    assert alpha_of(_state(0.0, 5.0, held=Authority.ROBOT), p) == 1.0  # the dwell holds
    assert speed_scale(0.0, p) == 1.0


def test_ramp_and_its_limit() -> None:
    """alpha = clip(-Omega / band, 0, 1); as band -> 0 it is the step [Omega < 0]."""
    p = ShareParams(band=50.0)
    assert [alpha_of(_state(0.0, w), p) for w in (10.0, 0.0, -25.0, -50.0, -80.0)] == [
        0.0,
        0.0,
        0.5,
        1.0,
        1.0,
    ]
    for omega in (-3.0, -0.01, 0.0, 0.01, 3.0):
        narrow = alpha_of(_state(0.0, omega), ShareParams(band=1e-9))
        assert narrow == alpha_of(_state(0.0, omega), ShareParams())


def test_speed_scale() -> None:
    """g = g_min at c_low and below, 1 at c_high and above, linear between."""
    p = ShareParams(c_low=0.3, c_high=0.7, g_min=0.2)
    assert speed_scale(0.1, p) == pytest.approx(0.2)
    assert speed_scale(0.5, p) == pytest.approx(0.6)
    assert speed_scale(0.9, p) == 1.0


def test_rate_limit_tick_by_tick() -> None:
    """max_rate 1/s at 10 Hz: 0.1 per tick; the gate's restriction jumps to 1 at once."""
    share = RobotShare(ShareParams(band=10.0, max_rate=1.0))
    assert share.update(None, False).alpha == 1.0  # start-up
    got = [share.update(_state(0.1 * k, 20.0), True).alpha for k in range(4)]
    assert got == pytest.approx([1.0, 0.9, 0.8, 0.7])
    assert share.update(_state(0.4, 20.0), False).alpha == 1.0  # stale: at once
    assert share.update(_state(0.5, 20.0), True).alpha == pytest.approx(0.9)
    assert share.update(_state(0.5, 20.0), True).alpha == pytest.approx(0.9)  # re-publish


def test_bad_parameters_are_refused() -> None:
    """Each parameter outside its range is one clear ValueError."""
    for kw in ({"band": -1.0}, {"max_rate": 0.0}, {"g_min": 0.0}, {"c_low": 0.8, "c_high": 0.7}):
        with pytest.raises(ValueError):
            ShareParams(**kw)  # type: ignore[arg-type]


@settings(max_examples=200, deadline=None)
@given(
    band=st.floats(0.0, 300.0),
    rate=st.one_of(st.just(math.inf), st.floats(0.05, 20.0)),
    steps=st.lists(
        st.tuples(st.floats(0.001, 0.5), st.floats(-300.0, 300.0), st.booleans()),
        min_size=1,
        max_size=60,
    ),
)
def test_alpha_in_range_and_rate_limited(
    band: float, rate: float, steps: list[tuple[float, float, bool]]
) -> None:
    """alpha stays in [0, 1]; with the gate open it moves by at most rate x dt; closed, it is 1."""
    share = RobotShare(ShareParams(band=band, max_rate=rate))
    t, prev = 0.0, 1.0
    for dt, omega, gate_open in steps:
        t += dt
        a = share.update(_state(t, omega), gate_open).alpha
        assert 0.0 <= a <= 1.0
        if not gate_open:
            assert a == 1.0
        elif not math.isinf(rate):
            assert abs(a - prev) <= rate * dt + 1e-12
        prev = a


@settings(max_examples=100, deadline=None)
@given(cs=st.lists(st.floats(0.0, 1.0), min_size=3, max_size=80))
def test_default_alpha_is_the_authority_bit(cs: list[float]) -> None:
    """With the defaults alpha is, tick by tick, 1 exactly when the model gives the robot control."""
    cv = ControlValue(ControlParams(min_dwell=0.5))
    share = RobotShare(ShareParams())
    for k, c in enumerate(cs):
        s = cv.update(0.1 * k, c)
        assert share.update(s, True).alpha == (1.0 if s.authority is Authority.ROBOT else 0.0)


def test_case_study_shared_control_section(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """shared_control is optional (the switch); given, it is validated with a located line."""
    import yaml

    from pcrc_nodes.core.model.casestudy import load_case_study
    from pcrc_nodes.errors import ConfigError
    from pcrc_nodes.launch.cell import ROOT

    base = yaml.safe_load((ROOT / "config" / "anbot_closed_loop.yaml").read_text())
    assert load_case_study(ROOT / "config" / "anbot_closed_loop.yaml").shared_control.params() == (
        ShareParams()
    )
    base["shared_control"] = {"band": 100, "max_rate": 1.0, "g_min": 0.25}
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(base))
    p = load_case_study(good).shared_control.params()
    assert (p.band, p.max_rate, p.g_min, p.is_switch) == (100.0, 1.0, 0.25, False)
    for bad, where in (
        ({"band": -1}, "shared_control.band"),
        ({"c_low": 0.8, "c_high": 0.7}, "shared_control"),
        ({"bandwidth": 3}, "shared_control.bandwidth"),
    ):
        base["shared_control"] = bad
        f = tmp_path / "bad.yaml"
        f.write_text(yaml.safe_dump(base))
        with pytest.raises(ConfigError, match=where) as e:
            load_case_study(f)
        assert "bad.yaml" in str(e.value)
