"""The control value Omega and the role-change rule (5.1-5.24)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pcrc_nodes.core.model.control import (
    Authority,
    ControlParams,
    ControlState,
    ControlValue,
    gain_for,
    solve_k,
)


def test_k_for_thesis_threshold() -> None:
    """Cthresh = 0.7, w3max = 100 gives kA = 39.556, kB = 1.8011 (5.24)."""
    kA, kB = solve_k(0.7, 100.0)
    assert kA == pytest.approx(39.556, abs=5e-4)
    assert kB == pytest.approx(1.8011, abs=5e-5)


@pytest.mark.parametrize("c_thresh", [0.05, 0.2, 0.4, 0.49, 0.51, 0.6, 0.7, 0.8, 0.9, 0.99])
def test_k_satisfies_both_conditions(c_thresh: float) -> None:
    """kA (e^kB - 1) = 2 w3max and kA (e^(kB Cthresh) - 1) = w3max (5.4, 5.5)."""
    kA, kB = solve_k(c_thresh, 80.0)
    assert kA * math.expm1(kB) == pytest.approx(160.0)
    assert kA * math.expm1(kB * c_thresh) == pytest.approx(80.0)
    assert kA * kB > 0  # omega3 increases with Cbar
    assert (kB > 0) == (c_thresh > 0.5)


@pytest.mark.parametrize("c_thresh", [0.0, 0.5, 1.0, -0.1, 1.5, math.nan, math.inf])
def test_k_has_no_solution_outside_open_interval_or_at_half(c_thresh: float) -> None:
    """Cthresh in {0, 0.5, 1} or outside (0, 1) is rejected."""
    with pytest.raises(ValueError, match="no solution"):
        solve_k(c_thresh, 100.0)


@pytest.mark.parametrize("c_thresh", [0.0, 0.5, 1.0, 1.2])
def test_params_reject_unsolvable_threshold(c_thresh: float) -> None:
    """ControlParams refuses a threshold with no omega3."""
    with pytest.raises(ValueError, match="no solution"):
        ControlParams(c_thresh=c_thresh)


def test_k_rejects_non_positive_w3max() -> None:
    """w3max must be positive."""
    with pytest.raises(ValueError, match="w3max"):
        solve_k(0.7, 0.0)


def test_ranges_of_the_statistics() -> None:
    """|Cdotbar| <= 0.526 and |Cddotbar| <= 11.11 for t_step 0.1 s, n_C = 20."""
    p = ControlParams()
    assert p.n_c == 20
    assert p.cdot_range == pytest.approx(1 / (0.1 * 19))
    assert p.cdot_range == pytest.approx(0.526, abs=5e-4)
    assert p.cddot_range == pytest.approx(2 / (0.01 * 18))
    assert p.cddot_range == pytest.approx(11.11, abs=5e-3)


def test_beta_from_95_percent_at_95_percent_of_range() -> None:
    """beta = -7.33 is where omega2 reaches 95 % of w2max at 95 % of the Cdotbar range."""
    p = ControlParams()
    beta = gain_for(p.cdot_range, 0.95)
    assert beta == pytest.approx(-7.33, rel=1e-3)
    x = 0.95 * p.cdot_range
    assert 2 / (1 + math.exp(beta * x)) - 1 == pytest.approx(0.95)


def test_alpha_of_thesis_is_95_percent_at_90_percent_of_range() -> None:
    """alpha = -0.366 reaches 95 % of w1max at 90 % of the Cddotbar range."""
    assert gain_for(ControlParams().cddot_range, 0.9) == pytest.approx(-0.366, rel=1e-3)


@pytest.mark.parametrize("fraction", [0.0, -0.5, 1.01])
def test_gain_for_rejects_bad_fraction(fraction: float) -> None:
    """The fraction of range lies in (0, 1]."""
    with pytest.raises(ValueError, match="fraction"):
        gain_for(1.0, fraction)


def test_omega_is_100_under_constant_full_confidence() -> None:
    """C = 1 throughout gives Omega = 100 at every tick, start-up included."""
    cv = ControlValue(ControlParams())
    for k in range(60):
        s = cv.update(k * 0.1, 1.0)
        assert (s.omega1, s.omega2) == (0.0, 0.0)
        assert s.omega3 == pytest.approx(100.0)
        assert s.Omega == pytest.approx(100.0)
        assert s.authority is Authority.HUMAN


def test_omega3_at_anchor_points() -> None:
    """omega3 is -w3max at Cbar 0, 0 at Cthresh and w3max at 1."""
    for c, expected in ((0.0, -100.0), (0.7, 0.0), (1.0, 100.0)):
        s = ControlValue(ControlParams()).update(0.0, c)
        assert s.omega3 == pytest.approx(expected, abs=1e-9)


def test_omega3_uses_w3max_not_w1max() -> None:
    """Erratum (5.5): the omega3 conditions use omega3,max, not omega1,max."""
    cv = ControlValue(ControlParams(w1max=30.0, w2max=40.0, w3max=100.0))
    assert cv.update(0.0, 1.0).omega3 == pytest.approx(100.0)
    assert cv.kA * math.expm1(cv.kB) == pytest.approx(200.0)


def _hand(cs: list[float], ts: list[float], n_c: int) -> tuple[float, float, float]:
    """Cbar, Cdotbar, Cddotbar over the last n_c samples, written out as in SPEC §5."""
    c, t = cs[-n_c:], ts[-n_c:]
    n = len(c)
    c_bar = sum(c) / n
    if n < 2:
        return c_bar, 0.0, 0.0
    cdot = [(c[j] - c[j - 1]) / (t[j] - t[j - 1]) for j in range(1, n)]
    if n < 3:
        return c_bar, sum(cdot) / len(cdot), 0.0
    cddot = [(cdot[j] - cdot[j - 1]) / (t[j + 1] - t[j]) for j in range(1, len(cdot))]
    return c_bar, sum(cdot) / len(cdot), sum(cddot) / len(cddot)


def test_window_statistics_by_hand() -> None:
    """Start-up: 1 sample -> no rates; 2 -> Cdotbar only; then the n_C-sample window."""
    cv = ControlValue(ControlParams(horizon=0.3))  # n_C = 3
    s = cv.update(0.0, 1.0)
    assert (s.C_bar, s.C_dot_bar, s.C_ddot_bar) == (1.0, 0.0, 0.0)
    s = cv.update(0.1, 0.9)
    assert s.C_bar == pytest.approx(0.95)
    assert s.C_dot_bar == pytest.approx(-1.0)
    assert s.C_ddot_bar == 0.0
    s = cv.update(0.2, 0.7)
    assert s.C_bar == pytest.approx(2.6 / 3)
    assert s.C_dot_bar == pytest.approx((-1.0 - 2.0) / 2)
    assert s.C_ddot_bar == pytest.approx(-10.0)
    s = cv.update(0.3, 0.4)  # window now 0.9, 0.7, 0.4 (the 1.0 has left)
    assert s.C_bar == pytest.approx(2.0 / 3)
    assert s.C_dot_bar == pytest.approx((-2.0 - 3.0) / 2)
    assert s.C_ddot_bar == pytest.approx(-10.0)


def test_window_statistics_with_uneven_stamps() -> None:
    """Rates divide by each pair's own dt (5.6, 5.12)."""
    cs, ts = [0.8, 0.7, 0.9, 0.6, 0.65], [0.0, 0.1, 0.3, 0.35, 0.5]
    cv = ControlValue(ControlParams(horizon=0.4))  # n_C = 4
    for k in range(len(cs)):
        s = cv.update(ts[k], cs[k])
        c_bar, cdot, cddot = _hand(cs[: k + 1], ts[: k + 1], 4)
        assert s.C_bar == pytest.approx(c_bar)
        assert s.C_dot_bar == pytest.approx(cdot)
        assert s.C_ddot_bar == pytest.approx(cddot)


def test_omega_terms_by_hand() -> None:
    """omega1..3 and Omega follow (5.17), (5.11), (5.4), (5.2) from the window statistics."""
    p = ControlParams()
    kA, kB = solve_k(0.7, 100.0)
    cs = [1.0, 1.0, 0.98, 0.93, 0.85, 0.80, 0.78, 0.79, 0.83]
    ts = [0.1 * k for k in range(len(cs))]
    cv = ControlValue(p)
    for k in range(len(cs)):
        s = cv.update(ts[k], cs[k])
        c_bar, cdot, cddot = _hand(cs[: k + 1], ts[: k + 1], 20)
        w1 = 200 / (1 + math.exp(-0.366 * cddot)) - 100
        w2 = 200 / (1 + math.exp(-7.33 * cdot)) - 100
        w3 = kA * (math.exp(kB * c_bar) - 1) - 100
        assert (s.omega1, s.omega2, s.omega3) == pytest.approx((w1, w2, w3))
        assert s.Omega == pytest.approx(w1 + w2 + w3)


def test_omega_matches_printed_equation_5_24() -> None:
    """The printed (5.24), with its rounded kA and kB, agrees to within rounding."""
    cv = ControlValue(ControlParams())
    for k in range(40):
        c = 0.5 + 0.5 * math.cos(0.15 * k)
        s = cv.update(k * 0.1, c)
        printed = (
            200 / (1 + math.exp(-0.366 * s.C_ddot_bar))
            + 200 / (1 + math.exp(-7.33 * s.C_dot_bar))
            + 39.56 * (math.exp(1.801 * s.C_bar) - 1)
            - 300
        )
        assert s.Omega == pytest.approx(printed, abs=0.05)


def test_falling_confidence_pushes_omega2_negative() -> None:
    """beta < 0: a falling C (Cdotbar < 0) gives omega2 < 0; a rising one omega2 > 0."""
    cv = ControlValue(ControlParams())
    for k in range(5):
        s = cv.update(k * 0.1, 1.0 - 0.1 * k)
    assert s.C_dot_bar < 0 < -s.omega2
    cv.reset()
    for k in range(5):
        s = cv.update(k * 0.1, 0.5 + 0.1 * k)
    assert s.omega2 > 0


@pytest.mark.parametrize(("c", "authority"), [(0.69, Authority.ROBOT), (0.71, Authority.HUMAN)])
def test_steady_confidence_decides_against_threshold(c: float, authority: Authority) -> None:
    """Held steady, C below Cthresh gives the robot control, above gives the human."""
    cv = ControlValue(ControlParams())
    for k in range(30):
        s = cv.update(k * 0.1, c)
    assert s.authority is authority


def test_omega_zero_is_human() -> None:
    """Omega >= 0: the human has control; Omega < 0: the robot (5.1)."""

    def state(omega: float) -> ControlState:
        return ControlState(0.0, 0.7, 0.7, 0.0, 0.0, 0.0, 0.0, omega, omega)

    assert state(0.0).authority is Authority.HUMAN
    assert state(1e-12).authority is Authority.HUMAN
    assert state(-1e-12).authority is Authority.ROBOT


@pytest.mark.parametrize("c", [-0.01, 1.01, math.nan])
def test_update_rejects_confidence_outside_unit_interval(c: float) -> None:
    """Confidence samples lie in [0, 1]."""
    with pytest.raises(ValueError, match="outside"):
        ControlValue(ControlParams()).update(0.0, c)


def test_update_rejects_non_increasing_stamps() -> None:
    """Confidence stamps must increase."""
    cv = ControlValue(ControlParams())
    cv.update(0.5, 1.0)
    with pytest.raises(ValueError, match="does not follow"):
        cv.update(0.5, 1.0)


def test_reset_forgets_the_horizon() -> None:
    """After reset() the window starts again from one sample."""
    cv = ControlValue(ControlParams())
    for k in range(10):
        cv.update(k * 0.1, 0.1 * k)
    cv.reset()
    s = cv.update(0.0, 0.5)
    assert (s.C_bar, s.C_dot_bar, s.C_ddot_bar) == (0.5, 0.0, 0.0)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("w1max", 0.0),
        ("w2max", -1.0),
        ("w3max", math.inf),
        ("t_step", 0.0),
        ("alpha", 0.0),
        ("beta", 0.5),
        ("alpha", math.nan),
    ],
)
def test_params_validation(field: str, value: float) -> None:
    """Maxima and timing are positive, gains negative, all finite."""
    with pytest.raises(ValueError, match=field):
        ControlParams(**{field: value})


def test_params_need_three_samples_in_horizon() -> None:
    """The horizon must hold at least 3 samples (for Cddotbar)."""
    with pytest.raises(ValueError, match="at least 3"):
        ControlParams(horizon=0.2, t_step=0.1)


def _recomputed(ts: list[float], cs: list[float], n_c: int) -> tuple[float, float, float]:
    """The window statistics recomputed over the whole horizon (the form before the running
    differences): the reference the incremental update must equal bit for bit."""
    ts, cs = ts[-n_c:], cs[-n_c:]
    n = len(cs)
    cdot = [(cs[j] - cs[j - 1]) / (ts[j] - ts[j - 1]) for j in range(1, n)]
    cddot = [(cdot[j] - cdot[j - 1]) / (ts[j + 1] - ts[j]) for j in range(1, len(cdot))]
    return (
        math.fsum(cs) / n,
        math.fsum(cdot) / len(cdot) if cdot else 0.0,
        math.fsum(cddot) / len(cddot) if cddot else 0.0,
    )


@given(
    n_c=st.integers(3, 25),
    steps=st.lists(st.tuples(st.floats(1e-3, 2.0), st.floats(0.0, 1.0)), min_size=1, max_size=80),
)
def test_running_differences_equal_the_recomputed_horizon(
    n_c: int, steps: list[tuple[float, float]]
) -> None:
    """The differences kept as samples arrive give exactly (==, not approx) the statistics a
    recomputation over the horizon gives, for any stamps and confidences, so live, replay and
    evaluate are unchanged; and reset forgets them."""
    cv = ControlValue(ControlParams(horizon=round(0.1 * n_c, 10)))
    assert cv.params.n_c == n_c
    for _round in range(2):
        ts: list[float] = []
        cs: list[float] = []
        t = 0.0
        for dt, c in steps:
            t += dt
            ts.append(t)
            cs.append(c)
            s = cv.update(t, c)
            assert (s.C_bar, s.C_dot_bar, s.C_ddot_bar) == _recomputed(ts, cs, n_c)
        cv.reset()
