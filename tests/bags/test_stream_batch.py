"""The ANBOT, hoist and maze replay extracts each stream at once where it can
(``Extractors.run_streams``: the nozzle poses' geometry with numpy) and gives the per-sample
extraction's signal samples (``Extractors.run``, the reference), to the last bit, on every
shipped bag."""

from __future__ import annotations

import pytest

from pcrc_nodes.bags.reader import read_bag
from pcrc_nodes.bags.replay import extractors_for
from pcrc_nodes.bags.scenarios import BAGS, case_for, shipped_keys


@pytest.mark.parametrize("held", [True, False])
def test_run_streams_gives_runs_samples_on_every_shipped_bag(held: bool) -> None:
    """Extractors.run_streams (the nozzle poses at once) gives Extractors.run's signal samples,
    in order, floats to the last bit, on every shipped non-Jexo bag, held samples or all."""
    for key in shipped_keys():
        if key.startswith("jexo"):
            continue
        step = round(case_for(key).role_change.t_step * 1e9)
        bag = read_bag(BAGS / key, outputs=False)
        ref, signals = extractors_for(bag, step)
        fast, _ = extractors_for(bag, step)
        held_ns = step if held else None
        want = list(ref.run(bag.driver_samples(signals=signals, held_ns=held_ns)))
        got = list(fast.run_streams(bag.driver_streams(signals=signals, held_ns=held_ns)))
        assert [(s, n, repr(v), type(s), type(v)) for s, n, v in got] == [
            (s, n, repr(v), type(s), type(v)) for s, n, v in want
        ], key
