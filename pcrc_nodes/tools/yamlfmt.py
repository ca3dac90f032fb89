"""Messages as YAML, the way ``ros2 topic echo`` prints them (rosidl_runtime_py's
``message_to_yaml``, which the PyPI wheels do not ship)."""

from __future__ import annotations

import array
import sys
from typing import Any

import numpy as np
import yaml

from pcrc_nodes.tools.errors import FieldError

__all__ = ["get_field", "message_to_plain", "message_to_yaml"]


def _is_message(value: object) -> bool:
    return hasattr(value, "get_fields_and_field_types") and hasattr(value, "__slots__")


def message_to_plain(msg: Any, *, truncate_length: int | None = 128, no_arr: bool = False) -> Any:
    """A ROS message (or field value) as plain dicts, lists and scalars, in field order.

    Strings and arrays longer than ``truncate_length`` are cut and end in ``'...'``;
    ``no_arr`` replaces arrays by a ``<sequence type: ..., length: N>`` note.
    """
    if _is_message(msg):
        return {
            name: message_to_plain(
                getattr(msg, name), truncate_length=truncate_length, no_arr=no_arr
            )
            for name in msg.get_fields_and_field_types()
        }
    return _convert(msg, truncate_length, no_arr)


def _convert(value: Any, truncate_length: int | None, no_arr: bool) -> Any:
    if isinstance(value, bytes):
        value = "".join(chr(c) for c in value)
    if isinstance(value, str):
        if truncate_length is not None and len(value) > truncate_length:
            return value[:truncate_length] + "..."
        return value
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        if no_arr:
            kind = type(value[0]).__name__ if len(value) else "?"
            return f"<sequence type: {kind}, length: {len(value)}>"
        items = list(value)
        cut = truncate_length is not None and len(items) > truncate_length
        if cut:
            items = items[:truncate_length]
        out = [message_to_plain(v, truncate_length=truncate_length, no_arr=no_arr) for v in items]
        return [*out, "..."] if cut else out
    if isinstance(value, np.generic):
        return value.item()
    if _is_message(value):
        return message_to_plain(value, truncate_length=truncate_length, no_arr=no_arr)
    return value


def _dump(value: Any) -> str:
    text = yaml.safe_dump(
        value, allow_unicode=True, width=sys.maxsize, default_flow_style=False, sort_keys=False
    )
    if not isinstance(value, (dict, list)) and text.endswith("\n...\n"):
        text = text[: -len("...\n")]
    return text


def message_to_yaml(msg: Any, *, truncate_length: int | None = 128, no_arr: bool = False) -> str:
    """``msg`` (a message or a field value) as ``ros2 topic echo`` prints it, without the
    ``---`` separator; a scalar prints bare (``1.5``)."""
    return _dump(message_to_plain(msg, truncate_length=truncate_length, no_arr=no_arr))


def get_field(msg: Any, path: str) -> Any:
    """The value at a dotted field path (``header.stamp.sec``); `FieldError` names the bad part."""
    value = msg
    for part in (p for p in path.split(".") if p):
        if not _is_message(value) or part not in value.get_fields_and_field_types():
            have = sorted(value.get_fields_and_field_types()) if _is_message(value) else []
            raise FieldError(
                f"invalid field {path!r}: {type(value).__name__} has no field {part!r}"
                + (f" (fields: {', '.join(have)})" if have else "")
            )
        value = getattr(value, part)
    return value
