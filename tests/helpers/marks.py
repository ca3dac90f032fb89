"""Marks that say how `make test` schedules a live test.

``solo`` (registered in pyproject.toml): the test runs in the solo phase, apart from the other
live tests, two at a time. :data:`NEEDS_CPU` adds it to the phase's CPU lane: the tests that need
the CPU a cell was sized for (a cell at real rate, many cells at once) share one xdist group, so
they run one after another in one worker, and only a solo test that measures a bound on the wall
clock (which mostly waits) runs beside one of them."""

from __future__ import annotations

import pytest

__all__ = ["NEEDS_CPU"]

#: solo, and never beside another test that needs the CPU
NEEDS_CPU = [pytest.mark.solo, pytest.mark.xdist_group("solo-cpu")]
