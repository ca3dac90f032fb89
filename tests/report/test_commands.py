"""Who commanded the robot, from the shipped closed-loop bag: every forwarded command belongs
to the source whose role held authority, the stretches alternate with the role changes, and
the report shows them with the path error the robot then made."""

from __future__ import annotations

import bisect
import itertools
from pathlib import Path

import numpy as np

from pcrc_nodes.bags.scenarios import BAGS
from pcrc_nodes.report.build import build_report
from pcrc_nodes.report.commands import command_track

BAG = BAGS / "anbot_closed_loop"
ROLE = {"operator": "HUMAN", "planner": "ROBOT"}


def _authority(bag: Path) -> tuple[list[float], list[str]]:
    """Recorded authority messages by the recorder's receive time (sim time): when the mux
    could have heard them, unlike their stamps (the tick they decide)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    out: list[tuple[float, str]] = []
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic.endswith("/pcrc/authority")]
        for conn, t, raw in reader.messages(connections=conns):
            out.append((t / 1e9, reader.deserialize(raw, conn.msgtype).status[0].message))
    return [t for t, _ in out], [a for _, a in out]


def test_every_stretch_lies_under_its_roles_authority() -> None:
    """Each stretch of forwarded commands from a source (longer than the 0.2 s switch hold) is
    under that source's role: at its middle the last authority message the recorder heard gives
    the role control (the recorder's receive times bunch by up to ~0.2 s on a loaded machine,
    so single messages near a switch are not judged here; the mux's own tests do that)."""
    track = command_track(BAG)
    assert track is not None
    times, auth = _authority(BAG)
    judged = 0
    for seg in track.segments:
        if seg.source not in ROLE or seg.duration < 0.5:
            continue
        k = bisect.bisect_right(times, 0.5 * (seg.t0 + seg.t1)) - 1
        assert auth[k] == ROLE[seg.source], f"{seg} under {auth[k]}"
        judged += 1
    assert judged >= 10
    assert "unknown" not in track.sources  # nothing but the candidates and stops came out


def test_stretches_follow_the_role_changes() -> None:
    """Operator and planner stretches switch as often as the expectations' role changes, each
    change to ROBOT starts a planner stretch within 1 s (0.2 s switch hold + hops), and the
    planner commanded for about the robot time of the expectations."""
    import yaml

    expected = yaml.safe_load((BAGS / "anbot_closed_loop.expect.yaml").read_text())
    track = command_track(BAG)
    assert track is not None
    moving = [s for s in track.segments if s.source in ROLE and s.duration > 0.5]
    # a stop may interrupt a source's stretch (a late message under load), so count switches
    switches = sum(a.source != b.source for a, b in itertools.pairwise(moving))
    assert switches == len(expected["role_changes"])
    starts = np.array([s.t0 for s in moving if s.source == "planner"])
    for change in (c for c in expected["role_changes"] if c["to"] == "ROBOT"):
        gap = np.abs(starts - change["t"]).min()
        assert gap < 1.0, f"no planner stretch near the change to ROBOT at {change['t']}"
    planner = track.totals()["planner"]
    assert planner > 0.8 * expected["robot_time"]


def test_report_shows_who_commanded(tmp_path: Path) -> None:
    """The report of the closed-loop bag has the commands figure and the table."""
    rep = build_report(BAG, tmp_path)
    assert (tmp_path / "commands.png").stat().st_size > 10_000
    assert rep.commands is not None
    page = rep.index.read_text()
    assert "Who commanded the robot" in page and "planner" in page
