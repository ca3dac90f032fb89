"""The confidence model (4.4, 4.5) in its three forms, and its validation."""

from __future__ import annotations

import math

import pytest

from pcrc_nodes.core.model.confidence import ConfidenceModel


def test_critical_only_is_the_product() -> None:
    """C = prod phi_c with no non-critical component."""
    model = ConfidenceModel(critical=["i", "a"], weights={})
    assert model({"i": 0.5, "a": 0.8}) == pytest.approx(0.4)
    assert model({"i": 1.0, "a": 1.0}) == 1.0


def test_single_critical_is_its_level() -> None:
    """C4 = phi_a (5.22)."""
    model = ConfidenceModel(critical=["a"], weights={})
    for phi in (0.0, 0.37, 1.0):
        assert model({"a": phi}) == phi


def test_non_critical_only_is_floor_plus_weighted_sum() -> None:
    """C = Cmin + (1 - Cmin) sum gamma_k phi_k with no critical component."""
    model = ConfidenceModel(critical=[], weights={"D": 0.5, "f": 0.3, "p": 0.2}, c_min=0.1)
    phi = {"D": 0.2, "f": 0.6, "p": 1.0}
    assert model(phi) == pytest.approx(0.1 + 0.9 * (0.1 + 0.18 + 0.2))
    assert model({"D": 0.0, "f": 0.0, "p": 0.0}) == pytest.approx(0.1)


def test_both_forms_multiply() -> None:
    """C = (Cmin + (1 - Cmin) sum gamma_k phi_k) prod phi_c (C1, 4.38)."""
    model = ConfidenceModel(critical=["w"], weights={"theta": 0.4, "p": 0.4, "F": 0.2}, c_min=0.3)
    phi = {"w": 0.9, "theta": 0.5, "p": 0.25, "F": 1.0}
    assert model(phi) == pytest.approx(0.9 * (0.3 + 0.7 * (0.2 + 0.1 + 0.2)))


def test_critical_at_zero_zeroes_confidence() -> None:
    """A critical component at 0 forces C = 0 whatever the others are."""
    model = ConfidenceModel(critical=["w"], weights={"theta": 1.0}, c_min=0.9)
    assert model({"w": 0.0, "theta": 1.0}) == 0.0


def test_components_lists_critical_first() -> None:
    """components names every component the model reads, critical first."""
    model = ConfidenceModel(critical=["i", "a"], weights={"v": 0.2, "F": 0.2, "delta": 0.6})
    assert model.components == ("i", "a", "v", "F", "delta")


def test_missing_level_raises_key_error() -> None:
    """Evaluating without a component's level names it."""
    model = ConfidenceModel(critical=["a"], weights={})
    with pytest.raises(KeyError, match="a"):
        model({})


@pytest.mark.parametrize(
    "weights", [{"x": 0.5, "y": 0.4}, {"x": 0.7, "y": 0.4}, {"x": 0.0}, {"x": 1.01}]
)
def test_weights_must_sum_to_one(weights: dict[str, float]) -> None:
    """Non-critical weights must sum to 1."""
    with pytest.raises(ValueError, match=r"sum to .*expected 1"):
        ConfidenceModel(critical=["c"], weights=weights)


def test_weight_sum_tolerates_rounding() -> None:
    """0.1 + 0.2 + 0.7 is 1 for this purpose."""
    model = ConfidenceModel(critical=[], weights={"a": 0.1, "b": 0.2, "c": 0.7})
    assert model({"a": 1.0, "b": 1.0, "c": 1.0}) == pytest.approx(1.0)


@pytest.mark.parametrize("weight", [-0.5, math.nan, math.inf])
def test_weights_must_be_finite_and_non_negative(weight: float) -> None:
    """A negative or non-finite weight is rejected."""
    with pytest.raises(ValueError, match="weight of 'x'"):
        ConfidenceModel(critical=[], weights={"x": weight, "y": 1.0 - weight})


@pytest.mark.parametrize("c_min", [-0.01, 1.01, math.nan, math.inf])
def test_c_min_must_lie_in_unit_interval(c_min: float) -> None:
    """0 <= Cmin <= 1."""
    with pytest.raises(ValueError, match="c_min"):
        ConfidenceModel(critical=["c"], weights={"x": 1.0}, c_min=c_min)


def test_c_min_one_without_critical_is_an_error() -> None:
    """Cmin = 1 with no critical component: confidence could never change."""
    with pytest.raises(ValueError, match="could never change"):
        ConfidenceModel(critical=[], weights={"x": 1.0}, c_min=1.0)


def test_c_min_one_with_critical_is_allowed() -> None:
    """Cmin = 1 with a critical component reduces C to the critical product."""
    model = ConfidenceModel(critical=["c"], weights={"x": 1.0}, c_min=1.0)
    assert model({"c": 0.4, "x": 0.0}) == pytest.approx(0.4)


def test_needs_a_component() -> None:
    """An empty model is rejected."""
    with pytest.raises(ValueError, match="at least one component"):
        ConfidenceModel(critical=[], weights={})


def test_component_cannot_be_both_critical_and_weighted() -> None:
    """A component is either critical or weighted."""
    with pytest.raises(ValueError, match="both critical and weighted"):
        ConfidenceModel(critical=["x"], weights={"x": 1.0})
