"""Case-study configuration: YAML validated into typed models, with errors naming file and key.

A case study names its raw signals (the public interface of `pcrc evaluate` and the trackers),
its task components (rewards, penalties, enabling conditions), the confidence model and the
role-change parameters. See ``config/*.yaml`` for the four shipped case studies.
"""

from __future__ import annotations

import reprlib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pcrc_nodes.core.config.safe_yaml import load_yaml
from pcrc_nodes.core.model.confidence import ConfidenceModel
from pcrc_nodes.core.model.control import ControlParams, gain_for
from pcrc_nodes.core.model.fluid import Condition, FluidPlace, Observation, Term, TermKind
from pcrc_nodes.core.model.shapes import Bell, Constant, Logistic, OneShot, Shape
from pcrc_nodes.core.model.windows import Feature
from pcrc_nodes.errors import ConfigError

__all__ = [
    "MAX_WINDOW",
    "MIN_T_STEP",
    "CaseStudy",
    "ComponentSpec",
    "TermSpec",
    "load_case_study",
    "parse_case_study",
]

#: the shortest model step, s (1 kHz): a smaller one is a typo, and a 1e-9 s step made an
#: evaluation of one minute of data need 6e10 ticks
MIN_T_STEP = 1e-3
#: the most samples the role-change horizon may span (horizon / t_step)
MAX_WINDOW = 100_000

Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SignalSpec(_Strict):
    """A raw input signal: unit and meaning (documentation that travels with the config)."""

    unit: str = ""
    description: str = ""


class TermSpec(_Strict):
    """One reward or penalty. Logistic: ``c``+``s`` or ``zero_at``+``max_at`` (or both:
    the printed coefficients win, the conditions are kept for the record). Bell: ``d``, ``g``
    and ``h`` or ``width``."""

    shape: Literal["constant", "logistic", "bell", "one_shot"]
    tau: Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
    input: str | None = None
    absolute: bool = False
    feature: Feature | None = None
    horizon: Annotated[float, Field(gt=0.0, le=3600.0, allow_inf_nan=False)] = 2.0
    enable: list[str] = Field(default_factory=list)
    c: Finite | None = None
    s: Finite | None = None
    zero_at: Finite | None = None
    max_at: Finite | None = None
    d: Finite | None = None
    g: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
    h: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
    width: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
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


class ComponentSpec(_Strict):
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


class ConfidenceSpec(_Strict):
    """Confidence (4.5): the floor Cmin and the weights of the non-critical components."""

    c_min: Annotated[float, Field(ge=0.0, le=1.0)] = 0.0
    weights: dict[str, Annotated[float, Field(ge=0.0, allow_inf_nan=False)]] = Field(
        default_factory=dict
    )


class RoleChangeSpec(_Strict):
    """Role-change parameters (5.23); alpha/beta given, or derived from a fraction of range."""

    c_thresh: Finite = 0.7
    w1max: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 100.0
    w2max: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 100.0
    w3max: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 100.0
    alpha: Annotated[float, Field(lt=0.0, allow_inf_nan=False)] | None = None
    beta: Annotated[float, Field(lt=0.0, allow_inf_nan=False)] | None = None
    alpha_at: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    beta_at: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    t_step: Annotated[float, Field(ge=MIN_T_STEP, le=60.0, allow_inf_nan=False)] = 0.1
    horizon: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 2.0
    #: s of model time between two changes of the model's decision (0: the printed model)
    min_dwell: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.0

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


class CaseStudy(_Strict):
    """A whole case study: signals, components, confidence and role change."""

    name: str
    title: str = ""
    equation: str = ""
    t_ref: Annotated[float, Field(gt=0.0)] = 0.1
    signals: dict[str, SignalSpec]
    components: dict[str, ComponentSpec]
    confidence: ConfidenceSpec = Field(default_factory=ConfidenceSpec)
    role_change: RoleChangeSpec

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
                        raise ValueError(f"{where}.input: unknown signal {term.input!r}")
                    conds += [(f"{kind}[{i}].enable", c) for c in term.enable]
            for where, text in conds:
                sig = Condition.parse(text).signal
                if sig not in self.signals:
                    raise ValueError(f"components.{cname}.{where}: unknown signal {sig!r}")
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


def _location(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _brief(value: Any, limit: int = 60) -> str:
    """A value for an error message, never longer than ``limit`` (a list built by aliases
    can be huge: its repr must not be built whole)."""
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return f"a {type(value).__name__} of {len(value)} items"
    text = reprlib.repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def parse_case_study(data: Any, source: str = "<config>") -> CaseStudy:
    """Validate a mapping into a CaseStudy; raises ConfigError naming source, key and reason."""
    if not isinstance(data, dict):
        raise ConfigError(
            f"{source}: expected a mapping at the top level, got {type(data).__name__}"
        )
    try:
        return CaseStudy.model_validate(data)
    except ValidationError as e:
        lines = []
        for err in e.errors():
            loc = _location(tuple(err["loc"]))
            given = err.get("input")
            shown = "" if isinstance(given, dict) else f" (got {_brief(given)})"
            msg = err["msg"].removeprefix("Value error, ")
            where = "" if not err["loc"] else f"{loc}: "  # model-level checks name the key
            lines.append(f"{source}: {where}{msg}{shown}")
        raise ConfigError("\n".join(lines)) from None


def load_case_study(path: str | Path) -> CaseStudy:
    """Read and validate a case-study YAML file."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a directory, expected a case-study YAML file")
    return parse_case_study(load_yaml(p, "case study"), str(p))
