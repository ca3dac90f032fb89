"""Simulator building blocks: tracks, stamps, noise and the operator's hand."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.sim.common import (
    Track,
    ou_noise,
    rate_times,
    second_order_follow,
    smooth_noise,
    tick_times,
)


def test_track_validates_stamps_and_lengths() -> None:
    """Stamps must increase and every field must have one row per stamp."""
    t = np.array([0.0, 0.1, 0.2])
    Track(t, {"x": np.zeros(3)})
    with pytest.raises(ValueError, match="increasing"):
        Track(np.array([0.0, 0.2, 0.1]), {"x": np.zeros(3)})
    with pytest.raises(ValueError, match="samples"):
        Track(t, {"x": np.zeros(2)})


def test_track_held_index_and_rate() -> None:
    """held() gives the latest sample at or before each time; rate is the mean rate."""
    tr = Track(rate_times(1.0, 20.0), {"x": np.arange(21)})
    assert tr.rate == pytest.approx(20.0)
    np.testing.assert_array_equal(
        tr.held([-1.0, 0.0, 0.049, 0.05, 0.51, 5.0]), [0, 0, 0, 1, 10, 20]
    )


def test_rate_and_tick_times() -> None:
    """Stamps k / rate up to the duration, inclusive; ticks every 0.1 s."""
    np.testing.assert_allclose(rate_times(0.1, 50.0), np.arange(6) / 50.0)
    assert len(tick_times(60.0)) == 601


def test_noise_is_seeded_and_has_the_requested_spread() -> None:
    """Same seed, same noise; OU and smooth noise have the stationary sd asked for."""
    a = ou_noise(np.random.default_rng(1), 50_000, 0.01, 0.5, 0.2)
    b = ou_noise(np.random.default_rng(1), 50_000, 0.01, 0.5, 0.2)
    np.testing.assert_array_equal(a, b)
    assert a.std() == pytest.approx(0.5, rel=0.1)
    s = smooth_noise(np.random.default_rng(2), 100_000, 0.01, 0.5, 0.2)
    assert s.std() == pytest.approx(0.5, rel=0.15)


def test_smooth_noise_has_a_bounded_rate() -> None:
    """Smooth noise changes far less per sample than raw OU noise of the same spread."""
    rng = np.random.default_rng(3)
    raw = ou_noise(rng, 20_000, 0.004, 1.0, 0.4)
    smooth = smooth_noise(rng, 20_000, 0.004, 1.0, 0.4)
    assert np.abs(np.diff(smooth[:, 0])).mean() < 0.2 * np.abs(np.diff(raw[:, 0])).mean()


def test_second_order_follow_lags_then_settles() -> None:
    """The hand reacts after its delay, tracks a step without overshooting much, and settles."""
    t = rate_times(6.0, 250.0)

    def ref(tt: float) -> np.ndarray:
        return np.array([1.0 if tt >= 1.0 else 0.0])

    x, v = second_order_follow(ref, t, [0.0], delay=0.3, wn=4.0, zeta=0.8)
    assert np.all(x[t < 1.3] == 0.0)
    assert x[-1, 0] == pytest.approx(1.0, abs=1e-3)
    assert x.max() < 1.05
    assert v[-1, 0] == pytest.approx(0.0, abs=1e-2)
