"""The rate estimator computes ros2 topic hz's statistics over a sliding window."""

from __future__ import annotations

import pytest

from pcrc_nodes.tools.hz import HzEstimator, format_stats


def test_regular_stream_gives_its_rate() -> None:
    """Gaps of exactly 50 ms give 20 Hz, zero spread, window = messages."""
    est = HzEstimator()
    for k in range(21):
        est.add(k * 50_000_000)
    s = est.stats()
    assert s is not None
    assert s.rate == pytest.approx(20.0)
    assert s.min_delta == pytest.approx(0.05) and s.max_delta == pytest.approx(0.05)
    assert s.std_dev == pytest.approx(0.0, abs=1e-12) and s.window == 21
    assert format_stats(s).startswith("average rate: 20.000\n\tmin: 0.050s max: 0.050s")


def test_window_keeps_only_the_newest_gaps() -> None:
    """With window 3 only the last two gaps count."""
    est = HzEstimator(window=3)
    for t in (0, 1_000_000_000, 1_100_000_000, 1_200_000_000):
        est.add(t)
    s = est.stats()
    assert s is not None and s.window == 3 and s.rate == pytest.approx(10.0)


def test_uneven_gaps_give_mean_rate_and_population_std() -> None:
    """Gaps 0.1 and 0.3 s: mean 0.2 s -> 5 Hz, std dev 0.1 s."""
    est = HzEstimator()
    for t in (0, 100_000_000, 400_000_000):
        est.add(t)
    s = est.stats()
    assert s is not None
    assert s.rate == pytest.approx(5.0) and s.std_dev == pytest.approx(0.1)
    assert (s.min_delta, s.max_delta) == pytest.approx((0.1, 0.3))


def test_no_statistics_before_two_messages() -> None:
    """One message has no gap: no statistics; a window below 2 is refused."""
    est = HzEstimator()
    est.add(5)
    assert est.stats() is None and est.received == 1
    with pytest.raises(ValueError, match="at least 2"):
        HzEstimator(window=1)
