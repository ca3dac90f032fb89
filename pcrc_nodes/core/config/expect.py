"""Bag expectations (``bags/*.expect.yaml``): the decisions a replay of the bag beside the file
must reproduce. Two kinds: the model's role changes (`Expectations`, written by
``pcrc scenarios record``) and the Jexo cell's authority changes (`AuthorityExpectations`,
written by ``python -m pcrc_nodes.bags.jexo record``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from pcrc_nodes.core.config.base import Finite, NonNegative, StrictModel

__all__ = ["AuthorityChange", "AuthorityExpectations", "Expectations", "RoleChange"]

AuthorityName = Literal["HUMAN", "ROBOT"]


def _in_time_order(v: list[RoleChange] | list[AuthorityChange]) -> None:
    for i in range(1, len(v)):
        if v[i].t < v[i - 1].t:
            raise ValueError(f"changes must be in time order: [{i}] at t = {v[i].t} is earlier")


class RoleChange(StrictModel):
    """A change of the model's decision (sign of Omega) at model time ``t`` (s)."""

    t: Finite
    to: AuthorityName


class _Recorded(StrictModel):
    """Where the recording came from (kept for the record, not checked by a replay)."""

    scenario: str
    cell: str
    simulator: str
    seed: Annotated[int, Field(ge=0)]


class Expectations(_Recorded):
    """The model's decisions over a bag: role changes, minima, tick span."""

    case_study: str
    live_ticks_compared: Annotated[int, Field(ge=0)] | None = None
    ticks: Annotated[int, Field(ge=1)]
    t_first: Finite
    t_last: Finite
    initial_authority: AuthorityName
    role_changes: list[RoleChange]
    min_confidence: Annotated[float, Field(ge=0.0, le=1.0)]
    min_phi: dict[str, Annotated[float, Field(ge=0.0, le=1.0)]]
    robot_time: NonNegative

    @field_validator("role_changes")
    @classmethod
    def _ordered(cls, v: list[RoleChange]) -> list[RoleChange]:
        _in_time_order(v)
        return v

    @model_validator(mode="after")
    def _span(self) -> Expectations:
        if self.t_last < self.t_first:
            raise ValueError(f"t_last: {self.t_last} is before t_first {self.t_first}")
        span = self.t_last - self.t_first
        if self.robot_time > span + 1e-6:
            raise ValueError(f"robot_time: {self.robot_time} s is longer than the run ({span:g} s)")
        return self


class AuthorityChange(StrictModel):
    """A change of authority the Jexo cell's rules published, with the rule that made it."""

    t: Finite
    to: AuthorityName
    rule: Annotated[str, Field(pattern=r"^A[0-9]+$")]


class AuthorityExpectations(_Recorded):
    """The Jexo cell's authority changes over a bag."""

    duration: Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
    authority_changes: list[AuthorityChange]

    @field_validator("authority_changes")
    @classmethod
    def _ordered(cls, v: list[AuthorityChange]) -> list[AuthorityChange]:
        _in_time_order(v)
        return v
