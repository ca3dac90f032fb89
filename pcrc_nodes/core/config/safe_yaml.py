"""YAML with limits: every pcrc configuration file is read through :func:`load_yaml`, which
refuses files over a size, documents whose aliases expand past a node count ("billion laughs":
9 levels of 10 aliases are 10^9 nodes built from a few hundred bytes), and text that is not
UTF-8, each with one short message that never re-prints the offending value.

With ``strict_bools`` only ``true``/``false`` (any case pattern YAML 1.2 allows) are booleans:
YAML 1.1's ``yes``/``no``/``on``/``off`` stay strings, so a strict model refuses them instead
of reading ``critical: no`` as False. pcrc's own files are read that way; ROS 2 parameter
files keep YAML 1.1 booleans, as ROS 2's own parser reads them."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from pcrc_nodes.errors import ConfigError

__all__ = ["MAX_NODES", "MAX_YAML_BYTES", "load_yaml", "load_yaml_text"]

#: the largest configuration file read (bytes)
MAX_YAML_BYTES = 4 * 1024 * 1024
#: the most nodes a document may have once its aliases are expanded
MAX_NODES = 200_000


#: libyaml's parser where PyYAML was built with it (its wheels are), the same documents 15 times
#: faster than the pure-Python one (the 23 shipped configs: 11 ms against 166 ms); every node
#: process and every `pcrc` command reads its configs through here. Constructing and resolving
#: stay PyYAML's own Python classes, so the values are the same; only the wording of a syntax
#: error differs
_SafeLoader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _StrictBoolLoader(_SafeLoader):  # type: ignore[misc]
    """The safe loader whose booleans are YAML 1.2's: true/false only."""


_StrictBoolLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_StrictBoolLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


def _expanded_size(root: yaml.Node, limit: int) -> int:
    """Nodes of ``root`` counting each alias as a full copy of its target (memoised, so the
    count itself is cheap); stops once over ``limit``."""
    memo: dict[int, int] = {}

    def size(node: yaml.Node, depth: int) -> int:
        key = id(node)
        if key in memo:
            return memo[key]
        if depth > 1000:
            raise ConfigError("nesting deeper than 1000 levels")
        n = 1
        if isinstance(node, yaml.SequenceNode):
            for child in node.value:
                n += size(child, depth + 1)
                if n > limit:
                    break
        elif isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                n += size(k, depth + 1) + size(v, depth + 1)
                if n > limit:
                    break
        memo[key] = n
        return n

    return size(root, 0)


def load_yaml_text(
    text: str, source: str = "<yaml>", max_nodes: int = MAX_NODES, *, strict_bools: bool = False
) -> Any:
    """Parse one YAML document safely (``yaml.safe_load`` semantics) within the limits."""
    try:
        loader = (_StrictBoolLoader if strict_bools else _SafeLoader)(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            n = _expanded_size(node, max_nodes)
            if n > max_nodes:
                raise ConfigError(
                    f"{source}: more than {max_nodes} YAML nodes once aliases are expanded"
                    " (an alias bomb?); refused"
                )
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.YAMLError as e:
        if "maximum nesting depth" in str(e):  # libyaml's own limit (1000 levels)
            raise ConfigError(f"{source}: YAML nested too deeply") from None
        raise ConfigError(f"{source}: not valid YAML: {_short(str(e))}") from None
    except RecursionError:
        raise ConfigError(f"{source}: YAML nested too deeply") from None
    except ValueError as e:  # an integer of more than 4300 digits (Python's own limit)
        raise ConfigError(f"{source}: a value YAML cannot hold: {_short(str(e), 120)}") from None
    except ConfigError as e:
        if str(e).startswith(source):
            raise
        raise ConfigError(f"{source}: {e}") from None


def load_yaml(
    path: str | Path,
    what: str = "YAML file",
    max_nodes: int = MAX_NODES,
    *,
    strict_bools: bool = False,
) -> Any:
    """Read and parse the YAML file at ``path`` within the limits; ConfigError otherwise."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_YAML_BYTES + 1)
    except OSError as e:
        raise ConfigError(f"{p}: cannot read {what}: {e.strerror}") from None
    if len(raw) > MAX_YAML_BYTES:
        raise ConfigError(f"{p}: {what} larger than {MAX_YAML_BYTES // (1024 * 1024)} MiB; refused")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise ConfigError(f"{p}: line {line}: not UTF-8 text (byte 0x{raw[e.start]:02x})") from None
    return load_yaml_text(text, str(p), max_nodes, strict_bools=strict_bools)


def _short(text: str, limit: int = 300) -> str:
    return text if len(text) <= limit else text[:limit] + " ..."
