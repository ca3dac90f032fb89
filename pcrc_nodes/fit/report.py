"""The report of a fit: an HTML page with PNGs (optimisation history, parameter importances,
each session's labelled, fitted and original authority on one time axis) and the
cross-validation table."""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pcrc_nodes.core.fit.chain import ChainResult
from pcrc_nodes.core.fit.labels import Timeline

__all__ = ["CvRow", "SessionView", "write_report"]

#: at most this many session figures (the table lists every session)
MAX_SESSION_FIGURES = 24


@dataclass(frozen=True, slots=True)
class CvRow:
    """One fold: held-out subjects, training and held-out agreement of the fold's best, and
    held-out agreement of the original parameters."""

    fold: str
    held_out: tuple[str, ...]
    train: float
    test: float
    original_test: float
    params: Mapping[str, float]


@dataclass(frozen=True, slots=True)
class SessionView:
    """One session's chains under the fitted and the original parameters."""

    label: Timeline
    fitted: ChainResult
    original: ChainResult
    fitted_score: float
    original_score: float


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _history(study: Any, out: Path) -> None:
    plt = _plt()
    vals = [(t.number, t.value) for t in study.trials if t.value is not None]
    fig, ax = plt.subplots(figsize=(7, 3.2))
    if vals:
        n, v = np.array(vals).T
        ax.plot(n, v, ".", color="0.5", label="trial")
        ax.plot(n, np.maximum.accumulate(v), "-", color="C0", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("agreement")
    ax.legend(loc="lower right")
    ax.set_title("optimisation history")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def _importances(study: Any, out: Path) -> dict[str, float]:
    import optuna

    plt = _plt()
    try:
        imp = optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.FanovaImportanceEvaluator(seed=0)
        )
    except (ValueError, RuntimeError):
        imp = {}
    fig, ax = plt.subplots(figsize=(7, 0.6 + 0.45 * max(1, len(imp))))
    names = list(imp)[::-1]
    ax.barh(names, [imp[n] for n in names], color="C1")
    ax.set_xlabel("importance (fANOVA)")
    ax.set_title("parameter importances")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return dict(imp)


def _session(view: SessionView, out: Path) -> None:
    plt = _plt()
    t = view.fitted.t
    fig, (ax, axc) = plt.subplots(2, 1, figsize=(8, 3.6), sharex=True)
    lab = view.label.robot_at(t)
    ax.step(t, lab + 2.2, where="post", color="k", label="labelled")
    ax.step(t, view.fitted.robot + 1.1, where="post", color="C0", label="fitted")
    ax.step(t, view.original.robot + 0.0, where="post", color="C3", label="original")
    ax.set_yticks([0.5, 1.6, 2.7], ["original", "fitted", "labelled"])
    ax.set_title(
        f"{view.label.path.name} ({view.label.subject}): robot in control (high);"
        f" agreement fitted {view.fitted_score:.3f}, original {view.original_score:.3f}",
        fontsize=9,
    )
    axc.plot(t, view.fitted.C, color="C0", label="C fitted")
    axc.plot(t, view.original.C, color="C3", lw=0.8, label="C original")
    axc.set_ylabel("C")
    axc.set_xlabel("t (s)")
    axc.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def write_report(
    out: Path,
    *,
    title: str,
    study: Any,
    fitted: Mapping[str, float],
    original: Mapping[str, float] | None,
    cv: Sequence[CvRow],
    sessions: Sequence[SessionView],
    notes: Sequence[str] = (),
) -> Path:
    """Write ``out``/index.html and its PNGs; returns the page."""
    out.mkdir(parents=True, exist_ok=True)
    _history(study, out / "history.png")
    imp = _importances(study, out / "importances.png")
    e = html.escape
    parts = [
        "<!doctype html><meta charset='utf-8'>",
        f"<title>{e(title)}</title><h1>{e(title)}</h1>",
        *(f"<p>{e(n)}</p>" for n in notes),
        "<h2>Fitted parameters</h2><table border=1 cellpadding=3>",
        "<tr><th>parameter</th><th>original</th><th>fitted</th><th>importance</th></tr>",
    ]
    for k, v in fitted.items():
        o = "" if original is None or k not in original else f"{original[k]:.6g}"
        parts.append(
            f"<tr><td>{e(k)}</td><td>{o}</td><td>{v:.6g}</td><td>{imp.get(k, 0.0):.3f}</td></tr>"
        )
    parts.append("</table>")
    if cv:
        parts += [
            "<h2>Cross-validation by subject</h2><table border=1 cellpadding=3>",
            "<tr><th>fold</th><th>held-out subjects</th><th>training agreement</th>"
            "<th>held-out agreement</th><th>held-out, original</th></tr>",
        ]
        for r in cv:
            parts.append(
                f"<tr><td>{e(r.fold)}</td><td>{e(', '.join(r.held_out))}</td>"
                f"<td>{r.train:.4f}</td><td>{r.test:.4f}</td><td>{r.original_test:.4f}</td></tr>"
            )
        parts.append(
            f"<tr><th colspan=2>mean</th><td>{np.mean([r.train for r in cv]):.4f}</td>"
            f"<td>{np.mean([r.test for r in cv]):.4f}</td>"
            f"<td>{np.mean([r.original_test for r in cv]):.4f}</td></tr></table>"
        )
    parts += [
        "<h2>Optimisation</h2><img src='history.png'><img src='importances.png'>",
        "<h2>Sessions</h2><table border=1 cellpadding=3><tr><th>session</th><th>subject</th>"
        "<th>agreement, fitted</th><th>agreement, original</th></tr>",
    ]
    for s in sessions:
        parts.append(
            f"<tr><td>{e(s.label.path.name)}</td><td>{e(s.label.subject)}</td>"
            f"<td>{s.fitted_score:.4f}</td><td>{s.original_score:.4f}</td></tr>"
        )
    parts.append("</table>")
    for i, s in enumerate(sessions[:MAX_SESSION_FIGURES]):
        name = f"session_{i + 1:03d}.png"
        _session(s, out / name)
        parts.append(f"<div><img src='{name}'></div>")
    page = out / "index.html"
    page.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return page
