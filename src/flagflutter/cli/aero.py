"""``flagflutter aero steady`` and ``flagflutter aero heave``: rigid-wing lattice checks.

Options not given come from the case: chord c = L0 + L, span = ``plate.width``, the lattice
and ``model.aerodynamics``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from flagflutter.case import Aerodynamics
from flagflutter.cli.common import (
    CaseArg,
    JsonOpt,
    SetOpt,
    emit,
    function,
    load,
    no_default,
    running,
)

ChordOpt = Annotated[float | None, no_default("Wing chord, m; default: the case's c = L0 + L.")]
SpanOpt = Annotated[float | None, no_default("Wing span, m; default: the case's plate.width.")]
ChordwiseOpt = Annotated[int | None, no_default("Chordwise elements; default: lattice.chordwise.")]
SpanwiseOpt = Annotated[int | None, no_default("Spanwise strips; default: lattice.spanwise.")]
AerodynamicsOpt = Annotated[
    Aerodynamics | None, no_default("3d or 2d (infinite span); default: model.aerodynamics.")
]


def _rigid(name: str, title: str, case: Path | None, overrides: list[str] | None,
           as_json: bool, fixed: dict[str, Any], **wing: Any) -> None:
    """Run ``flagflutter.aero.rigid.<name>`` on a wing and print its result.

    Parameters
    ----------
    name, title
        The function of :mod:`flagflutter.aero.rigid` and the title of the result's table.
    case, overrides, as_json
        The command's CASE, ``--set`` and ``--json``.
    fixed
        Keyword arguments passed as they are.
    **wing
        Keyword arguments that default to the case's (``None``: not given): ``chord`` (c =
        L0 + L), ``span`` (``plate.width``), ``chordwise``, ``spanwise``, ``wake_rows``,
        ``wake_relaxation`` (``lattice.*``) and ``aerodynamics`` (``model.aerodynamics``).
    """
    c = load(case, overrides)
    run = function("flagflutter.aero.rigid", name)
    defaults = {
        "chord": c.chord,
        "span": c.plate.width,
        "chordwise": c.lattice.chordwise,
        "spanwise": c.lattice.spanwise,
        "wake_rows": c.lattice.wake_rows,
        "wake_relaxation": c.lattice.wake_relaxation,
        "aerodynamics": c.model.aerodynamics,
    }
    with running():
        result = run(**fixed, **{k: defaults[k] if v is None else v for k, v in wing.items()})
    emit(result, as_json, title)


def steady(
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Steady lift-curve slope of a rigid flat rectangular wing by the vortex lattice."""
    _rigid("steady_lift_slope", "steady lift slope", case, overrides, as_json, {}, chord=chord,
           span=span, chordwise=chordwise, spanwise=spanwise, aerodynamics=aerodynamics)


def heave(
    reduced_frequency: Annotated[float, no_default("Reduced frequency k = omega c / (2 U).")],
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    wake_rows: Annotated[int | None, no_default("Wake rows; default: lattice.wake_rows.")] = None,
    wake_relaxation: Annotated[float | None, no_default(
        "Relaxation of the last wake row; default: lattice.wake_relaxation (0.992)."
    )] = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Lift of a rigid flat wing in harmonic heave, compared with Theodorsen's function."""
    _rigid("heave_response", "harmonic heave", case, overrides, as_json,
           {"reduced_frequency": reduced_frequency}, chord=chord, span=span, chordwise=chordwise,
           spanwise=spanwise, wake_rows=wake_rows, wake_relaxation=wake_relaxation,
           aerodynamics=aerodynamics)
