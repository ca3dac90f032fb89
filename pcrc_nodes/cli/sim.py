"""`pcrc sim CELL --scenario NAME`: run a simulated cell (publishes what real drivers do)."""

from __future__ import annotations

import click

from pcrc_nodes.cli.types import RATE
from pcrc_nodes.nodes.common import run_node
from pcrc_nodes.nodes.sim_node import CELLS, SimNode

__all__ = ["sim"]


@click.command(context_settings={"ignore_unknown_options": True})
@click.argument("cell", type=click.Choice(sorted([*CELLS, "jexo"])))
@click.option("--scenario", "-s", required=True, help="Scenario of the cell (e.g. exp2).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--rate", type=RATE, default=1.0, show_default=True, help="x real time.")
@click.option("--namespace", "-n", default="", help="Namespace to publish in (e.g. /anbot).")
@click.option(
    "--exit-when-done/--stay",
    default=False,
    show_default=True,
    help="Exit once the scenario has been played (else stay up, silent, until Ctrl-C).",
)
@click.argument("ros_args", nargs=-1, type=click.UNPROCESSED)
def sim(
    cell: str,
    scenario: str,
    seed: int,
    rate: float,
    namespace: str,
    exit_when_done: bool,
    ros_args: tuple[str, ...],
) -> None:
    """Publish a seeded simulated scenario of CELL with /clock (extra --ros-args pass through);
    when it ends, publishing (also /clock) stops.

    Scenarios: anbot normal, singularity, exp1, exp2; hoist normal, hurried, collision;
    maze expert, novice; jexo guided, disturbance, path_change, mixed (closed loop: it applies
    the guidance the mux forwards on jexo/guidance; an extension beyond the thesis)."""
    args = ["pcrc-jexo-sim", "--ros-args"] if cell == "jexo" else ["pcrc-sim", "--ros-args"]
    if cell != "jexo":
        args += ["-p", f"cell:={cell}"]
    args += [
        "-p",
        f"scenario:={scenario}",
        "-p",
        f"seed:={seed}",
        "-p",
        f"rate:={rate}",
        "-p",
        f"exit_when_done:={str(exit_when_done).lower()}",
    ]
    if namespace:
        args += ["-r", f"__ns:={namespace}"]
    extra = list(ros_args)
    if extra and extra[0] == "--ros-args":
        extra = extra[1:]
    if cell == "jexo":
        from pcrc_nodes.nodes.jexo_sim_node import JexoSimNode

        raise SystemExit(run_node(JexoSimNode, args + extra))
    raise SystemExit(run_node(SimNode, args + extra))
