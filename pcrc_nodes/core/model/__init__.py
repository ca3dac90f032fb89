"""Performance (fluid places), confidence and control-value models of the thesis's ch. 4-5."""

from __future__ import annotations

from pcrc_nodes.core.model.confidence import ConfidenceModel
from pcrc_nodes.core.model.control import (
    Authority,
    ControlParams,
    ControlState,
    ControlValue,
    MinimumDwell,
)
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, Term
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot, Shape

__all__ = [
    "Authority",
    "Bell",
    "Condition",
    "ConfidenceModel",
    "Constant",
    "ControlParams",
    "ControlState",
    "ControlValue",
    "FluidPlace",
    "Logistic",
    "MinimumDwell",
    "OneShot",
    "Shape",
    "Term",
]
