"""ros2msg schemas as rosbag2 and foxglove_bridge write them: the type's .msg text, then every
type it nests, each after a line of 80 ``=`` and ``MSG: pkg/Type``.

The text comes from the installed interface packages' ``share/<pkg>/msg/<Type>.msg`` files
(comments and constants included, as rosbag2 writes them); the list of nested types, and the
text of any type whose .msg file is not installed, from rosbags' typestore.
"""

from __future__ import annotations

import sys
from functools import lru_cache
from pathlib import Path

from pcrc_nodes.tools.types import typestore_for

__all__ = ["SEPARATOR", "msg_file", "ros2msg_schema"]

#: What separates the definitions of one schema.
SEPARATOR = "=" * 80


def msg_file(type_name: str) -> str | None:
    """The installed .msg text of ``pkg/msg/Type`` (or ``pkg/Type``), None if not shipped."""
    parts = type_name.split("/")
    pkg, name = parts[0], parts[-1]
    for prefix in dict.fromkeys((sys.prefix, sys.base_prefix)):
        path = Path(prefix) / "share" / pkg / "msg" / f"{name}.msg"
        if path.is_file():
            return path.read_text(encoding="utf-8").rstrip("\n")
    return None


@lru_cache(maxsize=256)
def ros2msg_schema(type_name: str) -> str:
    """The ros2msg schema text of ``type_name`` (``pkg/msg/Type``); raises
    `UnknownTypeError` for a type neither rosbags nor the installed packages describe."""
    generated, _ = typestore_for([type_name]).generate_msgdef(type_name, ros_version=2)
    blocks = generated.split(f"{SEPARATOR}\n")
    out = [msg_file(type_name) or blocks[0].rstrip("\n")]
    for block in blocks[1:]:
        header, _, body = block.partition("\n")
        nested = header.removeprefix("MSG: ").strip()
        out.append(f"MSG: {nested}\n" + (msg_file(nested) or body.rstrip("\n")))
    return f"\n{SEPARATOR}\n".join(out) + "\n"
