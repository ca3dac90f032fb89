"""Windowed observation features (4.14, 4.21, 4.27, 4.31, 4.34) over a 2 s horizon."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from pcrc_nodes.core.model.windows import Feature, Window, path_variation_deg


def _filled(values: list[float], hz: float = 10.0, horizon: float = 2.0) -> Window:
    w = Window(horizon, t_ref=0.1)
    for k, v in enumerate(values):
        w.push(k / hz, v)
    return w


@pytest.mark.parametrize("kind", list(Feature))
def test_features_are_zero_with_fewer_than_two_samples(kind: Feature) -> None:
    """A window of 0 or 1 sample has no change and no deviation."""
    w = Window(2.0)
    assert w.feature(kind) == 0.0
    w.push(0.0, 5.0)
    assert w.feature(kind) == 0.0


def test_mean_change_matches_hand_computation() -> None:
    """dw = 1/n sum_{j=2..n} (w_j - w_{j-1}) (4.14) at the nominal 10 Hz."""
    values = [0.20, 0.19, 0.17, 0.16]
    diffs = [b - a for a, b in itertools.pairwise(values)]
    expected = sum(diffs) / len(values)
    assert _filled(values).feature(Feature.MEAN_CHANGE) == pytest.approx(expected)
    assert expected == pytest.approx(-0.01)


def test_deviation_matches_hand_computation() -> None:
    """dF = |F_n - mean(F_1..F_{n-1})| (4.21, 4.34)."""
    values = [10.0, 20.0, 30.0, 80.0]
    assert _filled(values).feature(Feature.DEVIATION) == pytest.approx(80.0 - 20.0)
    assert _filled([50.0, 40.0, 10.0]).feature(Feature.DEVIATION) == pytest.approx(35.0)


def test_mean_abs_change_matches_hand_computation() -> None:
    """dtheta = 1/(n-1) sum |theta_j - theta_{j-1}| (4.27)."""
    values = [60.0, 63.0, 61.0, 65.0, 65.0]
    expected = (3 + 2 + 4 + 0) / 4
    assert _filled(values).feature(Feature.MEAN_ABS_CHANGE) == pytest.approx(expected)


def test_horizon_keeps_twenty_samples_at_ten_hertz() -> None:
    """A 2 s window at 10 Hz holds the last 20 samples, the current one included."""
    w = _filled([float(k) for k in range(50)])
    assert len(w) == 20
    # the oldest kept value is 30 (t = 3.0), the newest 49 (t = 4.9)
    assert w.feature(Feature.DEVIATION) == pytest.approx(49 - sum(range(30, 49)) / 19)


def test_start_up_window_has_fewer_samples() -> None:
    """Before the horizon has passed the window holds every sample so far."""
    w = _filled([1.0, 2.0, 3.0])
    assert len(w) == 3
    assert w.feature(Feature.MEAN_ABS_CHANGE) == pytest.approx(1.0)


def test_old_values_leave_the_window() -> None:
    """A spike older than the horizon no longer contributes."""
    w = Window(2.0)
    w.push(0.0, 100.0)
    for k in range(1, 25):
        w.push(k / 10, 0.0)
    assert w.feature(Feature.DEVIATION) == 0.0
    assert w.feature(Feature.MEAN_ABS_CHANGE) == 0.0


def test_per_step_features_are_scaled_to_t_ref() -> None:
    """At 50 Hz the mean absolute change is still expressed per 0.1 s step."""
    slope = 10.0  # units per second -> 1.0 per 0.1 s step
    w10 = _filled([slope * k / 10 for k in range(40)], hz=10.0)
    w50 = _filled([slope * k / 50 for k in range(200)], hz=50.0)
    assert w10.feature(Feature.MEAN_ABS_CHANGE) == pytest.approx(1.0)
    assert w50.feature(Feature.MEAN_ABS_CHANGE) == pytest.approx(1.0)
    # mean change carries the 1/n of (4.14): (n-1)/n of the per-step change
    assert w10.feature(Feature.MEAN_CHANGE) == pytest.approx(19 / 20)
    assert w50.feature(Feature.MEAN_CHANGE) == pytest.approx(99 / 100)


def test_push_rejects_non_increasing_stamps() -> None:
    """Window stamps must increase."""
    w = Window(2.0)
    w.push(1.0, 0.0)
    with pytest.raises(ValueError, match="must increase"):
        w.push(1.0, 0.0)


@pytest.mark.parametrize(("horizon", "t_ref"), [(0.0, 0.1), (-1.0, 0.1), (2.0, 0.0)])
def test_window_rejects_bad_horizon(horizon: float, t_ref: float) -> None:
    """A window needs a positive horizon and t_ref."""
    with pytest.raises(ValueError, match="must be > 0"):
        Window(horizon, t_ref)


@pytest.mark.parametrize(
    ("v_now", "v_prev", "deg"),
    [
        ((1.0, 0.0, 0.0), (2.0, 0.0, 0.0), 0.0),
        ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), 0.0),
        ((1.0, 0.0, 0.0), (0.0, 3.0, 0.0), 90.0),
        ((1.0, 1.0, 0.0), (1.0, 0.0, 0.0), 45.0),
        ((1.0, 1.0, 0.0), (-1.0, 0.0, 0.0), 45.0),
        ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.0),
    ],
)
def test_path_variation(v_now: tuple[float, ...], v_prev: tuple[float, ...], deg: float) -> None:
    """p = acos(|v_t . v_{t-1}| / (|v_t| |v_{t-1}|)) in degrees (4.31), 0 for a still point."""
    assert path_variation_deg(v_now, v_prev) == pytest.approx(deg, abs=1e-9)


def test_path_variation_is_at_most_ninety_degrees() -> None:
    """The absolute value in (4.31) folds every angle into [0, 90]."""
    for a in range(0, 360, 7):
        v = (math.cos(math.radians(a)), math.sin(math.radians(a)))
        assert 0.0 <= path_variation_deg(v, (1.0, 0.0)) <= 90.0 + 1e-9


def test_mean_abs_change_is_numpys_mean_bit_for_bit() -> None:
    """The feature is ``np.abs(np.diff(v)).mean()`` (per t_ref) to the last bit, for windows of
    2 to 300 samples of any scale (numpy's pairwise sum, not a Python loop's)."""
    rng = np.random.default_rng(5)
    for _ in range(3000):
        n = int(rng.integers(2, 300))
        v = (rng.standard_normal(n) * rng.choice([1e-6, 1.0, 1e6])).tolist()
        w = Window(1e9, 0.1)
        for k, x in enumerate(v):
            w.push(k * 0.1, x)
        per_step = 0.1 / (((n - 1) * 0.1 - 0.0) / (n - 1))  # t_ref / the mean sample spacing
        want = float(np.abs(np.diff(np.array(v))).mean()) * per_step
        assert repr(w.feature(Feature.MEAN_ABS_CHANGE)) == repr(want)
