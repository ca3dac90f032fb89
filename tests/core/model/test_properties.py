"""Hypothesis properties of SPEC.md's invariants (phi, C in [0, 1]; enabling; critical zero;
monotonicity of the authority in Cthresh)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pcrc_nodes.core.model.casestudy import CaseStudy, load_case_study, parse_case_study
from pcrc_nodes.core.model.confidence import ConfidenceModel
from pcrc_nodes.core.model.control import Authority, ControlParams, ControlValue
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, Observation, Term, TermKind
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot, Shape
from pcrc_nodes.core.model.windows import Feature

CONFIG = Path(__file__).resolve().parents[3] / "config"
CASES = ("anbot_grit_blasting", "smart_hoist", "teleop_maze", "anbot_role_change")
_LOADED: dict[str, CaseStudy] = {n: load_case_study(CONFIG / f"{n}.yaml") for n in CASES}

PROPS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

unit = st.floats(0.0, 1.0)
signal_value = st.floats(-1e3, 1e3, allow_nan=False)
switch = st.sampled_from([0.0, 1.0])


@st.composite
def shapes(draw: st.DrawFn) -> Shape:
    tau = draw(st.floats(0.0, 2.0))
    kind = draw(st.sampled_from(["constant", "logistic", "bell", "one_shot"]))
    if kind == "constant":
        return Constant(tau)
    if kind == "one_shot":
        return OneShot(tau)
    if kind == "logistic":
        return Logistic(tau, draw(st.floats(-10, 10)), draw(st.floats(-100, 100)))
    return Bell(tau, draw(st.floats(-10, 10)), draw(st.sampled_from([2.0, 4.0, 6.0])), 10.0)


@st.composite
def terms(draw: st.DrawFn) -> Term:
    return Term(
        kind=draw(st.sampled_from(list(TermKind))),
        shape=draw(shapes()),
        observation=Observation(
            "x",
            absolute=draw(st.booleans()),
            feature=draw(st.none() | st.sampled_from(list(Feature))),
        ),
        enable=draw(st.sampled_from([(), (Condition.parse("g"),)])),
    )


ticks = st.lists(st.tuples(st.floats(0.005, 0.5), signal_value, switch), min_size=1, max_size=60)


@PROPS
@given(st.lists(terms(), min_size=1, max_size=5), unit, ticks)
def test_phi_stays_in_unit_interval(terms_: list[Term], initial: float, steps: Any) -> None:
    """Whatever the terms and signals, phi stays in [0, 1]."""
    place = FluidPlace("x", terms_, initial=initial)
    t = 0.0
    for dt, x, g in steps:
        t += dt
        phi = place.step(t, {"x": x, "g": g})
        assert 0.0 <= phi <= 1.0


@st.composite
def models(draw: st.DrawFn) -> tuple[ConfidenceModel, list[str]]:
    n_crit = draw(st.integers(0, 3))
    n_weighted = draw(st.integers(0 if n_crit else 1, 4))
    critical = [f"c{i}" for i in range(n_crit)]
    raw = [draw(st.floats(0.01, 1.0)) for _ in range(n_weighted)]
    weights = {f"n{i}": w / sum(raw) for i, w in enumerate(raw)}
    c_min = draw(st.floats(0.0, 1.0 if n_crit else 0.99))
    return ConfidenceModel(critical, weights, c_min), critical + list(weights)


@PROPS
@given(models(), st.data())
def test_confidence_stays_in_unit_interval(model: Any, data: st.DataObject) -> None:
    """C lies in [0, 1] for any valid model and levels in [0, 1]."""
    confidence, names = model
    phi = {n: data.draw(unit) for n in names}
    assert 0.0 <= confidence(phi) <= 1.0 + 1e-12


@PROPS
@given(models(), st.data())
def test_critical_at_zero_forces_zero(model: Any, data: st.DataObject) -> None:
    """Any critical component at 0 forces C = 0."""
    confidence, names = model
    critical = [n for n in names if n.startswith("c")]
    if not critical:
        return
    phi = {n: data.draw(unit) for n in names}
    phi[data.draw(st.sampled_from(critical))] = 0.0
    assert confidence(phi) == 0.0


@PROPS
@given(st.sampled_from(["anbot_grit_blasting", "smart_hoist", "anbot_role_change"]), st.data())
def test_shipped_critical_at_zero_forces_zero(name: str, data: st.DataObject) -> None:
    """In C1, C2 and C4 an empty critical place empties confidence."""
    case = _LOADED[name]
    phi = {n: data.draw(unit) for n in case.components}
    phi[data.draw(st.sampled_from(case.critical))] = 0.0
    assert case.confidence_model()(phi) == 0.0


def _signals(case: CaseStudy, draw: Any) -> dict[str, float]:
    values = {}
    for s in case.signals:
        if s in ("bm", "bb", "impact", "in_environment"):
            values[s] = draw(switch)
        elif s == "section":
            values[s] = draw(st.sampled_from([1.0, 2.0]))
        else:
            values[s] = draw(signal_value)
    return values


@PROPS
@given(st.sampled_from(CASES), st.integers(1, 40), st.data())
def test_shipped_pipelines_stay_in_unit_interval(name: str, n: int, data: st.DataObject) -> None:
    """Every phi and C of every shipped case study stays in [0, 1] on arbitrary input."""
    pipe = Pipeline(_LOADED[name])
    for k in range(n):
        r = pipe.step(k * 0.1, _signals(_LOADED[name], data.draw))
        assert all(0.0 <= v <= 1.0 for v in r.phi.values())
        assert 0.0 <= r.state.C <= 1.0


#: components and the switch that disables them when it is 0
DISABLED = [
    ("anbot_grit_blasting", "bm", ("w", "theta", "p", "F")),
    ("anbot_grit_blasting", "bb", ("theta", "p")),
    ("anbot_role_change", "bm", ("a",)),
    ("anbot_role_change", "bb", ("a",)),
    ("teleop_maze", "in_environment", ("D", "f")),
]


@PROPS
@given(st.sampled_from(DISABLED), st.integers(1, 40), st.data())
def test_disabled_components_never_change(case_switch: Any, n: int, data: st.DataObject) -> None:
    """With their enabling switch at 0, components keep their initial level on any input."""
    name, off, components = case_switch
    case = _LOADED[name]
    pipe = Pipeline(case)
    for k in range(n):
        signals = {**_signals(case, data.draw), off: 0.0}
        r = pipe.step(k * 0.1, signals)
        for c in components:
            assert r.phi[c] == case.components[c].initial


@PROPS
@given(st.integers(1, 40), st.data())
def test_c2_delta_disabled_without_handle_force(n: int, data: st.DataObject) -> None:
    """C2 delta never changes while handle_force <= 1.0."""
    case = _LOADED["smart_hoist"]
    pipe = Pipeline(case)
    for k in range(n):
        signals = {**_signals(case, data.draw), "handle_force": data.draw(st.floats(-1e3, 1.0))}
        assert pipe.step(k * 0.1, signals).phi["delta"] == 1.0


# --- raising Cthresh never turns ROBOT into HUMAN on the same input ---

THRESHOLDS = [0.1, 0.3, 0.45, 0.55, 0.6, 0.7, 0.8, 0.9, 0.95]
threshold_pairs = st.tuples(st.sampled_from(THRESHOLDS), st.sampled_from(THRESHOLDS)).map(sorted)


def _authorities(c_thresh: float, cs: list[float]) -> list[Authority]:
    cv = ControlValue(ControlParams(c_thresh=c_thresh))
    return [cv.update(k * 0.1, c).authority for k, c in enumerate(cs)]


@PROPS
@given(threshold_pairs, st.lists(unit, min_size=1, max_size=80))
def test_higher_threshold_never_hands_back_control(pair: Any, cs: list[float]) -> None:
    """On the same confidence sequence, a tick that is ROBOT at Cthresh is ROBOT at any higher one."""
    low, high = pair
    at_low, at_high = _authorities(low, cs), _authorities(high, cs)
    for a, b in zip(at_low, at_high, strict=True):
        assert not (a is Authority.ROBOT and b is Authority.HUMAN)


def _c4_with_threshold(c_thresh: float) -> CaseStudy:
    data = yaml.safe_load((CONFIG / "anbot_role_change.yaml").read_text(encoding="utf-8"))
    data["role_change"]["c_thresh"] = c_thresh
    return parse_case_study(data)


_C4_AT = {t: _c4_with_threshold(t) for t in THRESHOLDS}


@PROPS
@given(
    threshold_pairs,
    st.lists(st.tuples(st.floats(0.0, 0.2), switch), min_size=1, max_size=80),
)
def test_higher_threshold_never_hands_back_control_c4(pair: Any, steps: Any) -> None:
    """C4 pipeline on the same path errors: raising Cthresh never turns ROBOT into HUMAN."""
    low, high = pair
    p_low, p_high = Pipeline(_C4_AT[low]), Pipeline(_C4_AT[high])
    for k, (e, held) in enumerate(steps):
        signals = {"path_error": e, "bm": 1.0, "bb": held}
        a = p_low.step(k * 0.1, signals).authority
        b = p_high.step(k * 0.1, signals).authority
        assert not (a is Authority.ROBOT and b is Authority.HUMAN)


@PROPS
@given(st.floats(0.01, 0.99).filter(lambda c: abs(c - 0.5) > 1e-3), st.floats(0.0, 1.0))
def test_omega3_sign_follows_threshold(c_thresh: float, c: float) -> None:
    """omega3 is negative below Cthresh and non-negative at or above it."""
    s = ControlValue(ControlParams(c_thresh=c_thresh)).update(0.0, c)
    if c < c_thresh - 1e-9:
        assert s.omega3 < 0
    elif c > c_thresh + 1e-9:
        assert s.omega3 > 0


def test_threshold_comparison_is_not_vacuous() -> None:
    """The same input can be HUMAN at a low threshold and ROBOT at a higher one."""
    cs = [0.65] * 30
    assert _authorities(0.6, cs)[-1] is Authority.HUMAN
    assert _authorities(0.7, cs)[-1] is Authority.ROBOT
