"""Closed-loop exp2 live, in real processes: the closed-loop cell (extractors, tracker,
aggregator, arbiter with a 2 s dwell, pcrc-mux) and the closed-loop simulator, where the UR-10
moves only by what the mux forwards. The robot takes control in section 1, its planner brings
the nozzle back inside the 0.075 m boundary, control returns to the human; the role changes
and the time under robot control are reported and bounded, and no two changes of the model's
decision come closer than the dwell."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from pcrc_nodes.bags.expect import load_expectations
from pcrc_nodes.bags.live import run_live
from pcrc_nodes.bags.reader import read_bag
from pcrc_nodes.bags.replay import anbot_geometry
from pcrc_nodes.bags.scenarios import BAGS
from pcrc_nodes.core.model.casestudy import load_case_study
from pcrc_nodes.launch.cell import ROOT
from pcrc_nodes.report.commands import command_track, path_error_track

# solo: `make test` runs this file alone, not beside other live tests:
# the closed loop runs at real rate: a starved loop would steer differently
pytestmark = [pytest.mark.dds, pytest.mark.slow, pytest.mark.solo]

DWELL = load_case_study(ROOT / "config" / "anbot_closed_loop.yaml").role_change.min_dwell
#: open-loop exp2's model role changes (its shipped expectations): the share of the same
#: stretch of the run the robot held control there, to do better than
OPEN = load_expectations(BAGS / "anbot_exp2.expect.yaml")


def robot_share(changes: list[tuple[float, str]], t0: float, t1: float, first: str) -> float:
    """Share of [t0, t1] under ROBOT given the decision ``first`` at t0 and later changes."""
    total, last_t, last_a = 0.0, t0, first
    for t, a in changes:
        if t <= t0:
            last_a = a
            continue
        if t >= t1:
            break
        if last_a == "ROBOT":
            total += t - last_t
        last_t, last_a = t, a
    if last_a == "ROBOT":
        total += t1 - last_t
    return total / (t1 - t0)


#: s of the closed loop played: section 1, the first return and a few changes (wall time)
RUN = 24.0


def test_closed_loop_exp2_live(tmp_path: Path) -> None:
    """Live at real time for the first 24 s of the run (a loaded machine keeps up at 1x);
    every wait bounded (readiness by ChainReadiness in run_live)."""
    live = run_live(
        "anbot_closed_loop",
        bag=tmp_path / "bag",
        logs=tmp_path / "logs",
        rate=1.0,
        timeout=120.0,
        sim_parameters={"duration": RUN},
    )
    # the arbiter's own record of its changes (exact tick times; a listener in this busy test
    # process may hear a latched change a few ticks late)
    log = (tmp_path / "logs" / "arbiter.log").read_text()
    changes = [
        (float(t), a, why)
        for a, t, why in re.findall(r"role change -> (HUMAN|ROBOT) at t = ([\d.]+) s \((.*)\)", log)
    ]
    assert changes and changes[0][1] == "HUMAN", changes  # the gate's grant at the switch press
    model = [(t, a) for t, a, why in changes[1:] if why.startswith("model")]
    bag = read_bag(tmp_path / "bag")
    wall, expected = anbot_geometry()
    t_err, err = path_error_track(bag, wall, expected)

    def error_at(t: float) -> float:
        return float(err[max(int(np.searchsorted(t_err, t, side="right")) - 1, 0)])

    def section_at(t: float) -> int:
        poses = bag.driver["nozzle/pose"]
        k = max(int(np.searchsorted(t_err, t, side="right")) - 1, 0)
        from pcrc_nodes.core.observe.blasting import blasting_point, matrix_from_quat_xyzw

        f = poses[k][1]
        b = blasting_point(f["position"], matrix_from_quat_xyzw(f["orientation"])[:, 2], wall)
        assert b is not None
        return expected.nearest(b).section

    # the robot takes control in section 1 ...
    assert model, changes
    t_robot, to = model[0]
    assert to == "ROBOT" and section_at(t_robot) == 1, model[:2]
    assert error_at(t_robot) > 0.05  # the operator had left the error boundary
    # ... its planner brings the nozzle back inside 0.075 m, and control returns to the human
    t_back, to = model[1]
    assert to == "HUMAN"
    led = err[(t_err >= t_robot) & (t_err <= t_back)]
    assert np.nanmin(led) < 0.075
    assert error_at(t_back) < 0.075
    # the mux forwarded the planner while the robot led
    track = command_track(tmp_path / "bag")
    assert track is not None
    planner = [s for s in track.segments if s.source == "planner" and s.t0 >= t_robot]
    assert planner and planner[0].t0 < t_back
    # the dwell: no two changes of the model's decision closer than it (model time)
    gaps = np.diff([t for t, _ in model])
    assert gaps.min() >= DWELL - 1e-6, gaps
    # role changes and robot time: reported and bounded. A fail-safe of the safety gate (a
    # stale input on an overloaded machine, the switch released at the end) latches ROBOT: the
    # model's robot time is measured from the grant at the switch press to the first of them.
    t_grant = changes[0][0]
    trips = [(t, why) for t, a, why in changes[1:] if not why.startswith("model")]
    t_end = trips[0][0] if trips else live.status.t
    share = robot_share(model, t_grant, t_end, "HUMAN")
    open_changes = [(c["t"], c["to"]) for c in OPEN["role_changes"]]
    open_share = robot_share(open_changes, t_grant, t_end, OPEN["initial_authority"])
    span = t_end - t_grant
    print(
        f"closed-loop exp2 live: {len(model)} model role changes (smallest gap"
        f" {gaps.min():.1f} s, dwell {DWELL:g} s); safety gate: {trips or 'none'};"
        f" robot in control by the model {share * span:.1f} s of {span:.1f} s ({share:.0%};"
        f" open-loop exp2 over the same stretch {open_share:.0%}); planner"
        f" commanded {track.totals().get('planner', 0.0):.1f} s; path error"
        f" {error_at(t_robot):.3f} m at the take-over, {error_at(t_back):.3f} m at the return;"
        f" {live.wall_seconds:.0f} s wall"
    )
    assert len(model) <= span / DWELL + 1  # at most one change per dwell, by construction
    assert len(model) <= 24
    assert share < open_share
