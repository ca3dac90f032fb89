"""The README stays a front door: short, no session narrative, links only into the repository."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")

#: 2026-12-15, 15.12.2026, "December 2026", "Dec 15"
_DATE = re.compile(
    r"\b\d{4}-\d{2}-\d{2}\b|\b\d{1,2}\.\d{1,2}\.\d{4}\b"
    r"|\b(Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|Nov|Dec)[a-z]*\.? \d{1,4}\b"
)
#: 10:13, 09:39:12 (not 127.0.0.1:8765 or a ratio like 1:2)
_CLOCK = re.compile(r"(?<![\d.:])\d{1,2}:\d{2}(:\d{2})?(?![\d:])")
_LOAD = re.compile(r"load average|loadavg|\bload \d|\bUTC\b", re.IGNORECASE)
_LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_readme_is_at_most_250_lines() -> None:
    """The README is a few screens; the manual holds the rest."""
    assert len(README.splitlines()) <= 250


def test_readme_has_no_dates_clock_times_or_load_averages() -> None:
    """Measurements live on docs/benchmarks.md, written by the benchmarks with their date."""
    found = [m.group(0) for p in (_DATE, _CLOCK, _LOAD) for m in p.finditer(README)]
    assert not found, f"session narrative in the README: {found}"


def test_readme_links_stay_inside_the_repository() -> None:
    """Every link is a relative path to a file that exists in the checkout."""
    for target in _LINK.findall(README):
        path = target.split("#", 1)[0]
        assert "://" not in target, f"{target}: the README must not point outside the repository"
        assert not path.startswith(("/", "..")), f"{target}: not inside the repository"
        assert (ROOT / path).exists(), f"{target}: no such file"


def test_the_patterns_catch_what_they_are_for() -> None:
    """The checks above are not vacuous: each pattern flags its kind of narrative."""
    assert _DATE.search("measured 2026-12-15") and _DATE.search("on Dec 15")
    assert _CLOCK.search("run at 10:13 and 09:39:12") and not _CLOCK.search("127.0.0.1:8765")
    assert _LOAD.search("load average 3.7") and _LOAD.search("03:49 UTC")
