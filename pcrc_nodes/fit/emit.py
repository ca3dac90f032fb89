"""A fitted case study as YAML, with the provenance of its values in comments."""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from typing import Any

__all__ = ["emit_yaml"]


def _scalar(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if v is None:
        return "null"
    return json.dumps(str(v))


_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RESERVED = {"y", "n", "yes", "no", "on", "off", "true", "false", "null"}


def _key(key: str) -> str:
    plain = _PLAIN.fullmatch(key) and key.lower() not in _RESERVED
    return key if plain else json.dumps(key)


def _path(prefix: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{prefix}[{key}]"
    return f"{prefix}.{key}" if prefix else key


def emit_yaml(data: Mapping[str, Any], notes: Mapping[str, str], header: list[str]) -> str:
    """Block-style YAML of ``data``; ``notes`` maps a dotted path (``components.a.penalties[0].zero_at``)
    to the comment written after its value."""
    lines = [f"# {h}" if h else "#" for h in header]

    def put(node: Any, indent: int, prefix: str) -> None:
        pad = "  " * indent
        items: list[tuple[str | int, Any]] = (
            list(node.items()) if isinstance(node, Mapping) else list(enumerate(node))
        )
        for key, v in items:
            path = _path(prefix, key)
            lead = f"{pad}- " if isinstance(key, int) else f"{pad}{_key(key)}: "
            note = f"  # {notes[path]}" if path in notes else ""
            if isinstance(v, (Mapping, list)) and v:
                if isinstance(key, int):
                    # a list item: its first entry on the dash line
                    lines.append(f"{pad}-{note}")
                    put(v, indent + 1, path)
                else:
                    lines.append(f"{lead.rstrip()}{note}")
                    put(v, indent + 1, path)
            elif isinstance(v, Mapping):
                lines.append(f"{lead}{{}}{note}")
            elif isinstance(v, list):
                lines.append(f"{lead}[]{note}")
            else:
                lines.append(f"{lead}{_scalar(v)}{note}")

    put(data, 0, "")
    return "\n".join(lines) + "\n"
