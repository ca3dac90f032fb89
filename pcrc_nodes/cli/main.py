"""`pcrc`: the command-line entry point. Subcommand groups live in their own modules and are
imported only when used, so `pcrc evaluate` does not pay for rclpy."""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
from typing import Any

import click

from pcrc_nodes import __version__
from pcrc_nodes.errors import PcrcError

__all__ = ["main"]

#: name -> (module, attribute, one-line help). Each module holds one click command or group.
_COMMANDS: dict[str, tuple[str, str, str]] = {
    "evaluate": (
        "pcrc_nodes.cli.evaluate",
        "evaluate",
        "Offline what-if evaluation of logged data.",
    ),
    "orientation": (
        "pcrc_nodes.cli.orientation",
        "orientation",
        "Train/evaluate hand-orientation classifiers.",
    ),
    "topic": ("pcrc_nodes.cli.topic", "topic", "List, echo and measure topics (like ros2 topic)."),
    "node": ("pcrc_nodes.cli.node", "node", "List the nodes in the graph (like ros2 node)."),
    "bag": ("pcrc_nodes.cli.bag", "bag", "Record, play and inspect rosbag2 bags."),
    "up": ("pcrc_nodes.cli.up", "up", "Launch a cell's node suite as separate processes."),
    "sim": ("pcrc_nodes.cli.sim", "sim", "Run a simulated cell (publishes what real drivers do)."),
    "scenarios": ("pcrc_nodes.cli.scenarios", "scenarios", "Record and check the shipped bags."),
    "report": ("pcrc_nodes.cli.report", "report", "Write figures and an HTML page from a bag."),
    "demo": ("pcrc_nodes.cli.demo", "demo", "The main job: ANBOT exp2 live, recorded, reported."),
    "bench": ("pcrc_nodes.cli.bench", "bench", "Run the benchmarks and print the table."),
    "view": ("pcrc_nodes.cli.view", "view", "Serve the live graph to Foxglove (WebSocket)."),
    "config": ("pcrc_nodes.cli.config", "config", "Check config files; their JSON Schemas."),
    "study": (
        "pcrc_nodes.cli.study",
        "study",
        "Shared-control study: switch, dwell, blend, scale.",
    ),
    "fit": ("pcrc_nodes.cli.fit", "fit", "Tune a case study to labelled sessions (Optuna)."),
    "fit-study": ("pcrc_nodes.cli.fit", "fit_study", "Generate a labelled C4 study to fit."),
    "sweep": ("pcrc_nodes.cli.sweep", "sweep", "What-if tables and heatmaps over parameters."),
}


def register(name: str, module: str, attr: str, help_text: str) -> None:
    """Add a lazily imported subcommand (used by modules that extend the CLI)."""
    _COMMANDS[name] = (module, attr, help_text)


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        # Only the subcommands whose module is present in this installation.
        return sorted(n for n, (m, _, _) in _COMMANDS.items() if importlib.util.find_spec(m))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        entry = _COMMANDS.get(cmd_name)
        if entry is None or importlib.util.find_spec(entry[0]) is None:
            return None
        module, attr, _ = entry
        cmd = getattr(importlib.import_module(module), attr)
        assert isinstance(cmd, click.Command)
        return cmd

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, _COMMANDS[name][2]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=_LazyGroup)
@click.version_option(__version__, prog_name="pcrc")
def cli() -> None:
    """pcrc: robot confidence and confidence-based role change for pHRC on ROS 2."""


#: exit status of an unexpected exception (BSD EX_SOFTWARE): a bug, not bad input
EXIT_INTERNAL = 70


def main(argv: list[str] | None = None) -> Any:
    """Run the CLI. Exit codes: 0 success; 1 a tool failed (a bag, the graph, a write); 2 bad
    input, configuration or usage (pcrc's own errors, one clear line); 130 interrupted;
    70 an unexpected error (a bug: one line, the traceback only with PCRC_TRACEBACK=1)."""
    try:
        return cli.main(args=argv, prog_name="pcrc", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        sys.exit(130)
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except click.ClickException as e:
        e.show()
        sys.exit(e.exit_code)
    except PcrcError as e:
        click.echo(f"pcrc: error: {e}", err=True)
        sys.exit(2)
    except UnicodeDecodeError as e:
        click.echo(
            f"pcrc: error: input is not UTF-8 text (byte 0x{e.object[e.start]:02x})", err=True
        )
        sys.exit(2)
    except OSError as e:
        where = f"{e.filename}: " if e.filename else ""
        click.echo(f"pcrc: error: {where}{e.strerror or e}", err=True)
        sys.exit(1)
    except Exception as e:
        if os.environ.get("PCRC_TRACEBACK"):
            raise
        click.echo(
            f"pcrc: internal error: {type(e).__name__}: {_short(str(e))} (a bug; run with"
            " PCRC_TRACEBACK=1 for the traceback)",
            err=True,
        )
        sys.exit(EXIT_INTERNAL)


def _short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


if __name__ == "__main__":
    main()
