"""In-vacuo modes of the cantilevered plate: natural frequencies, shapes and backbones.

The structural model is the Galerkin expansion of Tang, Yamamoto & Dowell (2003), Sec. 2.2,
Eq. (20): ``w / L = sum_i q_i phi_i(x / L)`` on the clamped-free beam modes ``phi_i`` of
:mod:`flagflutter.structure.modes`. The linear part of Eq. (21) is diagonal in these modes
(``M_ii = 1``), so the natural circular frequencies are ``omega_i = lambda_i**2`` in the time unit
``tau = sqrt(m_p L^4 / D)``, ``D = E h^3 / (12 (1 - nu^2))``, ``m_p = rho_m h``, and in hertz

    f_i = lambda_i**2 / (2 pi tau),

with ``lambda_i`` the roots of ``cos(lambda) cosh(lambda) = -1``. For the paper's plate
(Sec. 4, first paragraph) the paper computes 4.57, 28.62, 80.15 Hz; this module does not use
those numbers, it only computes (the tests compare).

Since ``tau`` is proportional to ``1 / h`` at fixed ``L``, ``E``, ``rho_m``, ``nu``, every
frequency is proportional to the thickness ``h``; the mode shapes and the nondimensional backbone
coefficients do not depend on the material or on the dimensions at all.

The backbone coefficients are the single-mode harmonic-balance coefficients of
:func:`flagflutter.structure.backbone_coefficients`: keeping mode ``m`` alone in the undamped,
unforced Eq. (21), ``omega / omega_0 = 1 + c (w_tip / L)**2 + O(w_tip**4)``, with ``c`` split into
the curvature (hardening, ``> 0``) and axial-inertia (softening, ``< 0``) parts. They explain the
direction of the frequency shifts of the nonlinear forced response of Sec. 4.1.1 (stiffness only:
up; inertia only: down; both: down for the second mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case, load_case
from flagflutter.structure import (
    BackboneCoefficient,
    backbone_coefficients,
    cantilever_roots,
    mode_shapes,
    structural_tensors,
)

if TYPE_CHECKING:  # pragma: no cover - typing only; xarray is the optional "data" extra
    import xarray

__all__ = ["DEFAULT_STATIONS", "ModesResult", "run_modes"]

FloatArray = NDArray[np.float64]

DEFAULT_STATIONS = 101
"""Default number of equally spaced stations ``x / L`` in ``[0, 1]`` for the mode shapes."""


def _read_only(values: Any) -> FloatArray:
    arr = np.array(values, dtype=float)  # a private copy
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class ModesResult:
    """Natural frequencies, mode shapes and backbone coefficients of the plate in vacuo.

    All arrays are read-only copies. ``n`` is the number of Galerkin modes (``case.model.modes``)
    and ``p`` the number of stations along the plate.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n,)
        Natural frequencies ``f_i = lambda_i**2 / (2 pi tau)``, Hz.
    omega_nondim : ndarray, shape (n,)
        Nondimensional natural circular frequencies ``omega_i tau = lambda_i**2``.
    roots : ndarray, shape (n,)
        ``lambda_i = beta_i L``, roots of ``cos(lambda) cosh(lambda) = -1`` (1.8751, 4.6941, ...).
    backbone : list of BackboneCoefficient, length n
        Single-mode backbone coefficients ``c`` of ``omega / omega_0 = 1 + c (w_tip / L)**2``
        (nondimensional): ``stiffness`` (curvature, hardening), ``inertia`` (axial inertia,
        softening) and ``total``. Entry ``i - 1`` is mode ``i``.
    x : ndarray, shape (p,)
        Stations ``x / L`` from the clamp (0) to the trailing edge (1), nondimensional.
    shapes : ndarray, shape (n, p)
        Mode shapes ``phi_i(x / L)``, nondimensional, normalised to
        ``int_0^1 phi_i phi_j d(x / L) = delta_ij`` with ``phi_i(1) = +2``.
    time_scale_s : float
        Structural time scale ``tau = sqrt(m_p L^4 / D)``, s.
    bending_stiffness_n_m : float
        Plate bending stiffness ``D = E h^3 / (12 (1 - nu^2))``, N m.
    mass_per_area_kg_m2 : float
        Mass per unit area ``m_p = rho_m h``, kg/m^2.
    """

    frequencies_hz: FloatArray
    omega_nondim: FloatArray
    roots: FloatArray
    backbone: list[BackboneCoefficient]
    x: FloatArray
    shapes: FloatArray
    time_scale_s: float
    bending_stiffness_n_m: float
    mass_per_area_kg_m2: float

    def __post_init__(self) -> None:
        for name in ("frequencies_hz", "omega_nondim", "roots", "x", "shapes"):
            object.__setattr__(self, name, _read_only(getattr(self, name)))
        object.__setattr__(self, "backbone", list(self.backbone))
        n, p = self.frequencies_hz.shape[0], self.x.shape[0]
        for name, shape in (
            ("frequencies_hz", (n,)),
            ("omega_nondim", (n,)),
            ("roots", (n,)),
            ("x", (p,)),
            ("shapes", (n, p)),
        ):
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name} has shape {getattr(self, name).shape}, expected {shape}")
        if len(self.backbone) != n:
            raise ValueError(f"backbone has {len(self.backbone)} entries, expected {n}")

    @property
    def n_modes(self) -> int:
        """Number of modes ``n``."""
        return int(self.frequencies_hz.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (plain Python numbers; the mode shapes are left out).

        Returns
        -------
        dict
            ``"frequencies_hz"`` (list of n floats, Hz); ``"backbone"`` (list of n
            ``{"stiffness", "inertia", "total"}`` dicts, nondimensional, mode 1 first);
            ``"omega_nondim"`` and ``"roots"`` (lists of n floats, nondimensional);
            ``"time_scale_s"`` (s), ``"bending_stiffness_n_m"`` (N m) and
            ``"mass_per_area_kg_m2"`` (kg/m^2). The shapes are in :meth:`to_dataset`.
        """
        return {
            "frequencies_hz": [float(f) for f in self.frequencies_hz],
            "backbone": [
                {
                    "stiffness": float(b.stiffness),
                    "inertia": float(b.inertia),
                    "total": float(b.total),
                }
                for b in self.backbone
            ],
            "omega_nondim": [float(w) for w in self.omega_nondim],
            "roots": [float(r) for r in self.roots],
            "time_scale_s": float(self.time_scale_s),
            "bending_stiffness_n_m": float(self.bending_stiffness_n_m),
            "mass_per_area_kg_m2": float(self.mass_per_area_kg_m2),
        }

    def to_dataset(self) -> xarray.Dataset:
        """The result as an :class:`xarray.Dataset` (needs the optional ``data`` extra).

        Returns
        -------
        xarray.Dataset
            Coordinates ``mode`` (1..n) and ``x`` (``x / L``, p stations). Variables on ``mode``:
            ``frequency`` (Hz), ``omega_nondim``, ``root``, ``backbone_stiffness``,
            ``backbone_inertia``, ``backbone_total`` (nondimensional); on ``(mode, x)``:
            ``shape`` (``phi_i(x / L)``). Every variable has ``units`` and ``long_name``
            attributes; the dataset attributes hold ``time_scale_s``,
            ``bending_stiffness_n_m``, ``mass_per_area_kg_m2`` and a reference. Only numbers
            and strings are used, so the dataset writes to netCDF 3 and 4.

        Raises
        ------
        ImportError
            If xarray is not installed (``pip install 'flagflutter[data]'``).
        """
        try:
            import xarray as xr
        except ModuleNotFoundError as exc:  # pragma: no cover - depends on the installation
            raise ImportError(
                "ModesResult.to_dataset needs xarray: pip install 'flagflutter[data]'"
            ) from exc

        def along_mode(values: Any, units: str, long_name: str) -> tuple[Any, ...]:
            return (
                "mode",
                np.asarray(values, dtype=float),
                {"units": units, "long_name": long_name},
            )

        bb = self.backbone
        data_vars = {
            "frequency": along_mode(self.frequencies_hz, "Hz", "natural frequency in vacuo"),
            "omega_nondim": along_mode(
                self.omega_nondim, "1", "nondimensional circular frequency omega tau = lambda^2"
            ),
            "root": along_mode(self.roots, "1", "lambda: root of cos(lambda) cosh(lambda) = -1"),
            "backbone_stiffness": along_mode(
                [b.stiffness for b in bb], "1", "backbone coefficient, curvature (hardening) part"
            ),
            "backbone_inertia": along_mode(
                [b.inertia for b in bb], "1", "backbone coefficient, axial-inertia (softening) part"
            ),
            "backbone_total": along_mode(
                [b.total for b in bb],
                "1",
                "backbone coefficient c of omega / omega_0 = 1 + c (w_tip / L)^2",
            ),
            "shape": (
                ("mode", "x"),
                np.asarray(self.shapes, dtype=float),
                {
                    "units": "1",
                    "long_name": "mode shape phi(x / L), int phi^2 = 1, phi(1) = 2",
                },
            ),
        }
        mode_attrs = {"units": "1", "long_name": "cantilever bending mode number"}
        x_attrs = {"units": "1", "long_name": "x / L from the clamp (0) to the trailing edge (1)"}
        coords = {
            "mode": ("mode", np.arange(1, self.n_modes + 1, dtype=np.int32), mode_attrs),
            "x": ("x", np.asarray(self.x, dtype=float), x_attrs),
        }
        attrs = {
            "title": "in-vacuo modes of a cantilevered plate",
            "reference": "Tang, Yamamoto & Dowell (2003), J. Fluids Struct. 17, Sec. 2.2, Eq. 20",
            "time_scale_s": float(self.time_scale_s),
            "bending_stiffness_n_m": float(self.bending_stiffness_n_m),
            "mass_per_area_kg_m2": float(self.mass_per_area_kg_m2),
        }
        return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


def run_modes(case: Case | None = None, *, n_stations: int = DEFAULT_STATIONS) -> ModesResult:
    """Natural frequencies, mode shapes and backbone coefficients of a case's plate in vacuo.

    Parameters
    ----------
    case : Case, optional
        The case; default: the built-in paper case (:func:`flagflutter.case.load_case`). Uses
        ``case.plate`` (L, h, rho_m, E, nu) and ``case.model.modes`` (``n``).
    n_stations : int, optional
        Number of equally spaced stations ``x / L`` in ``[0, 1]`` for the mode shapes
        (default 101, at least 2).

    Returns
    -------
    ModesResult
        ``f_i = lambda_i**2 / (2 pi tau)`` in Hz (Sec. 2.2, Eq. 20 modes; the paper's Sec. 4
        values for its plate are 4.57, 28.62, 80.15 Hz), the shapes ``phi_i(x / L)`` and the
        single-mode backbone coefficients of Eq. (21).

    Raises
    ------
    ValueError
        If ``n_stations < 2``.
    """
    if n_stations < 2:
        raise ValueError(f"n_stations must be >= 2, got {n_stations}")
    if case is None:
        case = load_case()
    n = case.model.modes
    plate = case.plate
    tau = plate.time_scale
    roots = cantilever_roots(n)
    omega = roots**2
    x = np.linspace(0.0, 1.0, int(n_stations))
    return ModesResult(
        frequencies_hz=omega / (2.0 * math.pi * tau),
        omega_nondim=omega,
        roots=roots,
        backbone=backbone_coefficients(structural_tensors(n)),
        x=x,
        shapes=mode_shapes(n, x),
        time_scale_s=tau,
        bending_stiffness_n_m=plate.bending_stiffness,
        mass_per_area_kg_m2=plate.mass_per_area,
    )
