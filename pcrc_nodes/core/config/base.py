"""The one configuration layer: strict pydantic models read through :mod:`safe_yaml`.

Every YAML file pcrc reads (case studies, cells, driver profiles, parameter files with the
blasting geometry, bag expectations) is a `StrictModel`: no unknown keys, no coercion (``"1"``
is not a number, ``yes`` is not a boolean; a YAML int where a float is expected is fine, as
pydantic's strict mode allows), frozen once built. `load` reads a file and validates it;
`validate` validates data already read. Both turn a `pydantic.ValidationError` into one
`ConfigError` with one line per problem::

    config/x.yaml: components.a.penalties[0].s: expected a finite number, got nan (float)
    config/x.yaml: components.a.penalty: unknown key; did you mean 'penalties'?

naming the file, the dotted key, what was expected and what was found, never a traceback.
"""

from __future__ import annotations

import difflib
import re
import reprlib
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, ClassVar, TypeVar, Union

from pydantic import BaseModel, ConfigDict, Field, RootModel, Tag, ValidationError
from pydantic_core import ErrorDetails

from pcrc_nodes.core.config.safe_yaml import load_yaml
from pcrc_nodes.errors import ConfigError

__all__ = [
    "Finite",
    "NonNegative",
    "Positive",
    "StrictModel",
    "load",
    "problems",
    "tag",
    "validate",
]

M = TypeVar("M", bound=BaseModel)

#: a finite float (an int is accepted: strict mode allows int -> float, which loses nothing)
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: a finite float >= 0
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
#: a finite float > 0
Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]


class StrictModel(BaseModel):
    """Base of every configuration model: strict types, no unknown keys, frozen."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)
    #: read with YAML 1.1 booleans (yes/no/on/off), as ROS 2 reads its parameter files;
    #: False: only true/false are booleans (see `safe_yaml`)
    yaml11_bools: ClassVar[bool] = False


def tag(name: str) -> Tag:
    """The tag of one member of a discriminated union; such tags appear in pydantic's error
    locations, and the ``<...>`` spelling lets `problems` leave them out of the dotted key."""
    return Tag(f"<{name}>")


def validate(
    data: Any,
    model: type[M],
    source: str = "<config>",
    *,
    context: Mapping[str, Any] | None = None,
    prefix: Sequence[str | int] = (),
) -> M:
    """``data`` validated into ``model``; `ConfigError` (one line per problem) otherwise.
    ``prefix`` is where ``data`` sits in its file (for a section of a larger document)."""
    if not isinstance(data, dict):
        where = f"{location(tuple(prefix))}: " if prefix else ""
        raise ConfigError(
            f"{source}: {where}expected a mapping"
            f"{'' if prefix else ' at the top level'}, got {type(data).__name__}"
        )
    try:
        return model.model_validate(data, context=dict(context) if context else None)
    except ValidationError as e:
        raise ConfigError("\n".join(problems(e, model, source, prefix))) from None


def load(
    path: str | Path,
    model: type[M],
    *,
    what: str | None = None,
    context: Mapping[str, Any] | None = None,
) -> M:
    """Read the YAML file at ``path`` (size and alias limits) and validate it into ``model``."""
    p = Path(path)
    kind = what or _kind(model)
    if p.is_dir():
        raise ConfigError(f"{p}: is a directory, expected a {kind} YAML file")
    strict_bools = not getattr(model, "yaml11_bools", False)
    return validate(load_yaml(p, kind, strict_bools=strict_bools), model, str(p), context=context)


def problems(
    error: ValidationError,
    model: type[BaseModel],
    source: str,
    prefix: Sequence[str | int] = (),
) -> list[str]:
    """One line per problem of ``error``: file, dotted key, what was expected, what was found."""
    lines = []
    for err in error.errors():
        loc = tuple(err["loc"])
        shown = location((*prefix, *_keys(loc)))
        where = f"{shown}: " if loc or prefix else ""  # model-level checks name their keys
        lines.append(_one_line(f"{source}: {where}{_describe(err, model, loc)}"))
    return list(dict.fromkeys(lines))  # one line per problem, even if pydantic repeats it


def location(loc: tuple[int | str, ...]) -> str:
    """A dotted key: ``components.a.penalties[0].s``; a key that would not read as one
    (empty, with spaces, dots or brackets) is quoted: ``remappings['a b']``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif _PLAIN.match(part):
            out += f".{part}" if out else part
        else:
            out += f"[{part!r}]"
    return out or "(top level)"


#: a key shown as it is in a dotted location
_PLAIN = re.compile(r"^[^\s.\[\]'\"]+$")
#: the characters str.splitlines() breaks at: escaped, so one problem stays one line
_BREAKS = str.maketrans({c: repr(c)[1:-1] for c in "\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029"})


def _one_line(text: str) -> str:
    return text.translate(_BREAKS)


def _keys(loc: tuple[int | str, ...]) -> tuple[int | str, ...]:
    return tuple(p for p in loc if not (isinstance(p, str) and p.startswith("<") and p[-1:] == ">"))


def _describe(err: ErrorDetails, model: type[BaseModel], loc: tuple[int | str, ...]) -> str:
    kind, msg = err["type"], err["msg"]
    if kind == "extra_forbidden":
        allowed = _allowed_keys(model, loc[:-1])
        text = "unknown key"
        if allowed:
            close = difflib.get_close_matches(str(loc[-1]), sorted(allowed), n=1, cutoff=0.6)
            text += (
                f"; did you mean {close[0]!r}?"
                if close
                else f"; allowed: {', '.join(sorted(allowed))}"
            )
        return text
    if kind == "missing":
        return "required key is missing"
    ctx = err.get("ctx") or {}
    if kind in ("too_short", "too_long"):
        bound = "at least" if kind == "too_short" else "at most"
        n = ctx.get("min_length" if kind == "too_short" else "max_length")
        return f"expected {bound} {n} item{'' if n == 1 else 's'}, got {ctx.get('actual_length')}"
    if kind in ("string_too_short", "string_too_long"):
        bound = "at least" if kind == "string_too_short" else "at most"
        n = ctx.get("min_length" if kind == "string_too_short" else "max_length")
        got = err.get("input")
        size = f", got {len(got)}" if isinstance(got, str) else ""
        return f"expected {bound} {n} character{'' if n == 1 else 's'}{size}"
    for p in ("Value error, ", "Assertion failed, "):
        msg = msg.removeprefix(p)
    if kind == "string_pattern_mismatch":
        msg = f"expected a string matching the pattern {ctx.get('pattern')!r}"
    msg = msg.replace("Input should be ", "expected ", 1)
    if msg.startswith("expected a finite number"):
        msg = "expected a finite number"
    given = err.get("input")
    if kind == "bool_type" and isinstance(given, str) and given.lower() in _YAML11_BOOLS:
        return f"{msg}, got {given!r} (str; write true or false)"
    if kind.startswith(("value_error", "assertion_error")) or isinstance(given, dict):
        return msg
    return f"{msg}, got {_brief(given)} ({type(given).__name__})"


#: YAML 1.1 booleans that pcrc's files read as strings
_YAML11_BOOLS = frozenset({"yes", "no", "on", "off", "y", "n"})


def _brief(value: Any, limit: int = 60) -> str:
    """A value for an error message, never longer than ``limit`` (a list built by aliases
    can be huge: its repr must not be built whole)."""
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return f"a {type(value).__name__} of {len(value)} items"
    text = reprlib.repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _kind(model: type[BaseModel]) -> str:
    """'case study' for CaseStudy: what a file of this model is called in messages."""
    name = model.__name__
    return "".join(f" {c.lower()}" if c.isupper() and i else c.lower() for i, c in enumerate(name))


def _allowed_keys(model: type[BaseModel], loc: tuple[int | str, ...]) -> set[str]:
    """The keys the model allows at ``loc`` (for a did-you-mean); empty when unknown."""
    tp: Any = model
    for part in loc:
        tp = _step(tp, part)
        if tp is None:
            return set()
    tp = _unwrap(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return {f.alias or n for n, f in tp.model_fields.items()}
    return set()


def _unwrap(tp: Any) -> Any:
    while typing.get_origin(tp) is Annotated:
        tp = typing.get_args(tp)[0]
    return tp


def _members(tp: Any) -> tuple[Any, ...]:
    tp = _unwrap(tp)
    if typing.get_origin(tp) in (Union, types.UnionType):
        return tuple(m for a in typing.get_args(tp) for m in _members(a) if m is not type(None))
    return (tp,)


def _step(tp: Any, part: int | str) -> Any:
    """The type one location part below ``tp`` (None when it cannot be followed)."""
    if isinstance(part, str) and part.startswith("<"):
        return tp  # a union tag: stay on the union, the next part picks the member
    for m in _members(tp):
        if isinstance(m, type) and issubclass(m, RootModel):
            m = _unwrap(m.model_fields["root"].annotation)
        origin = typing.get_origin(m)
        if isinstance(m, type) and issubclass(m, BaseModel) and isinstance(part, str):
            field = m.model_fields.get(part)
            if field is not None:
                return field.annotation
        elif origin in (list, tuple, Sequence) and isinstance(part, int):
            return typing.get_args(m)[0]
        elif origin in (dict, Mapping) and isinstance(part, str):
            return typing.get_args(m)[1]
    return None
