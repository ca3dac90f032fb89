"""`pcrc config schema|check|path`: the configuration files' JSON Schemas, a validator, and
where the shipped files are."""

from __future__ import annotations

import json
from pathlib import Path

import click

from pcrc_nodes.core.config.kinds import KINDS

__all__ = ["config"]

#: the kinds `pcrc config path KIND` lists (pcrc_nodes.resources.SHIPPED_KINDS)
_SHIPPED = ("case-study", "cell", "driver", "layout", "params", "urdf")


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
    """Validate FILES (paths, or names of shipped files) as pcrc loads them (a cell also loads
    its case study and parameter files); one line per problem, exit 2 if any file is
    invalid."""
    from pcrc_nodes.core.config.safe_yaml import load_yaml
    from pcrc_nodes.errors import ConfigError

    bad = 0
    for given in files:
        try:
            path = _shipped_or_path(given, kind)
            k = kind or _guess(path, load_yaml(path))
            _load(path, k)
        except ConfigError as e:
            click.echo(str(e), err=True)
            bad += 1
        else:
            click.echo(f"{given}: ok ({k}{'' if path == given else f', {path}'})")
    if bad:
        raise SystemExit(2)


#: the shipped kinds a bare name is looked up as, in this order, when --kind is not given
_NAME_KINDS = ("cell", "case-study", "driver", "params")


def _shipped_or_path(given: Path, kind: str | None) -> Path:
    """``given`` if it exists, else the shipped file of that name (of ``kind``, or the first
    kind that has one); a missing path is left for the loader to name."""
    from pcrc_nodes.errors import ConfigError
    from pcrc_nodes.resources import SHIPPED_KINDS, find

    if given.exists() or len(given.parts) != 1:
        return given
    kinds = [kind] if kind in SHIPPED_KINDS else [] if kind else list(_NAME_KINDS)
    for k in kinds:
        try:
            return find(given, k)
        except ConfigError:
            continue
    raise ConfigError(
        f"{given}: no such file, nor a shipped {' or '.join(kinds) or kind} (pcrc config path "
        "lists them)"
    )


@config.command()
@click.argument("kind", required=False, type=click.Choice(sorted(_SHIPPED)))
def path(kind: str | None) -> None:
    """Where the shipped files are (copy one and edit it; every command takes a shipped name
    or your own path). With KIND, the shipped files of that kind, one path a line."""
    from pcrc_nodes.resources import SHIPPED_KINDS, config_dir, shipped_names, where

    if kind is not None:
        folder, suffix = SHIPPED_KINDS[kind]
        for name in shipped_names(kind):
            click.echo(config_dir() / folder / f"{name}{suffix}")
        return
    click.echo(config_dir())
    for what, found, ok in where():
        state = (
            "used"
            if ok and found is not None and found / "config" == config_dir()
            else ("has config/" if ok else "-")
        )
        click.echo(f"  {what:<22} {found if found is not None else '(none)'}  [{state}]", err=True)
    for k, (folder, suffix) in SHIPPED_KINDS.items():
        names = shipped_names(k)
        click.echo(
            f"  {k:<11} config/{folder + '/' if folder else ''}*{suffix}: {', '.join(names)}",
            err=True,
        )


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
