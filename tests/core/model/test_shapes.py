"""Reward and penalty shapes (4.6, 4.7) and their derivation from stated conditions."""

from __future__ import annotations

import math

import pytest

from pcrc_nodes.core.model.shapes import LOW_FRACTION, Bell, Constant, Logistic, OneShot


def test_low_fraction_is_five_percent() -> None:
    """'No penalty' means 5 % of tau and 'maximum' 95 % (SPEC §2)."""
    assert LOW_FRACTION == 0.05


def test_constant_ignores_the_observation() -> None:
    """A constant shape pays tau whatever it observes."""
    shape = Constant(0.01)
    assert shape(-1e9) == shape(0.0) == shape(1e9) == 0.01
    assert shape.tau == 0.01


def test_one_shot_amount_is_tau() -> None:
    """A one-shot shape is worth tau (the fluid place pays it once)."""
    assert OneShot(0.6)(123.0) == 0.6


def test_logistic_formula() -> None:
    """Logistic is tau / (1 + exp(-s (o - c))) (4.6)."""
    shape = Logistic(tau=0.2, c=0.075, s=117.778)
    for o in (0.0, 0.05, 0.075, 0.1, 0.2):
        assert shape(o) == pytest.approx(0.2 / (1 + math.exp(-117.778 * (o - 0.075))))
    assert shape(0.075) == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("zero_at", "max_at", "c", "s"),
    [
        (0.05, 0.1, 0.075, math.log(19) / 0.025),
        (0.15, 0.05, 0.1, -math.log(19) / 0.05),
        (30.0, 90.0, 60.0, math.log(19) / 30.0),
    ],
)
def test_logistic_from_conditions_derives_c_and_s(
    zero_at: float, max_at: float, c: float, s: float
) -> None:
    """c = (o0 + o1) / 2 and s = ln(19) / (o1 - c), negative when o1 < o0."""
    shape = Logistic.from_conditions(0.1, zero_at, max_at)
    assert shape.c == pytest.approx(c)
    assert shape.s == pytest.approx(s)
    assert (shape.s < 0) == (max_at < zero_at)


@pytest.mark.parametrize(("zero_at", "max_at"), [(0.05, 0.1), (0.5, 0.0), (-0.005, -0.015)])
def test_logistic_from_conditions_meets_them(zero_at: float, max_at: float) -> None:
    """The derived logistic gives 5 % of tau at o0 and 95 % at o1."""
    shape = Logistic.from_conditions(0.3, zero_at, max_at)
    assert shape(zero_at) == pytest.approx(0.05 * 0.3)
    assert shape(max_at) == pytest.approx(0.95 * 0.3)


@pytest.mark.parametrize(("zero_at", "max_at"), [(1.0, 1.0), (math.inf, 1.0), (0.0, math.nan)])
def test_logistic_from_conditions_rejects_degenerate_points(zero_at: float, max_at: float) -> None:
    """Equal or non-finite condition points have no logistic."""
    with pytest.raises(ValueError, match="distinct finite"):
        Logistic.from_conditions(0.1, zero_at, max_at)


def test_logistic_does_not_overflow() -> None:
    """Far on the quiet side the logistic is 0, not an OverflowError."""
    shape = Logistic(tau=0.1, c=0.0, s=100.0)
    assert shape(-1e6) == 0.0
    assert shape(1e6) == pytest.approx(0.1)


def test_bell_h_from_width() -> None:
    """h = w^g / -ln(0.95): w = 20, g = 6 gives h = 1 247 730 000 (C1 theta)."""
    shape = Bell.from_conditions(0.1, d=60.0, g=6.0, width=20.0)
    assert shape.h == pytest.approx(1_247_730_000, rel=1e-4)
    assert shape.h == pytest.approx(20.0**6 / -math.log(0.95))


def test_bell_meets_its_conditions() -> None:
    """The bell is 0 at d, 5 % of tau at d +- w, and tends to tau far away (4.7)."""
    shape = Bell.from_conditions(0.1, d=60.0, g=6.0, width=20.0)
    assert shape(60.0) == 0.0
    assert shape(40.0) == pytest.approx(0.005)
    assert shape(80.0) == pytest.approx(0.005)
    assert shape(0.0) == pytest.approx(0.1)
    assert shape(120.0) == pytest.approx(0.1)


def test_bell_formula() -> None:
    """Bell is tau (1 - exp(-(o - d)^g / h))."""
    shape = Bell(tau=0.1, d=60.0, g=6.0, h=1_247_730_000)
    assert shape(85.0) == pytest.approx(0.1 * (1 - math.exp(-(25.0**6) / 1_247_730_000)))


@pytest.mark.parametrize(("g", "width"), [(6.0, 0.0), (6.0, -1.0), (0.0, 20.0)])
def test_bell_rejects_bad_conditions(g: float, width: float) -> None:
    """A bell needs a positive width and exponent."""
    with pytest.raises(ValueError, match="width > 0 and g > 0"):
        Bell.from_conditions(0.1, d=60.0, g=g, width=width)


def test_shapes_are_frozen() -> None:
    """Shapes are immutable values."""
    shape = Logistic(0.1, 0.0, 1.0)
    with pytest.raises(AttributeError):
        shape.tau = 0.2  # type: ignore[misc]
