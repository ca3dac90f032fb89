"""A generated C4 study on disk: signal CSVs of operators of different skill, labels made by a
known "true" parameter set, a search space and the truth beside them (`pcrc fit-study`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pcrc_nodes.core.fit.chain import run_chain
from pcrc_nodes.core.fit.space import apply
from pcrc_nodes.core.model.casestudy import CaseStudy
from pcrc_nodes.core.sim.anbot_study import operators, simulate_session
from pcrc_nodes.errors import InputError
from pcrc_nodes.fit.sessions import extract

__all__ = ["TRUE_PARAMETERS", "write_study"]

#: the hidden parameter set the generated labels come from (the shipped C4 has 0.7 and 0.05)
TRUE_PARAMETERS: Mapping[str, float] = {
    "role_change.c_thresh": 0.78,
    "components.a.penalties[0].zero_at": 0.04,
}

_SPACE = """\
# Search space of the generated C4 study (docs/guides/fit.md): the threshold and one boundary.
parameters:
  role_change.c_thresh: {low: 0.55, high: 0.92}
  components.a.penalties[0].zero_at: {low: 0.02, high: 0.08}
"""


def _intervals(t: np.ndarray, robot: np.ndarray) -> list[list[float]]:
    out: list[list[float]] = []
    start: float | None = None
    for tt, r in zip(t.tolist(), robot.tolist(), strict=True):
        if r and start is None:
            start = tt
        elif not r and start is not None:
            out.append([round(start, 6), round(tt, 6)])
            start = None
    if start is not None:
        out.append([round(start, 6), round(float(t[-1]) + 0.05, 6)])  # end exclusive
    return out


def write_study(
    out: Path,
    case: CaseStudy,
    n_operators: int = 4,
    per_operator: int = 2,
    duration: float = 90.0,
    rate: float = 20.0,
    seed: int = 0,
    truth: Mapping[str, float] = TRUE_PARAMETERS,
) -> int:
    """Write the study into ``out`` (sessions/, labels.yaml, space.yaml, truth.yaml); returns
    the number of sessions. Refuses a non-empty ``out``."""
    if out.exists() and any(out.iterdir()):
        raise InputError(f"{out}: not empty; choose a new directory for the study")
    true_case = apply(case, truth, "<truth>")
    sessions = out / "sessions"
    sessions.mkdir(parents=True, exist_ok=True)
    labels = [
        "# Labels of the generated C4 study: the robot-control intervals the hidden true",
        "# parameters (truth.yaml) give on each session (docs/guides/fit.md).",
        "tolerance: 1.0",
        "sessions:",
    ]
    count = 0
    for op in operators(n_operators, seed):
        for j in range(per_operator):
            s = simulate_session(op, seed * 100_003 + count, duration, rate)
            f = sessions / f"{op.name}_s{j + 1:02d}.csv"
            rows = np.column_stack([s.t, s.path_error, s.bm, s.bb])
            np.savetxt(
                f,
                rows,
                fmt=["%.3f", "%.5f", "%.0f", "%.0f"],
                delimiter=",",
                header="t,path_error,bm,bb",
                comments="",
            )
            sig = extract(f, true_case)
            r = run_chain(true_case, sig)
            iv = ", ".join(f"[{a:g}, {b:g}]" for a, b in _intervals(sig.times, r.robot))
            labels += [
                f"  - session: sessions/{f.name}",
                f"    subject: {op.name}      # skill {op.skill:g}",
                f"    robot: [{iv}]",
            ]
            count += 1
    (out / "labels.yaml").write_text("\n".join(labels) + "\n", encoding="utf-8")
    (out / "space.yaml").write_text(_SPACE, encoding="utf-8")
    (out / "truth.yaml").write_text(
        "# the hidden parameters the labels were made with\n"
        + "".join(f"{k}: {v!r}\n" for k, v in truth.items()),
        encoding="utf-8",
    )
    return count
