"""The bag opener reads a rosbag2 metadata file's storage, compression and file list as
``yaml.safe_load`` reads them, whatever the YAML (only those keys are constructed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from pcrc_nodes.bags.io.opener import mcap_files
from pcrc_nodes.bags.scenarios import BAGS, shipped_keys


def _reference(p: Path) -> list[Path] | None:
    """mcap_files as it read metadata before: the whole document by the safe loader."""
    try:
        info = yaml.safe_load((p / "metadata.yaml").read_text(encoding="utf-8"))[
            "rosbag2_bagfile_information"
        ]
        if info.get("storage_identifier") != "mcap" or info.get("compression_mode"):
            return None
        files = [p / str(f) for f in info["relative_file_paths"]]
    except (yaml.YAMLError, KeyError, TypeError, AttributeError, UnicodeDecodeError):
        return None
    return files if files and all(f.is_file() for f in files) else None


@pytest.mark.parametrize("key", shipped_keys())
def test_shipped_metadata_reads_as_safe_load_reads_it(key: str) -> None:
    """Every shipped bag: its one MCAP file, as before."""
    assert mcap_files(BAGS / key) == _reference(BAGS / key) == [BAGS / key / f"{key}.mcap"]


_INFO = "  storage_identifier: mcap\n  compression_mode: {mode}\n  relative_file_paths: [b.mcap]\n"
DOCS: dict[str, str] = {
    "plain": "rosbag2_bagfile_information:\n" + _INFO.format(mode="''"),
    "null mode": "rosbag2_bagfile_information:\n" + _INFO.format(mode="null"),
    "zstd mode": "rosbag2_bagfile_information:\n" + _INFO.format(mode="zstd"),
    "false mode": "rosbag2_bagfile_information:\n" + _INFO.format(mode="false"),
    "duplicate keys": "rosbag2_bagfile_information:\n"
    + _INFO.format(mode="zstd")
    + "  compression_mode: ''\n",
    "duplicate top": "rosbag2_bagfile_information: 1\nrosbag2_bagfile_information:\n"
    + _INFO.format(mode="''"),
    "missing key": "rosbag2_bagfile_information:\n  storage_identifier: mcap\n",
    "no info": "other: 1\n",
    "a list": "- 1\n- 2\n",
    "a scalar": "mcap\n",
    "empty": "",
    "info a list": "rosbag2_bagfile_information: [1, 2]\n",
    "anchors": "base: &b\n  storage_identifier: mcap\nrosbag2_bagfile_information:\n  <<: *b\n"
    "  compression_mode: ''\n  relative_file_paths: [b.mcap]\n",
    "merge key": "rosbag2_bagfile_information:\n  <<: {storage_identifier: mcap}\n"
    "  compression_mode: ''\n  relative_file_paths: [b.mcap]\n",
    "tagged": "rosbag2_bagfile_information:\n  storage_identifier: !!str mcap\n"
    "  compression_mode: ''\n  relative_file_paths: [b.mcap]\n",
    "bad tag elsewhere": "x: !!python/name:os.system ''\nrosbag2_bagfile_information:\n"
    + _INFO.format(mode="''"),
    "int key": "1: 2\nrosbag2_bagfile_information:\n" + _INFO.format(mode="''"),
    "syntax error": "rosbag2_bagfile_information:\n  storage_identifier: [mcap\n",
    "numbers as files": "rosbag2_bagfile_information:\n  storage_identifier: mcap\n"
    "  compression_mode: ''\n  relative_file_paths: 5\n",
}


@pytest.mark.parametrize("name", sorted(DOCS))
def test_metadata_edge_cases_read_as_safe_load_reads_them(tmp_path: Path, name: str) -> None:
    """Duplicates (the last wins), merge keys, anchors, tags, wrong shapes and syntax errors:
    the same files, or the same refusal, as the whole document through the safe loader."""
    (tmp_path / "metadata.yaml").write_text(DOCS[name], encoding="utf-8")
    (tmp_path / "b.mcap").write_bytes(b"")
    want: Any = _reference(tmp_path)
    assert mcap_files(tmp_path) == want
