"""The large-amplitude model's time march: the 2D or 3D lattice after the case (issue 8).

:func:`march_large_amplitude` chooses :func:`~flagflutter.large_amplitude.march2d.
march_large_amplitude_2d` (infinite span, :mod:`flagflutter.aero.nonlinear.sheet2d`) or
:func:`~flagflutter.large_amplitude.march3d.march_large_amplitude_3d` (finite span,
:mod:`flagflutter.aero.nonlinear.rings3d`) after ``case.model.aerodynamics``, with the
aerodynamic and structural nonlinearities switched on or off (:data:`AERODYNAMICS`,
:data:`STRUCTURES`).
"""

from __future__ import annotations

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import LargeAmplitudeResult
from flagflutter.large_amplitude.march2d import march_large_amplitude_2d
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d

__all__ = [
    "AERODYNAMICS",
    "STRUCTURES",
    "LargeAmplitudeResult",
    "march_large_amplitude",
    "march_large_amplitude_2d",
    "march_large_amplitude_3d",
]

AERODYNAMICS = ("nonlinear", "linear")
STRUCTURES = ("exact", "linear")


def march_large_amplitude(
    case: Case,
    speed: float,
    duration: float,
    *,
    aerodynamics: str = "nonlinear",
    structure: str = "exact",
    **options,
) -> LargeAmplitudeResult:
    """March the large-amplitude model of ``case`` (2D or 3D after ``case.model.aerodynamics``).

    Parameters
    ----------
    case : Case
    speed : float
        U, m/s.
    duration : float
        s.
    aerodynamics : {"nonlinear", "linear"}
        The lattice follows the deformed plate and its wake is shed from the actual trailing
        edge ("nonlinear"), or stays planar (the paper's linear lattice, fed with the exact
        plate's normal velocity): the aerodynamic nonlinearity switched off. 3D only for
        "linear".
    structure : {"exact", "linear"}
        Geometrically exact plate or the linear modal plate (structural nonlinearity off).
    **options
        ``a0``, ``adot0``, ``initial_amplitude``, ``record_every``, ``progress``, ``tol``,
        ``max_coupling``, ``max_tip`` and the wake options of the chosen model.

    Returns
    -------
    LargeAmplitudeResult
    """
    if aerodynamics not in AERODYNAMICS:
        raise InputError(f"aerodynamics: must be one of {', '.join(map(repr, AERODYNAMICS))} "
                         f"(got {aerodynamics!r})")
    if structure not in STRUCTURES:
        raise InputError(f"structure: must be one of {', '.join(map(repr, STRUCTURES))} "
                         f"(got {structure!r})")
    if case.model.aerodynamics == "2d":
        if aerodynamics != "nonlinear":
            raise InputError("aerodynamics: 'linear' needs model.aerodynamics = '3d' (the 2D "
                             "large-amplitude model has the nonlinear lattice only)")
        for name, neutral in (("interface", "exact"), ("rest_shape", None),
                              ("time_step_ratio", 1), ("lumped_wake", 0),
                              ("frozen_geometry", False)):
            value = options.pop(name, None)
            if value is not None and (neutral is None or value != neutral):
                raise InputError(f"{name}: only in the 3D large-amplitude model "
                                 "(model.aerodynamics = '3d')")
        return march_large_amplitude_2d(case, speed, duration, structure=structure, **options)
    return march_large_amplitude_3d(case, speed, duration, aerodynamics=aerodynamics,
                                    structure=structure, **options)
