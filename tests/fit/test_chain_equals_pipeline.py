"""The vectorised chain over cached signals equals the tick-by-tick Pipeline on the shipped bags."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.bags.expect import load_expectations
from pcrc_nodes.core.fit.chain import run_chain
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import Pipeline
from pcrc_nodes.fit.sessions import cached_signals, extract

ROOT = Path(__file__).resolve().parents[2]
BAGS = sorted(p for p in (ROOT / "bags").iterdir() if p.is_dir() and not p.name.startswith("jexo"))

#: numpy sums windows pairwise and math.fsum exactly; the difference is rounding, far below this
TOL = 1e-12


@pytest.mark.parametrize("bag", BAGS, ids=lambda p: p.name)
def test_chain_equals_pipeline_on_shipped_bag(bag: Path) -> None:
    """phi, C, the control terms and the authority equal Pipeline.step tick by tick."""
    expect = load_expectations(bag.parent / f"{bag.name}.expect.yaml")
    case = load_case_study(ROOT / str(expect["case_study"]))
    sig = extract(bag, case)
    pipe = Pipeline(case)
    rows = [{n: float(v[i]) for n, v in sig.values.items()} for i in range(len(sig))]
    ref = [pipe.step(float(t), r) for t, r in zip(sig.times, rows, strict=True)]
    got = run_chain(case, sig)
    for name in case.components:
        np.testing.assert_allclose(got.phi[name], [r.phi[name] for r in ref], rtol=0, atol=TOL)
    for field in ("C", "C_bar", "C_dot_bar", "C_ddot_bar", "omega1", "omega2", "omega3"):
        want = [getattr(r.state, field) for r in ref]
        np.testing.assert_allclose(getattr(got, field), want, rtol=TOL, atol=TOL, err_msg=field)
    np.testing.assert_allclose(got.Omega, [r.state.Omega for r in ref], rtol=TOL, atol=1e-10)
    assert got.robot.tolist() == [r.authority is Authority.ROBOT for r in ref]


def test_dwell_and_windows_on_a_csv(tmp_path: Path) -> None:
    """A CSV session with a minimum dwell and windowed features (C1) agrees tick by tick too."""
    rng = np.random.default_rng(3)
    case = load_case_study(ROOT / "config" / "anbot_grit_blasting.yaml")
    data = case.model_dump()
    data["role_change"]["min_dwell"] = 1.5
    case = type(case).model_validate(data)
    n = 900
    t = np.cumsum(rng.uniform(0.02, 0.06, n))
    cols = {
        "manipulability": 0.2 + 0.09 * np.sin(t / 2) + rng.normal(0, 0.002, n),
        "force": 40 + 30 * np.sin(t / 3) + rng.normal(0, 3, n),
        "blasting_angle": 60 + 25 * np.sin(t / 5) + rng.normal(0, 0.3, n),
        "path_variation": np.abs(rng.normal(30, 20, n)),
        "bm": (np.sin(t / 7) > -0.8).astype(float),
        "bb": (np.sin(t / 4) > -0.6).astype(float),
    }
    f = tmp_path / "s.csv"
    header = ["t", *cols]
    lines = [",".join(header)] + [
        ",".join(f"{v:.9g}" for v in (t[i], *(c[i] for c in cols.values()))) for i in range(n)
    ]
    f.write_text("\n".join(lines) + "\n", encoding="utf-8")
    sig = cached_signals(f, case, tmp_path / "cache")
    again = cached_signals(f, case, tmp_path / "cache")
    assert np.array_equal(sig.times, again.times)
    pipe = Pipeline(case)
    ref = [
        pipe.step(float(tt), {k: float(v[i]) for k, v in sig.values.items()})
        for i, tt in enumerate(sig.times)
    ]
    got = run_chain(case, again)
    for name in case.components:
        np.testing.assert_allclose(got.phi[name], [r.phi[name] for r in ref], rtol=0, atol=TOL)
    np.testing.assert_allclose(got.C, [r.state.C for r in ref], rtol=0, atol=TOL)
    np.testing.assert_allclose(got.Omega, [r.state.Omega for r in ref], rtol=0, atol=1e-10)
    assert got.robot.tolist() == [r.authority is Authority.ROBOT for r in ref]
    assert sum(got.robot[1:] != got.robot[:-1]) >= 2  # role changes, so the dwell decides
    assert all(got.phi[n].min() < 1.0 for n in case.components)  # every place flowed
