"""The thesis's experiment 2 outcome as checkable claims (ch. 5.3.2)."""

from __future__ import annotations

from collections.abc import Sequence

from pcrc_nodes.core.model.control import Authority
from pcrc_nodes.core.model.pipeline import Summary

__all__ = ["EXP2_PATTERN", "exp2_claims"]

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
