"""MkDocs hook: publish the Foxglove renders of ``config/foxglove/*.png`` as ``img/<name>`` in
the site, so the manual shows the pictures the README shows without a second copy."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

_IMAGES = Path(__file__).resolve().parents[2] / "config" / "foxglove"


def on_files(files: Files, config: Any) -> Files:
    """Add every PNG under config/foxglove/ as img/<name>."""
    for png in sorted(_IMAGES.glob("*.png")):
        files.append(File.generated(config, f"img/{png.name}", abs_src_path=str(png)))
    return files
