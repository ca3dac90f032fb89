"""The thesis's experiment 2 outcome as checkable claims (ch. 5.3.2)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import Summary

__all__ = ["EXP2_PATTERN", "closed_loop_claims", "exp2_claims"]

#: (authority taken, section where it happens), in order
EXP2_PATTERN = (
    (Authority.ROBOT, 1),
    (Authority.HUMAN, 3),
    (Authority.ROBOT, 4),
    (Authority.HUMAN, 4),
)


def exp2_claims(summary: Summary, sections: Sequence[int]) -> list[tuple[str, bool]]:
    """Each claim of the thesis about experiment 2 and whether this run shows it;
    ``sections[k]`` is the section of the blasting point at the k-th role change."""
    got = [(c.to, s) for c, s in zip(summary.changes, sections, strict=True)]
    words = (
        "robot takes control in section 1",
        "control returns to the human in section 3",
        "robot takes control again in section 4",
        "control returns before the end",
    )
    claims = [
        (w, k < len(got) and got[k] == e)
        for k, (w, e) in enumerate(zip(words, EXP2_PATTERN, strict=True))
    ]
    claims.append(("no other role change", len(got) == len(EXP2_PATTERN)))
    return claims


def closed_loop_claims(
    summary: Summary,
    sections: Sequence[int],
    errors: Sequence[tuple[float, float]],
    planner_starts: Sequence[float],
    dwell: float,
    open_loop_share: float,
) -> list[tuple[str, bool]]:
    """What the closed-loop exp2 run must show: the take-over in section 1, the planner
    commanding and bringing the nozzle back inside the 0.075 m boundary, control back to the
    human, the dwell kept, and the robot holding control for a smaller share of the run than in
    the open loop. ``sections[k]`` is the blasting point's section at the k-th role change,
    ``errors`` (t, path error) along the run, ``planner_starts`` when planner stretches began."""
    ch = summary.changes
    first = ch[0] if ch else None
    back = ch[1] if len(ch) > 1 else None
    led = [e for t, e in errors if first and back and first.t <= t <= back.t]
    gaps = [b.t - a.t for a, b in itertools.pairwise(ch)]
    span = summary.duration
    return [
        (
            "robot takes control in section 1",
            first is not None and first.to is Authority.ROBOT and sections[0] == 1,
        ),
        (
            "its planner commands the robot while it holds control",
            first is not None
            and back is not None
            and any(first.t <= t < back.t for t in planner_starts),
        ),
        ("the planner brings the nozzle back inside 0.075 m", bool(led) and min(led) < 0.075),
        ("control returns to the human", back is not None and back.to is Authority.HUMAN),
        (
            f"no two role changes closer than the {dwell:g} s dwell",
            min(gaps, default=dwell) >= dwell - 1e-6,
        ),
        (
            f"robot in control {summary.robot_time / span:.0%} of the run"
            f" (open-loop exp2 {open_loop_share:.0%})",
            span > 0 and summary.robot_time / span < open_loop_share,
        ),
    ]
