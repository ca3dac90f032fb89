"""`pcrc config schema|check`: the configuration files' JSON Schemas and a validator."""

from __future__ import annotations

import json
from pathlib import Path

import click

from pcrc_nodes.core.config.kinds import KINDS

__all__ = ["config"]


@click.group()
def config() -> None:
    """Validate configuration files and export their JSON Schemas (editor completion)."""


@config.command()
@click.argument("kind", type=click.Choice(sorted(KINDS)))
@click.option(
    "-o", "--output", type=click.Path(path_type=Path), help="Write here instead of stdout."
)
def schema(kind: str, output: Path | None) -> None:
    """The JSON Schema of one kind of file (e.g. for yaml-language-server)."""
    from pcrc_nodes.core.config.kinds import json_schema

    text = json.dumps(json_schema(kind), indent=2) + "\n"
    if output is None:
        click.echo(text, nl=False)
    else:
        output.write_text(text, encoding="utf-8")


@config.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--kind", type=click.Choice(sorted(KINDS)), help="Default: from the path.")
def check(files: tuple[Path, ...], kind: str | None) -> None:
    """Validate FILES as pcrc loads them (a cell also loads its case study and parameter
    files); one line per problem, exit 2 if any file is invalid."""
    from pcrc_nodes.core.config.safe_yaml import load_yaml
    from pcrc_nodes.errors import ConfigError

    bad = 0
    for path in files:
        try:
            k = kind or _guess(path, load_yaml(path))
            _load(path, k)
        except ConfigError as e:
            click.echo(str(e), err=True)
            bad += 1
        else:
            click.echo(f"{path}: ok ({k})")
    if bad:
        raise SystemExit(2)


def _guess(path: Path, data: object) -> str:
    from pcrc_nodes.core.config.kinds import guess_kind

    return guess_kind(path, data)


def _load(path: Path, kind: str) -> None:
    """Load ``path`` as pcrc itself does for ``kind``."""
    from pcrc_nodes.core.config.base import load

    if kind == "cell":
        from pcrc_nodes.launch.cell import load_cell

        load_cell(str(path))
    elif kind == "driver":
        from pcrc_nodes.launch.driver import load_driver

        load_driver(str(path))
    elif kind == "blasting":
        from pcrc_nodes.core.config.geometry import load_blasting

        load_blasting(path)
    elif kind == "params":
        from pcrc_nodes.core.config.cell import ParameterFile
        from pcrc_nodes.core.config.geometry import BLASTING_NODE, load_blasting

        if load(path, ParameterFile, what="parameter file").section(BLASTING_NODE) is not None:
            load_blasting(path)  # the blasting geometry in it, as the replay reads it
    else:
        load(path, KINDS[kind][0], what=f"{kind} file")
