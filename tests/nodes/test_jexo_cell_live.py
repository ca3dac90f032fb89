"""The full Jexo cell in real processes (simulator, grip publisher, orientation, reaction,
trackers, aggregator, arbiter, rules + guide, pcrc-mux over DDS), one seeded mixed session with
grip-driver faults late in it: detected events hand control to the human and the mux's stop makes
the exoskeleton transparent within a bounded number of control steps; dead, saturated and
stopped grip frames each put the cell in its safe authority within their budget."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import reaction_from_msg
from pcrc_msgs_py.values import stamp_to_ns
from pcrc_nodes.bags.jexo import start_when_matched
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.supervisor import Supervisor
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector

# solo: `make test` runs this file alone, not beside other live tests:
# the live cell's detections need the CPU the cell was sized for
pytestmark = pytest.mark.solo

#: real time: the cell keeps up on two cores (it ran at 0.5x before, 61 s against 37 s now).
#: The two live allowances below are in model time, so at 1x they are twice the model time
#: they were at 0.5x: the same wall time (60 ms, 0.2 s) for the same DDS hops. Measured at 1x
#: (`pytest -s`, three runs): dead A4 0.57-0.58 s after the fault (0.52 s at 0.5x; bound 0.7),
#: saturated 0.20 s, stopped 0.08 s, no guidance applied after a handover
SEED, DURATION, RATE = 21, 26.0, 1.0
#: (kind, start s, length s, budget s): each fault's A4 budget (dead: the dead-sensor budget;
#: saturated: saturated_s; stop: stale_s), spaced by more than recover_s + resume_settle_s
FAULTS = (("dead", 14.0, 1.5, 0.5), ("saturated", 18.5, 1.5, 0.2), ("stop", 23.0, 1.5, 0.1))
#: Control steps (10 ms model time) the applied F_R may stay on after a handover tick: the DDS
#: hops rules -> mux -> simulator at RATE x real time (6 steps = 60 ms of wall time; 3 at 0.5x).
STEPS_AFTER = 6
#: Model time (s) a fault's verdict may take beyond its budget live: the frame period (20 ms)
#: and the grip publisher's hop (the assist ticks on F_H straight from the driver, frames come
#: one hop later), both in model time at RATE x real time (0.2 s of wall time; 0.1 s at 0.5x).
TRANSPORT_S = 0.2
_NS = 1_000_000_000
_LISTEN = ("jexo/guidance/applied", "handlebar/wrench", "pcrc/authority", "grip/reaction")


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Any]]:
    """One seeded session of the whole cell, started once every writer has matched."""
    cell, path = load_cell("jexo_assist")
    plan = ",".join(f"{k}@{a}:{n}" for k, a, n, _ in FAULTS)
    sim = {
        "scenario": "mixed",
        "seed": SEED,
        "duration": DURATION,
        "rate": RATE,
        "start_paused": True,
        "grip_fault_plan": plan,
    }
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, **sim}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes, "namespace": ""})
    logs = tmp_path_factory.mktemp("jexo_live") / "logs"
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        with collector(env) as col:
            got = {
                t: col.listen(
                    {"pcrc/authority": DiagnosticArray, "grip/reaction": JointState}.get(
                        t, WrenchStamped
                    ),
                    t,
                    qos_profile(topic(t).qos),
                )
                for t in _LISTEN
            }
            got["jexo/sim/injected"] = col.listen(
                JointState, "jexo/sim/injected", qos_profile(topic("jexo/sim/injected").qos)
            )
            sup = Supervisor(cell, path.parent, logs, env=env)
            sup.start()
            try:
                start_when_matched(sup, logs, {*_LISTEN, "jexo/sim/injected"})
                n_steps = round(DURATION / 0.01)
                done = col.spin_until(
                    lambda: len(got["jexo/guidance/applied"]) >= n_steps, DURATION / RATE + 60.0
                )
                assert done, (len(got["jexo/guidance/applied"]), sup.poll(), logs)
                col.spin_until(lambda: False, 1.0)  # the last authority messages
            finally:
                sup.stop()
    return got


def _applied(got: dict[str, list[Any]]) -> tuple[np.ndarray, np.ndarray]:
    w = got["jexo/guidance/applied"]
    t = np.array([stamp_to_ns(m.header.stamp) for m in w])
    on = np.array([abs(m.wrench.force.x) + abs(m.wrench.force.y) > 0 for m in w])
    return t, on


@pytest.mark.dds
@pytest.mark.slow
def test_live_cell_hands_over_on_detected_events(session: dict[str, list[Any]]) -> None:
    """Every A2/A3 handover in pcrc/authority is followed by zero applied guidance within
    STEPS_AFTER steps; the confidence chain decided too (A1 from the arbiter); the live
    detections match the injected events (jexo/sim/injected) but at most one per kind."""
    msgs = [from_diagnostic_array(a) for a in session["pcrc/authority"]]
    first_fault = FAULTS[0][1] * _NS
    handovers = [m.stamp_ns for m in msgs if m.reason.startswith(("A2", "A3"))]
    assert handovers, sorted({m.reason for m in msgs})
    assert any(m.reason.startswith("A1: confidence gives") for m in msgs)
    t_app, on = _applied(session)
    pushes = [
        int(np.count_nonzero(on & (t_app > h + STEPS_AFTER * 10_000_000) & (t_app <= h + _NS)))
        for h in handovers
    ]
    print("handovers", len(handovers), "pushes after", pushes)
    assert max(pushes) == 0, pushes
    truth = [reaction_from_msg(r) for r in session["jexo/sim/injected"]]
    truth = [e for e in truth if e.stamp_ns < first_fault - 1.5 * _NS]
    events = [reaction_from_msg(r) for r in session["grip/reaction"]]
    hit = {"unexpected": 0, "human_initiated": 0}
    n_true = dict.fromkeys(hit, 0)
    for te in truth:
        n_true[te.kind] += 1
        near = [e for e in events if -0.3 * _NS <= e.stamp_ns - te.stamp_ns <= 1.0 * _NS]
        hit[te.kind] += bool(near) and near[0].kind == te.kind
    print("injected", n_true, "detected as injected", hit)
    assert sum(n_true.values()) >= 2
    assert all(hit[k] >= n_true[k] - 1 for k in hit), (hit, n_true)


@pytest.mark.dds
@pytest.mark.slow
@pytest.mark.parametrize(("kind", "start", "length", "budget"), FAULTS)
def test_live_bad_grip_input_goes_safe(
    session: dict[str, list[Any]], kind: str, start: float, length: float, budget: float
) -> None:
    """A4 live: from the fault's start plus its budget (plus TRANSPORT_S) to its end the
    authority is HUMAN by A4 and no guidance is applied; no A2/A3 handover is acted on from
    the fault's start until recover_s after it."""
    msgs = [from_diagnostic_array(a) for a in session["pcrc/authority"]]
    a, b = round((start + budget + TRANSPORT_S) * _NS), round((start + length) * _NS)
    first = next(m.stamp_ns for m in msgs if m.stamp_ns >= start * _NS and m.reason[:2] == "A4")
    print(f"{kind}: A4 {(first - start * _NS) / _NS:.3f} s after the fault (budget {budget} s)")
    inside = [m for m in msgs if a <= m.stamp_ns < b]
    assert inside and all(m.authority == "HUMAN" and m.reason.startswith("A4") for m in inside)
    t_app, on = _applied(session)
    late = on & (t_app >= a + STEPS_AFTER * 10_000_000) & (t_app < b)
    assert not late.any(), kind
    after = [
        m
        for m in msgs
        if start * _NS <= m.stamp_ns < b + 2 * _NS and m.reason.startswith(("A2", "A3"))
    ]
    assert after == [], kind


def test_fault_windows_fit_the_session() -> None:
    """The faults are apart by more than the recovery time and end before the session does."""
    ends = [a + n for _, a, n, _ in FAULTS]
    starts = [a for _, a, _, _ in FAULTS]
    assert all(s - e >= 2.5 for e, s in zip(ends, starts[1:], strict=False))
    assert ends[-1] < DURATION
