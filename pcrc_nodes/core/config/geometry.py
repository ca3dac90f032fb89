"""Blasting geometry: the ``blasting`` section of a ROS 2 parameter file
(``config/params/anbot.yaml``): the wall plane, the expected path with its sections and how
incoming tool poses map onto the nozzle. The blasting extractor node takes the same names as
its parameters; the replay and the 3-D view read them from the file through `load_blasting`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import Field, model_validator

from pcrc_nodes.core.config.base import Finite, StrictModel, load, validate
from pcrc_nodes.core.config.cell import ParameterFile
from pcrc_nodes.core.observe.blasting import ExpectedPath, PoseFrames, WallPlane, pose_from_xyz_quat
from pcrc_nodes.errors import ConfigError

__all__ = ["BLASTING_NODE", "BlastingGeometry", "load_blasting"]

#: the node name (last part of the parameter-file key) whose section holds the geometry
BLASTING_NODE = "blasting"

Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Pose7 = Annotated[list[Finite], Field(min_length=7, max_length=7)]
_IDENTITY = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]


class BlastingGeometry(StrictModel):
    """The blasting extractor's parameters: wall plane (origin, unit axes u along, v up),
    expected path (``u0, v0, u1, v1, ...`` m) with one section label per segment, the
    still-point speed and tick, and the pose frames (``x y z qx qy qz qw``)."""

    wall_origin: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    wall_u: Vec3 = Field(default_factory=lambda: [1.0, 0.0, 0.0])
    wall_v: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    path_vertices: Annotated[list[Finite], Field(min_length=4)]
    path_sections: Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=1)]
    min_speed: Annotated[float, Field(ge=0.0, le=10.0)] = 0.02
    t_step: Annotated[float, Field(ge=0.001, le=10.0)] = 0.1
    base_pose: Pose7 = Field(default_factory=lambda: list(_IDENTITY))
    tool_offset: Pose7 = Field(default_factory=lambda: list(_IDENTITY))
    pose_frame: str = ""
    future_tolerance: Annotated[float, Field(ge=0.0, le=60.0)] = 1.0
    use_sim_time: bool = False

    @model_validator(mode="after")
    def _geometry(self) -> BlastingGeometry:
        if len(self.path_vertices) % 2:
            raise ValueError(
                f"path_vertices: expected u, v pairs (an even count), got {len(self.path_vertices)}"
                " values"
            )
        n_seg = len(self.path_vertices) // 2 - 1
        if len(self.path_sections) != n_seg:
            raise ValueError(
                f"path_sections: expected one label per path segment ({n_seg}),"
                f" got {len(self.path_sections)}"
            )
        for what, build in (("wall", self.wall), ("path_vertices", self.path), ("", self.frames)):
            try:
                build()
            except ValueError as e:
                raise ValueError(f"{what}: {e}" if what else str(e)) from None
        return self

    def wall(self) -> WallPlane:
        """The wall plane."""
        return WallPlane(
            np.asarray(self.wall_origin, float),
            np.asarray(self.wall_u, float),
            np.asarray(self.wall_v, float),
        )

    def path(self) -> ExpectedPath:
        """The expected path with its sections."""
        verts = np.asarray(self.path_vertices, float).reshape(-1, 2)
        return ExpectedPath(verts, list(self.path_sections))

    def frames(self) -> PoseFrames:
        """Where incoming tool poses live (identity: already the nozzle in the wall frame)."""
        return PoseFrames(
            pose_from_xyz_quat(self.base_pose, "base_pose"),
            pose_from_xyz_quat(self.tool_offset, "tool_offset"),
        )


def load_blasting(path: str | Path) -> BlastingGeometry:
    """The blasting geometry of the parameter file at ``path``; `ConfigError` naming the file
    and the key otherwise."""
    params = load(path, ParameterFile, what="parameter file")
    found = params.section(BLASTING_NODE)
    if found is None:
        raise ConfigError(f"{path}: no '{BLASTING_NODE}: ros__parameters:' section")
    key, section = found
    return validate(dict(section), BlastingGeometry, str(path), prefix=(key, "ros__parameters"))
