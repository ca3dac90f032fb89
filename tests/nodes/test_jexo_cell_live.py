"""The Jexo cell in real processes (simulator, rules + guide, pcrc-mux over DDS): a seeded
mixed session; detected events hand control to the human and the mux's stop makes the
exoskeleton transparent within a bounded number of control steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from pcrc_msgs_py.authority import from_diagnostic_array
from pcrc_msgs_py.contract import qos_profile, topic
from pcrc_msgs_py.grip import reaction_from_msg
from pcrc_msgs_py.values import stamp_to_ns
from pcrc_nodes.core.grip.jexo import EventKind
from pcrc_nodes.core.sim.jexo import JexoSim
from pcrc_nodes.launch.cell import load_cell
from pcrc_nodes.launch.supervisor import Supervisor
from tests.helpers.dds import claim_domain, subprocess_env
from tests.nodes.graph import collector

SEED, DURATION, RATE = 21, 20.0, 1.0
#: Control steps (10 ms model time) the applied F_R may stay on after the handover tick: the
#: rules' one tick plus the DDS hops rules -> mux -> simulator at RATE x real time.
STEPS_AFTER = 3


@pytest.mark.dds
@pytest.mark.slow
def test_live_cell_hands_over_on_detected_events(tmp_path: Path) -> None:
    """Every handover (A2/A3 in pcrc/authority) is followed by zero applied guidance within
    STEPS_AFTER steps; detections match the injected events of the seeded session."""
    import os

    cell, path = load_cell("jexo_assist")
    nodes = [
        n.model_copy(
            update={
                "parameters": {
                    **n.parameters,
                    "scenario": "mixed",
                    "seed": SEED,
                    "duration": DURATION,
                    "rate": RATE,
                    "min_subscribers": 2,
                    "wait_for_guidance": True,
                }
            }
        )
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes, "namespace": ""})
    truth = JexoSim("mixed", SEED, DURATION).events
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        with collector(env) as col:
            applied = col.listen(
                WrenchStamped,
                "jexo/guidance/applied",
                qos_profile(topic("jexo/guidance/applied").qos),
            )
            wrench = col.listen(
                WrenchStamped, "handlebar/wrench", qos_profile(topic("handlebar/wrench").qos)
            )
            auth = col.listen(
                DiagnosticArray, "pcrc/authority", qos_profile(topic("pcrc/authority").qos)
            )
            react = col.listen(JointState, "grip/reaction", qos_profile(topic("grip/reaction").qos))
            sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
            sup.start()
            try:
                n_steps = round(DURATION / 0.01)
                done = col.spin_until(
                    lambda: min(len(applied), len(wrench)) >= n_steps, DURATION / RATE + 60.0
                )
                assert done, (len(applied), len(wrench), sup.poll())
            finally:
                sup.stop()
    msgs = [from_diagnostic_array(a) for a in auth]
    handovers = [m.stamp_ns for m in msgs if m.reason.startswith(("A2", "A3"))]
    t_app = np.array([stamp_to_ns(w.header.stamp) for w in applied])
    on = np.array([abs(w.wrench.force.x) + abs(w.wrench.force.y) > 0 for w in applied])
    assert handovers, [m.reason for m in msgs[-5:]]
    pushes = []
    for h in handovers:
        after = (t_app > h) & (t_app <= h + 1_000_000_000)  # within the hold
        pushes.append(int(np.count_nonzero(on & after)))
    print("handovers", [m.reason for m in msgs if m.stamp_ns in handovers], "pushes", pushes)
    assert max(pushes) <= STEPS_AFTER, pushes
    events = [reaction_from_msg(r) for r in react]
    kinds = {EventKind.UNEXPECTED.value: 0, EventKind.HUMAN.value: 0}
    for te in truth:
        hit = [e for e in events if -0.3 <= e.stamp_ns * 1e-9 - te.t_grip <= 0.8]
        if hit and hit[0].kind == te.kind.value:
            kinds[te.kind.value] += 1
    n_true = {k: sum(1 for te in truth if te.kind.value == k) for k in kinds}
    assert all(kinds[k] >= n_true[k] - 1 for k in kinds), (kinds, n_true)


@pytest.mark.dds
@pytest.mark.slow
def test_live_dead_grip_sensor_goes_safe_and_stays(tmp_path: Path) -> None:
    """A4 live: the simulated driver sends all-zero frames from 6 s; within the dead-sensor
    budget (0.5 s) plus 3 steps the authority is HUMAN and the applied F_R zero to the end,
    and no A2/A3 handover follows."""
    import os

    fault_at, duration, budget = 6.0, 12.0, 0.5
    cell, path = load_cell("jexo_assist")
    extra = {
        "scenario": "mixed",
        "seed": SEED,
        "duration": duration,
        "rate": 1.0,
        "min_subscribers": 2,
        "wait_for_guidance": True,
        "grip_fault": "dead",
        "grip_fault_at": fault_at,
    }
    nodes = [
        n.model_copy(update={"parameters": {**n.parameters, **extra}})
        if n.name == "jexo_simulator"
        else n
        for n in cell.nodes
    ]
    cell = cell.model_copy(update={"nodes": nodes, "namespace": ""})
    with claim_domain() as domain:
        env = subprocess_env(domain, dict(os.environ))
        with collector(env) as col:
            applied = col.listen(
                WrenchStamped,
                "jexo/guidance/applied",
                qos_profile(topic("jexo/guidance/applied").qos),
            )
            col.listen(
                WrenchStamped, "handlebar/wrench", qos_profile(topic("handlebar/wrench").qos)
            )
            auth = col.listen(
                DiagnosticArray, "pcrc/authority", qos_profile(topic("pcrc/authority").qos)
            )
            sup = Supervisor(cell, path.parent, tmp_path / "logs", env=env)
            sup.start()
            try:
                n_steps = round(duration / 0.01)
                assert col.spin_until(lambda: len(applied) >= n_steps, duration + 60.0), sup.poll()
            finally:
                sup.stop()
    safe_from = round((fault_at + budget + 0.03) * 1e9)
    msgs = [from_diagnostic_array(a) for a in auth]
    assert any(m.authority == "ROBOT" for m in msgs if m.stamp_ns < fault_at * 1e9)
    late = [m for m in msgs if m.stamp_ns >= safe_from]
    assert late and all(m.authority == "HUMAN" and m.reason.startswith("A4") for m in late)
    on = [
        w
        for w in applied
        if stamp_to_ns(w.header.stamp) >= safe_from + 30_000_000
        and abs(w.wrench.force.x) + abs(w.wrench.force.y) > 0
    ]
    assert on == []
