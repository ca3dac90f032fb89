"""Fluid places (4.1-4.3): rewards, penalties, enabling, clamping and dt / t_ref scaling."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest

from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, Observation, Term, TermKind
from pcrc_nodes.core.model.shapes import Constant, Logistic, OneShot

CONFIG = Path(__file__).resolve().parents[3] / "config"


def _reward(tau: float, *enable: str) -> Term:
    return Term(TermKind.REWARD, Constant(tau), enable=tuple(Condition.parse(c) for c in enable))


def _penalty(tau: float, *enable: str) -> Term:
    return Term(TermKind.PENALTY, Constant(tau), enable=tuple(Condition.parse(c) for c in enable))


def test_condition_parse_bare_signal() -> None:
    """A bare signal name means 'signal >= 0.5' (a 0/1 switch)."""
    c = Condition.parse("bm")
    assert (c.signal, c.op, c.value) == ("bm", ">=", 0.5)
    assert c.holds({"bm": 1.0})
    assert not c.holds({"bm": 0.0})


@pytest.mark.parametrize(
    ("text", "value", "expected"),
    [
        ("handle_force > 1.0", 1.0, False),
        ("handle_force > 1.0", 1.01, True),
        ("section == 2", 2.0, True),
        ("section != 2", 2.0, False),
        ("section_time <= 8", 8.0, True),
        ("x < -1e-3", -0.01, True),
    ],
)
def test_condition_parse_comparison(text: str, value: float, expected: bool) -> None:
    """'signal OP number' compares the held signal with the number."""
    c = Condition.parse(text)
    assert c.holds({c.signal: value}) is expected


@pytest.mark.parametrize("text", ["", "1bm", "bm >> 1", "bm > one", "bm and bb"])
def test_condition_parse_rejects_garbage(text: str) -> None:
    """Unparseable conditions raise ValueError naming the text."""
    with pytest.raises(ValueError, match="condition"):
        Condition.parse(text)


def test_condition_str_round_trips() -> None:
    """A condition prints as text that parses back to itself."""
    c = Condition.parse("handle_force > 1.0")
    assert Condition.parse(str(c)) == c


def test_first_step_keeps_initial_level() -> None:
    """At t = 0 phi = phi_0 and nothing flows, even with a penalty enabled."""
    place = FluidPlace("x", [_penalty(0.5)], initial=0.8)
    assert place.step(0.0, {}) == 0.8
    assert place.last_flow == 0.0


def test_update_is_reward_minus_penalty() -> None:
    """dphi = sum G_R R - sum G_P P (4.2), one t_ref step at dt = t_ref."""
    place = FluidPlace("x", [_reward(0.02), _penalty(0.05)], initial=0.5)
    place.step(0.0, {})
    assert place.step(0.1, {}) == pytest.approx(0.5 + 0.02 - 0.05)
    assert place.last_flow == pytest.approx(-0.03)


def test_update_is_scaled_by_dt_over_t_ref() -> None:
    """phi += dphi dt / t_ref (4.3, 5.21): a 20 ms step gets a fifth of the per-step amount."""
    place = FluidPlace("x", [_reward(0.01)], initial=0.5, t_ref=0.1)
    place.step(0.0, {})
    assert place.step(0.02, {}) == pytest.approx(0.502)
    assert place.step(0.32, {}) == pytest.approx(0.532)


def test_phi_is_clamped_to_unit_interval() -> None:
    """phi never leaves [0, 1]."""
    up = FluidPlace("up", [_reward(0.3)], initial=0.9)
    down = FluidPlace("down", [_penalty(0.3)], initial=0.1)
    for k in range(5):
        up.step(k * 0.1, {})
        down.step(k * 0.1, {})
    assert up.phi == 1.0
    assert down.phi == 0.0


def test_enabling_function_is_product_of_conditions() -> None:
    """G = prod B_i (4.1): a term flows only while every condition holds."""
    place = FluidPlace("x", [_penalty(0.1, "bm", "bb")], initial=1.0)
    place.step(0.0, {"bm": 1, "bb": 1})
    for k, (bm, bb) in enumerate([(1, 0), (0, 1), (0, 0)], start=1):
        assert place.step(k * 0.1, {"bm": bm, "bb": bb}) == 1.0
        assert not place.last_enabled
    assert place.step(0.4, {"bm": 1, "bb": 1}) == pytest.approx(0.9)
    assert place.last_enabled


def test_one_shot_is_paid_once_and_not_scaled() -> None:
    """A one-shot reward is paid the first step its condition holds, whatever dt is."""
    term = Term(TermKind.REWARD, OneShot(0.6), enable=(Condition.parse("section >= 2"),))
    place = FluidPlace("p", [term], initial=0.2)
    place.step(0.0, {"section": 1})
    assert place.step(0.02, {"section": 1}) == pytest.approx(0.2)
    assert place.step(0.04, {"section": 2}) == pytest.approx(0.8)
    assert place.step(0.06, {"section": 2}) == pytest.approx(0.8)
    assert place.step(0.08, {"section": 1}) == pytest.approx(0.8)
    assert place.step(0.10, {"section": 2}) == pytest.approx(0.8)


def test_one_shot_true_at_start_counts_as_paid() -> None:
    """A checkpoint already reached at t = 0 pays nothing (nothing flows at the first step)."""
    term = Term(TermKind.REWARD, OneShot(0.6), enable=(Condition.parse("section >= 2"),))
    place = FluidPlace("p", [term], initial=0.2)
    place.step(0.0, {"section": 2})
    assert place.step(0.1, {"section": 2}) == pytest.approx(0.2)


def test_observation_absolute_uses_magnitude() -> None:
    """An absolute observation penalises |o| (C2 acceleration)."""
    shape = Logistic.from_conditions(0.1, 2.0, 4.0)
    term = Term(TermKind.PENALTY, shape, Observation("a", absolute=True))
    place = FluidPlace("a", [term])
    place.step(0.0, {"a": 0.0})
    assert place.step(0.1, {"a": -4.0}) == pytest.approx(1.0 - 0.095)


def test_signals_lists_observations_and_conditions() -> None:
    """A place reads the signals its terms observe and its conditions test."""
    term = Term(
        TermKind.PENALTY,
        Logistic(0.1, 0.0, 1.0),
        Observation("path_error"),
        enable=(Condition.parse("bm"), Condition.parse("bb")),
    )
    assert FluidPlace("a", [term, _reward(0.02)]).signals == {"path_error", "bm", "bb"}


def test_reset_restores_initial_state() -> None:
    """reset() empties windows, unpays one-shots and restores phi_0."""
    term = Term(TermKind.REWARD, OneShot(0.3), enable=(Condition.parse("go"),))
    place = FluidPlace("x", [term, _penalty(0.1)], initial=0.5)
    place.step(0.0, {"go": 0})
    place.step(0.1, {"go": 1})
    place.reset()
    assert place.phi == 0.5
    place.step(0.0, {"go": 0})
    assert place.step(0.1, {"go": 1}) == pytest.approx(0.5 + 0.3 - 0.1)


def test_step_rejects_non_increasing_ticks() -> None:
    """Ticks must move forward."""
    place = FluidPlace("x", [_reward(0.01)])
    place.step(1.0, {})
    with pytest.raises(ValueError, match="does not follow"):
        place.step(1.0, {})


def test_step_rejects_non_finite_signal() -> None:
    """A NaN signal is refused, not folded into phi."""
    place = FluidPlace("x", [_penalty(0.1, "bm")])
    with pytest.raises(ValueError, match="'bm' is nan"):
        place.step(0.0, {"bm": math.nan})


def test_step_needs_every_signal() -> None:
    """A missing signal raises KeyError naming it."""
    place = FluidPlace("x", [_penalty(0.1, "bm")])
    with pytest.raises(KeyError, match="bm"):
        place.step(0.0, {})


@pytest.mark.parametrize(("initial", "t_ref"), [(-0.1, 0.1), (1.1, 0.1), (1.0, 0.0)])
def test_place_rejects_bad_parameters(initial: float, t_ref: float) -> None:
    """The initial level lies in [0, 1] and t_ref is positive."""
    with pytest.raises(ValueError, match="component 'x'"):
        FluidPlace("x", [_reward(0.01)], initial=initial, t_ref=t_ref)


def test_c4_penalty_is_equation_5_21() -> None:
    """C4: dphi = 0.02 - 0.2 / (1 + exp(-117.778 (a - 0.075))) per step while Bm Bb."""
    place = load_case_study(CONFIG / "anbot_role_change.yaml").fluid_place("a")
    place.reset()
    place.phi = 0.5
    place.t_last = 0.0
    for a in (0.0, 0.05, 0.075, 0.1):
        before = place.phi
        after = place.step(place.t_last + 0.1, {"path_error": a, "bm": 1, "bb": 1})
        expected = 0.02 - 0.2 / (1 + math.exp(-117.778 * (a - 0.075)))
        assert after - before == pytest.approx(expected)
        place.phi = 0.5


# --- rate invariance (SPEC §2): the same signal at 10 Hz and 50 Hz gives phi within 0.02 ---


def _smoothstep(x: float) -> float:
    x = min(1.0, max(0.0, x))
    return x * x * (3.0 - 2.0 * x)


def _triangle(t: float, amplitude: float, period: float) -> float:
    u = (t / period) % 1.0
    return 4 * amplitude * u - amplitude if u < 0.5 else 3 * amplitude - 4 * amplitude * u


def _c1_signals(t: float) -> dict[str, float]:
    """Blasting angle wobbling +-16 deg every 2 s for a while (dtheta about 3.2 deg per step),
    then the manipulability sagging towards a singularity and recovering."""
    envelope = _smoothstep((t - 3.0) / 3.0) - _smoothstep((t - 12.0) / 3.0)
    return {
        "blasting_angle": 60.0 + envelope * _triangle(t, 16.0, 2.0),
        "manipulability": 0.22
        - 0.12 * _smoothstep((t - 14) / 4)
        + 0.12 * _smoothstep((t - 22) / 4),
        "bm": 1.0,
        "bb": 1.0,
    }


def _run(
    place: FluidPlace, hz: int, signals: Callable[[float], Mapping[str, float]], duration: float
) -> list[float]:
    """phi at every 0.1 s tick of a run stepped at ``hz``."""
    per_tick = hz // 10
    out = []
    for k in range(round(duration * hz) + 1):
        phi = place.step(k / hz, signals(k / hz))
        if k % per_tick == 0:
            out.append(phi)
    return out


@pytest.mark.parametrize("component", ["theta", "w"])
def test_rate_invariance_with_windowed_features(component: str) -> None:
    """C1 theta (bell + dtheta window) and w (logistic + dw window): 10 Hz vs 50 Hz within 0.02."""
    case = load_case_study(CONFIG / "anbot_grit_blasting.yaml")
    p10 = _run(case.fluid_place(component), 10, _c1_signals, 30.0)
    p50 = _run(case.fluid_place(component), 50, _c1_signals, 30.0)
    assert len(p10) == len(p50) == 301
    assert max(abs(a - b) for a, b in zip(p10, p50, strict=True)) < 0.02
    # the run is not trivial: phi moves, and the windowed term is part of why
    place = case.fluid_place(component)
    plain = FluidPlace(component, [t for t in place.terms if t.observation.feature is None])
    without = _run(plain, 10, _c1_signals, 30.0)
    assert min(p10) < 0.8
    assert max(abs(a - b) for a, b in zip(p10, without, strict=True)) > 0.04


def _c4_drift(amplitude: float) -> Callable[[float], dict[str, float]]:
    def signals(t: float) -> dict[str, float]:
        e = amplitude * (_smoothstep((t - 2.0) / 4.0) - _smoothstep((t - 15.0) / 4.0))
        return {"path_error": e, "bm": 1.0, "bb": 1.0}

    return signals


def test_rate_invariance_c4_drift() -> None:
    """C4 path error drifting just past the 0.05 m boundary and back: 10 Hz vs 50 Hz within 0.02."""
    case = load_case_study(CONFIG / "anbot_role_change.yaml")
    p10 = _run(case.fluid_place("a"), 10, _c4_drift(0.06), 40.0)
    p50 = _run(case.fluid_place("a"), 50, _c4_drift(0.06), 40.0)
    assert min(p10) < 0.2
    assert p10[-1] == pytest.approx(1.0)
    assert max(abs(a - b) for a, b in zip(p10, p50, strict=True)) < 0.02


def _c4_step(t: float) -> dict[str, float]:
    """Path error jumping to 0.11 m between ticks and back (a step input)."""
    return {"path_error": 0.11 if 5.03 <= t < 12.07 else 0.0, "bm": 1.0, "bb": 1.0}


@pytest.mark.parametrize("rates", [(10, 50), (10, 20)], ids=["10-50Hz", "10-20Hz"])
@pytest.mark.parametrize("signal", ["drift", "step"])
def test_rate_invariance_c4_full_excursion_within_the_step_bound(
    rates: tuple[int, int], signal: str
) -> None:
    """C4's full 0.2 penalty switching on and off: SPEC §2's bound for step-like penalties,
    |dt_a - dt_b| / 2 * |Delta P| / t_ref per switch, holds at every tick (0.02 before the
    first switch), and the run is step-like (over 0.02 somewhere, so the smooth bound alone
    would not hold between 10 and 50 Hz: this was a strict xfail against 0.02)."""
    case = load_case_study(CONFIG / "anbot_role_change.yaml")
    place = case.fluid_place("a")
    penalty = next(t for t in place.terms if t.kind is TermKind.PENALTY)
    signals = _c4_drift(0.11) if signal == "drift" else _c4_step
    hz_a, hz_b = rates
    pa = _run(case.fluid_place("a"), hz_a, signals, 40.0)
    pb = _run(case.fluid_place("a"), hz_b, signals, 40.0)
    # the penalty's excursion, and the switches begun so far (leaving one end by 5 % of it)
    lo = penalty.shape(0.0)
    hi = penalty.shape(0.11)
    delta_p = hi - lo
    bound = abs(1 / hz_a - 1 / hz_b) / 2 * delta_p / case.t_ref
    switches, state, worst = 0, "lo", 0.0
    for k, (a, b) in enumerate(zip(pa, pb, strict=True)):
        t = k / 10
        # a switch counts from the first fine step it happens in, up to this tick
        for j in range(round((t - 0.1) * hz_b) + 1, round(t * hz_b) + 1):
            p = penalty.shape(signals(j / hz_b)["path_error"])
            near_lo, near_hi = p <= lo + 0.05 * delta_p, p >= hi - 0.05 * delta_p
            if state == "lo" and not near_lo:  # a switch on begins
                state, switches = "rising", switches + 1
            elif state == "hi" and not near_hi:  # a switch off begins
                state, switches = "falling", switches + 1
            if near_hi and state != "falling":
                state = "hi"
            elif near_lo and state != "rising":
                state = "lo"
        diff = abs(a - b)
        allowed = max(0.02, switches * bound)
        assert diff <= allowed + 1e-12, (t, diff, switches, bound)
        worst = max(worst, diff)
    assert switches == 2
    if rates == (10, 50):
        assert worst > 0.02  # step-like: the smooth bound alone is exceeded
    print(
        f"C4 {signal} {hz_a} vs {hz_b} Hz: worst |phi_a - phi_b| = {worst:.4f}, bound per switch"
        f" {bound:.4f} (Delta P {delta_p:.4f})"
    )
