"""The case's sections as validated, immutable pydantic models (SI units throughout).

:class:`Case` holds :class:`Plate`, :class:`Support`, :class:`Flow`, :class:`Model` and
:class:`Lattice`; ``Case()`` is the paper's case (Tang, Yamamoto & Dowell 2003, with the
corrections of ``docs/model-notes.md`` section 1). Every field carries its unit, meaning and
bounds; an invalid value raises :class:`~flagflutter.case.messages.CaseError`.
"""

from __future__ import annotations

import enum
import math
from typing import Any, ClassVar, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from flagflutter.case.messages import case_error, fmt_bound, fmt_value

__all__ = [
    "SECTIONS", "Aerodynamics", "Case", "Flow", "ForceSampling", "Lattice", "Model", "Plate",
    "Support",
]


class Aerodynamics(enum.StrEnum):
    """Which aerodynamic theory the vortex lattice represents."""

    THREE_D = "3d"
    """Finite span b: a 3D vortex lattice of ``lattice.spanwise`` strips."""
    TWO_D = "2d"
    """Infinite span: the paper's "two-dimensional theory" (``lattice.spanwise`` ignored)."""


class ForceSampling(enum.StrEnum):
    """Where the mode shape weights each lattice element's pressure load (Eq. 5)."""

    SPLIT = "split"
    """Steady part at the element's vortex, unsteady part at its collocation point."""
    VORTEX = "vortex"
    """Whole load at the element's bound vortex (quarter chord)."""
    COLLOCATION = "collocation"
    """Whole load at the element's collocation point (three-quarter chord)."""


# ---------------------------------------------------------------------------------------------
# field helpers


def _num(default: float, unit: str, description: str, **bounds: float) -> Any:
    """A finite, strictly typed float field with bounds and a unit (``"1"`` = dimensionless)."""
    return Field(
        default,
        description=description,
        json_schema_extra={"unit": unit},
        strict=True,
        allow_inf_nan=False,
        **bounds,
    )


def _int(default: int, description: str, **bounds: int) -> Any:
    """A strictly typed integer count field with bounds."""
    return Field(
        default, description=description, json_schema_extra={"unit": "1"}, strict=True, **bounds
    )


def _choice(default: enum.Enum, description: str) -> Any:
    """An enumerated setting."""
    return Field(default, description=description, json_schema_extra={"unit": "1"})


def _constraint(field: str, message: str) -> PydanticCustomError:
    """A cross-field violation reported against ``field`` (dotted, relative to the model)."""
    return PydanticCustomError(
        "case_constraint", "{field}: {message}", {"field": field, "message": message}
    )


class _CaseModel(BaseModel):
    """Base of the case models: raises :class:`CaseError` instead of ``ValidationError``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    _prefix: ClassVar[tuple[str, ...]] = ()
    """Location of this model inside :class:`Case` (``("plate",)``), for error messages."""

    def __init__(self, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise case_error(exc, type(self), self._prefix, Case) from exc

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> Self:
        """Validate ``obj`` (a mapping or model) like pydantic, raising :class:`CaseError`."""
        try:
            return super().model_validate(obj, **kwargs)
        except ValidationError as exc:
            raise case_error(exc, cls, cls._prefix, Case) from exc


# ---------------------------------------------------------------------------------------------
# sections


class Plate(_CaseModel):
    """The flexible panel, clamped at its leading edge and free at its trailing edge."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ("plate",)

    length: float = _num(
        0.27, "m", "L: panel length, from the clamp to the free trailing edge", gt=0.0, lt=100.0
    )
    width: float = _num(0.127, "m", "b: panel width (span)", gt=0.0, lt=100.0)
    thickness: float = _num(
        0.39e-3, "m", "h: panel thickness, less than plate.length", gt=0.0, lt=100.0
    )
    density: float = _num(2840.0, "kg/m^3", "rho_m: panel material density", gt=0.0, lt=1e5)
    youngs_modulus: float = _num(72e9, "Pa", "E: Young's modulus", gt=0.0, lt=1e13)
    poisson_ratio: float = _num(0.3, "1", "nu: Poisson's ratio", ge=0.0, lt=0.5)
    damping_ratio: float = _num(
        0.005, "1", "structural damping, fraction of critical, in every mode", ge=0.0, lt=1.0
    )

    @model_validator(mode="after")
    def _thinner_than_long(self) -> Plate:
        if not self.thickness < self.length:
            raise _constraint(
                "thickness",
                f"must be < plate.length = {fmt_bound(self.length)} m "
                f"(got {fmt_value(self.thickness)})",
            )
        return self

    @property
    def bending_stiffness(self) -> float:
        """Plate bending stiffness D = E h^3 / (12 (1 - nu^2)), N m."""
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    @property
    def mass_per_area(self) -> float:
        """Mass per unit area m_p = rho_m h, kg/m^2."""
        return self.density * self.thickness

    @property
    def time_scale(self) -> float:
        """Structural time scale tau = sqrt(m_p L^4 / D), s."""
        return math.sqrt(self.mass_per_area * self.length**4 / self.bending_stiffness)


class Support(_CaseModel):
    """The rigid flat plate ahead of the clamp (the paper's NACA 0015 support)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ("support",)

    length: float = _num(
        0.1,
        "m",
        "L0: rigid support length ahead of the clamp; 0 = a bare flag clamped at its leading edge",
        ge=0.0,
        lt=100.0,
    )


class Flow(_CaseModel):
    """The incompressible free stream (its speed U is the analysis variable)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ("flow",)

    density: float = _num(
        1.225, "kg/m^3", "rho: fluid density (the paper does not give it)", gt=0.0, lt=1e5
    )


class Model(_CaseModel):
    """Structural and aerodynamic model choices."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ("model",)

    modes: int = _int(
        3, "n_x: number of cantilever bending modes in the Galerkin expansion", ge=1, le=12
    )
    aerodynamics: Aerodynamics = _choice(
        Aerodynamics.THREE_D,
        "finite-span vortex lattice ('3d') or infinite span, the paper's 2D theory ('2d')",
    )


class Lattice(_CaseModel):
    """Discretisation of the vortex lattice and its wake."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ("lattice",)

    chordwise: int = _int(60, "vortex elements along the chord of support + plate", ge=2, le=2000)
    spanwise: int = _int(5, "spanwise strips (ignored for model.aerodynamics = '2d')", ge=1, le=200)
    wake_rows: int = _int(60, "rows of wake vortices kept behind the trailing edge", ge=1, le=20000)
    wake_relaxation: float = _num(
        0.992,
        "1",
        "alpha: the last wake row keeps alpha times its own circulation",
        gt=0.0,
        le=1.0,
    )
    force_sampling: ForceSampling = _choice(
        ForceSampling.SPLIT,
        "where the mode shape weights each element's load: steady part at the vortex and "
        "unsteady part at the collocation point ('split'), all at the vortex ('vortex'), or all "
        "at the collocation point ('collocation')",
    )


class Case(_CaseModel):
    """A complete flagflutter case. ``Case()`` is the paper's case."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    _prefix: ClassVar[tuple[str, ...]] = ()

    name: str = Field(
        "paper",
        min_length=1,
        description="short identifier of the case, used to label results",
        json_schema_extra={"unit": "1"},
    )
    description: str | None = Field(
        None, description="optional free text", json_schema_extra={"unit": "1"}
    )
    plate: Plate = Field(default_factory=Plate, description=Plate.__doc__)
    support: Support = Field(default_factory=Support, description=Support.__doc__)
    flow: Flow = Field(default_factory=Flow, description=Flow.__doc__)
    model: Model = Field(default_factory=Model, description=Model.__doc__)
    lattice: Lattice = Field(default_factory=Lattice, description=Lattice.__doc__)

    @model_validator(mode="after")
    def _plate_resolved(self) -> Case:
        n, length, chord = self.lattice.chordwise, self.plate.length, self.chord
        if n * length < 2.0 * chord * (1.0 - 1e-12):
            n_min = math.ceil(2.0 * chord / length * (1.0 - 1e-12))
            raise _constraint(
                "lattice.chordwise",
                f"must be >= {n_min} so that the plate (L = {fmt_bound(length)} m of "
                f"c = L0 + L = {fmt_bound(chord)} m) carries at least 2 elements (got {n})",
            )
        return self

    @property
    def chord(self) -> float:
        """Total chord of support and plate, c = L0 + L, m."""
        return self.support.length + self.plate.length


SECTIONS: dict[str, type[_CaseModel]] = {  # the tables of a case file, in order
    "plate": Plate,
    "support": Support,
    "flow": Flow,
    "model": Model,
    "lattice": Lattice,
}

