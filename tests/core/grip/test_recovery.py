"""Injected -> recovered: the detector's per-event errors against the simulator's ground truth,
and a sweep in which the recovered lead/lag moves with the injected one."""

from __future__ import annotations

import numpy as np
import pytest

from pcrc_nodes.core.grip.reaction import (
    detect,
    recover,
    score,
    summarise_recovery,
    sweep,
)
from pcrc_nodes.core.jexo.events import EventKind
from pcrc_nodes.core.jexo.params import PRESETS, preset
from pcrc_nodes.core.jexo.plant import simulate


def test_thesis_preset_is_named_and_recorded_in_the_truth() -> None:
    """The injected values are a named preset; each true event carries its injected onsets."""
    p = preset("thesis")
    assert PRESETS["thesis"] is p and p.unexpected_pct[0] == 737.63 and p.human_pct[0] == 443.02
    with pytest.raises(ValueError, match="known presets"):
        preset("people")
    s = simulate(1, duration=20.0)
    for e in s.events:
        if e.kind is EventKind.UNEXPECTED:
            assert e.t < e.t_grip < e.t_force  # reflex, then the corrective push
        else:
            assert e.t == e.t_force < e.t_grip  # the push starts the switch; the grip follows


def test_per_event_errors_against_the_injected_truth() -> None:
    """Every correctly classified event gets its errors; each within 150 ms of the injected lead."""
    s = simulate(2, duration=30.0)
    found = detect(s.t_grip, s.f_g, s.t, s.f_h)
    rows = recover(found, s.events)
    assert len(rows) == score(found, s.events).correct >= len(s.events) - 1
    for r in rows:
        assert r.lead_error_s is not None and abs(r.lead_error_s) < 0.15
        assert abs(r.grip_onset_error_s) < 0.15
        assert r.recovered_pct > 100.0  # a large increase was found ...
        assert r.pct_error == pytest.approx(r.recovered_pct - r.injected_pct)  # ... and scored
    summ = summarise_recovery(rows)
    assert {x.kind for x in summ} == {e.kind for e in s.events}


def test_sweep_recovered_lead_follows_injected_lead() -> None:
    """Injecting a 300 ms grip lead instead of 100 ms moves the recovered lead by about 200 ms."""
    base = preset("thesis")
    settings = [base._replace(voluntary_s=(base.reflex_s[0] + lead, 0.01)) for lead in (0.1, 0.3)]
    rows = sweep(settings, seeds=[4], duration=25.0)
    lead = [
        next(r for r in row.summaries if r.kind is EventKind.UNEXPECTED).recovered_lead_ms
        for row in rows
    ]
    injected = [
        next(r for r in row.summaries if r.kind is EventKind.UNEXPECTED).injected_lead_ms
        for row in rows
    ]
    assert injected[1] - injected[0] == pytest.approx(200.0, abs=30.0)
    assert lead[1] - lead[0] == pytest.approx(injected[1] - injected[0], abs=60.0)
    assert np.all(np.array(lead) > 0)  # the grip still leads: the kind is recovered
