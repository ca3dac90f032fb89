"""Case-study files (``config/*.yaml``): the strict models and their cross-field rules.

A case study names its raw signals (the public interface of `pcrc evaluate` and the trackers),
its task components (rewards, penalties, enabling conditions), the confidence model and the
role-change parameters. The models are also the domain objects the pipeline is built from
(`CaseStudy.fluid_place`, `CaseStudy.confidence_model`, `RoleChangeSpec.params`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from dataclasses import fields
from typing import Annotated, Literal

from pydantic import Field, model_validator

from pcrc_nodes.core.config.base import Finite, NonNegative, Positive, StrictModel
from pcrc_nodes.core.model.confidence import ConfidenceModel
from pcrc_nodes.core.model.control import ControlParams, gain_for
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, Observation, Term, TermKind
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot, Shape
from pcrc_nodes.core.model.share import ShareParams
from pcrc_nodes.core.model.windows import Feature

__all__ = [
    "MAX_WINDOW",
    "MIN_T_STEP",
    "CaseStudy",
    "ComponentSpec",
    "ConfidenceSpec",
    "RoleChangeSpec",
    "SharedControlSpec",
    "SignalSpec",
    "TermSpec",
]

#: the shortest model step, s (1 kHz): a smaller one is a typo, and a 1e-9 s step made an
#: evaluation of one minute of data need 6e10 ticks
MIN_T_STEP = 1e-3
#: the most samples the role-change horizon may span (horizon / t_step)
MAX_WINDOW = 100_000


class SignalSpec(StrictModel):
    """A raw input signal: unit and meaning (documentation that travels with the config)."""

    unit: str = ""
    description: str = ""


class TermSpec(StrictModel):
    """One reward or penalty. Logistic: ``c``+``s`` or ``zero_at``+``max_at`` (or both:
    the printed coefficients win, the conditions are kept for the record). Bell: ``d``, ``g``
    and ``h`` or ``width``."""

    shape: Literal["constant", "logistic", "bell", "one_shot"]
    tau: NonNegative
    input: str | None = None
    absolute: bool = False
    #: an enum spelled by its value in YAML (strict mode would want an Enum instance)
    feature: Annotated[Feature, Field(strict=False)] | None = None
    horizon: Annotated[float, Field(gt=0.0, le=3600.0, allow_inf_nan=False)] = 2.0
    enable: list[str] = Field(default_factory=list)
    c: Finite | None = None
    s: Finite | None = None
    zero_at: Finite | None = None
    max_at: Finite | None = None
    d: Finite | None = None
    g: Positive | None = None
    h: Positive | None = None
    width: Positive | None = None
    note: str = ""

    @model_validator(mode="after")
    def _coefficients(self) -> TermSpec:
        if self.shape in ("logistic", "bell") and self.input is None:
            raise ValueError(f"a {self.shape} term needs 'input' (the signal it looks at)")
        if self.shape == "logistic":
            printed = self.c is not None and self.s is not None
            derived = self.zero_at is not None and self.max_at is not None
            if not (printed or derived):
                raise ValueError("a logistic term needs 'c' and 's', or 'zero_at' and 'max_at'")
            if self.zero_at is not None and self.zero_at == self.max_at:
                raise ValueError("'zero_at' and 'max_at' must differ")
        if self.shape == "bell" and (
            self.d is None or self.g is None or (self.h is None and self.width is None)
        ):
            raise ValueError("a bell term needs 'd', 'g' and 'h' or 'width'")
        for c in self.enable:
            Condition.parse(c)
        try:  # derived coefficients can overflow (width**g) or vanish: build them here
            shapes = [self.build_shape(), self.derived_shape()]
        except (ValueError, ArithmeticError) as e:
            raise ValueError(f"{self.shape} coefficients: {e}") from None
        for shape in shapes:
            names = () if shape is None else tuple(f.name for f in fields(shape))  # type: ignore[arg-type]
            bad = {k: getattr(shape, k) for k in names if not math.isfinite(getattr(shape, k))}
            if isinstance(shape, Bell) and not shape.h > 0:
                bad["h"] = shape.h
            if bad:
                raise ValueError(
                    f"{self.shape} coefficients out of range once derived: "
                    + ", ".join(f"{k} = {v}" for k, v in bad.items())
                )
        return self

    def build_shape(self) -> Shape:
        """The shape these coefficients describe."""
        if self.shape == "constant":
            return Constant(self.tau)
        if self.shape == "one_shot":
            return OneShot(self.tau)
        if self.shape == "logistic":
            if self.c is not None and self.s is not None:
                return Logistic(self.tau, self.c, self.s)
            assert self.zero_at is not None and self.max_at is not None
            return Logistic.from_conditions(self.tau, self.zero_at, self.max_at)
        assert self.d is not None and self.g is not None
        if self.h is not None:
            return Bell(self.tau, self.d, self.g, self.h)
        assert self.width is not None
        return Bell.from_conditions(self.tau, self.d, self.g, self.width)

    def derived_shape(self) -> Shape | None:
        """The shape derived from the stated conditions alone, when they are given."""
        if self.shape == "logistic" and self.zero_at is not None and self.max_at is not None:
            return Logistic.from_conditions(self.tau, self.zero_at, self.max_at)
        if self.shape == "bell" and self.width is not None:
            assert self.d is not None and self.g is not None
            return Bell.from_conditions(self.tau, self.d, self.g, self.width)
        return None


class ComponentSpec(StrictModel):
    """A task component: one fluid place."""

    description: str = ""
    critical: bool = False
    initial: Annotated[float, Field(ge=0.0, le=1.0)] = 1.0
    enable: list[str] = Field(default_factory=list)
    rewards: list[TermSpec] = Field(default_factory=list)
    penalties: list[TermSpec] = Field(default_factory=list)

    @model_validator(mode="after")
    def _terms(self) -> ComponentSpec:
        if not self.rewards and not self.penalties:
            raise ValueError("a component needs at least one reward or penalty")
        for c in self.enable:
            Condition.parse(c)
        return self


class ConfidenceSpec(StrictModel):
    """Confidence (4.5): the floor Cmin and the weights of the non-critical components."""

    c_min: Annotated[float, Field(ge=0.0, le=1.0)] = 0.0
    weights: dict[str, NonNegative] = Field(default_factory=dict)


class RoleChangeSpec(StrictModel):
    """Role-change parameters (5.23); alpha/beta given, or derived from a fraction of range."""

    c_thresh: Finite = 0.7
    w1max: Positive = 100.0
    w2max: Positive = 100.0
    w3max: Positive = 100.0
    alpha: Annotated[float, Field(lt=0.0, allow_inf_nan=False)] | None = None
    beta: Annotated[float, Field(lt=0.0, allow_inf_nan=False)] | None = None
    alpha_at: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    beta_at: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    t_step: Annotated[float, Field(ge=MIN_T_STEP, le=60.0, allow_inf_nan=False)] = 0.1
    horizon: Positive = 2.0
    #: s of model time between two changes of the model's decision (0: the printed model)
    min_dwell: NonNegative = 0.0

    @model_validator(mode="after")
    def _gains(self) -> RoleChangeSpec:
        for g in ("alpha", "beta"):
            given, at = getattr(self, g), getattr(self, f"{g}_at")
            if (given is None) == (at is None):
                raise ValueError(f"give exactly one of '{g}' and '{g}_at'")
        if not (0.0 < self.c_thresh < 1.0) or abs(self.c_thresh - 0.5) < 1e-6:
            raise ValueError(
                f"c_thresh = {self.c_thresh}: omega3 has no solution; expected 0 < c_thresh < 1"
                " and not 0.5"
            )
        if round(self.horizon / self.t_step) < 3:
            raise ValueError("horizon / t_step must give at least 3 samples")
        if self.horizon / self.t_step > MAX_WINDOW:
            raise ValueError(
                f"horizon / t_step = {self.horizon / self.t_step:.3g} samples, at most {MAX_WINDOW}"
            )
        return self

    def params(self) -> ControlParams:
        """The typed control parameters, with derived gains resolved."""
        probe = ControlParams(
            c_thresh=self.c_thresh, t_step=self.t_step, horizon=self.horizon, w3max=self.w3max
        )
        alpha = (
            self.alpha
            if self.alpha is not None
            else gain_for(probe.cddot_range, self.alpha_at or 1)
        )
        beta = self.beta if self.beta is not None else gain_for(probe.cdot_range, self.beta_at or 1)
        return ControlParams(
            c_thresh=self.c_thresh,
            w1max=self.w1max,
            w2max=self.w2max,
            w3max=self.w3max,
            alpha=alpha,
            beta=beta,
            t_step=self.t_step,
            horizon=self.horizon,
            min_dwell=self.min_dwell,
        )


class SharedControlSpec(StrictModel):
    """Shared control beyond the switch (optional; the defaults are the thesis's switch): the
    robot share alpha's ramp and rate limit, and the confidence speed scale g
    (:mod:`pcrc_nodes.core.model.share`)."""

    #: Omega units over which alpha ramps from 0 (Omega >= 0) to 1 (Omega <= -band); 0: alpha
    #: is the authority bit
    band: NonNegative = 0.0
    #: the largest |d alpha / dt|, 1/s of model time; absent: no limit
    max_rate: Positive | None = None
    #: g = g_min at Cbar <= c_low, 1 at Cbar >= c_high, linear between; g_min 1: no scaling
    c_low: Annotated[float, Field(ge=0.0, le=1.0)] = 0.3
    c_high: Annotated[float, Field(ge=0.0, le=1.0)] = 0.7
    g_min: Annotated[float, Field(gt=0.0, le=1.0)] = 1.0

    @model_validator(mode="after")
    def _order(self) -> SharedControlSpec:
        if not self.c_low < self.c_high:
            raise ValueError(f"c_low = {self.c_low} must be below c_high = {self.c_high}")
        return self

    def params(self) -> ShareParams:
        """The typed share parameters."""
        return ShareParams(
            band=self.band,
            max_rate=math.inf if self.max_rate is None else self.max_rate,
            c_low=self.c_low,
            c_high=self.c_high,
            g_min=self.g_min,
        )


class CaseStudy(StrictModel):
    """A whole case study: signals, components, confidence and role change."""

    name: str
    title: str = ""
    equation: str = ""
    t_ref: Positive = 0.1
    signals: dict[str, SignalSpec]
    components: dict[str, ComponentSpec]
    confidence: ConfidenceSpec = Field(default_factory=ConfidenceSpec)
    role_change: RoleChangeSpec
    #: an extension beyond the thesis; the defaults keep the switch
    shared_control: SharedControlSpec = Field(default_factory=SharedControlSpec)

    @model_validator(mode="after")
    def _consistent(self) -> CaseStudy:
        if not self.components:
            raise ValueError("components: at least one component is needed")
        for cname, comp in self.components.items():
            conds = [("enable", c) for c in comp.enable]
            for kind in ("rewards", "penalties"):
                for i, term in enumerate(getattr(comp, kind)):
                    where = f"components.{cname}.{kind}[{i}]"
                    if term.input is not None and term.input not in self.signals:
                        raise ValueError(
                            f"{where}.input: unknown signal {term.input!r}"
                            + _did_you_mean(term.input, self.signals)
                        )
                    conds += [(f"{kind}[{i}].enable", c) for c in term.enable]
            for where, text in conds:
                sig = Condition.parse(text).signal
                if sig not in self.signals:
                    raise ValueError(
                        f"components.{cname}.{where}: unknown signal {sig!r}"
                        + _did_you_mean(sig, self.signals)
                    )
        non_critical = {n for n, c in self.components.items() if not c.critical}
        weights = set(self.confidence.weights)
        if weights != non_critical:
            raise ValueError(
                f"confidence.weights must name exactly the non-critical components"
                f" {sorted(non_critical)}, got {sorted(weights)}"
            )
        try:
            self.confidence_model()
        except ValueError as e:
            raise ValueError(f"confidence: {e}") from None
        return self

    @property
    def critical(self) -> tuple[str, ...]:
        """Critical components, in config order."""
        return tuple(n for n, c in self.components.items() if c.critical)

    def confidence_model(self) -> ConfidenceModel:
        """The confidence model (4.5) of this case study."""
        return ConfidenceModel(self.critical, self.confidence.weights, self.confidence.c_min)

    def fluid_place(self, name: str) -> FluidPlace:
        """A fresh fluid place for component ``name``."""
        comp = self.components[name]
        base = tuple(Condition.parse(c) for c in comp.enable)
        terms: list[Term] = []
        for kind, specs in ((TermKind.REWARD, comp.rewards), (TermKind.PENALTY, comp.penalties)):
            for i, spec in enumerate(specs):
                obs = Observation(
                    signal=spec.input,
                    absolute=spec.absolute,
                    feature=spec.feature,
                    horizon=spec.horizon,
                )
                label = spec.input or spec.shape
                if spec.feature is not None:
                    label = f"{spec.feature.value}({label})"
                terms.append(
                    Term(
                        kind=kind,
                        shape=spec.build_shape(),
                        observation=obs,
                        enable=base + tuple(Condition.parse(c) for c in spec.enable),
                        name=f"{kind.value}{i}:{label}",
                    )
                )
        return FluidPlace(name, terms, initial=comp.initial, t_ref=self.t_ref)

    def component_signals(self, name: str) -> frozenset[str]:
        """The raw signals component ``name`` reads."""
        return self.fluid_place(name).signals


def _did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest known name, or ``""``."""
    close = difflib.get_close_matches(name, sorted(known), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""
