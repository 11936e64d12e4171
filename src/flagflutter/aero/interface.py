"""Structure-aerodynamics interface: downwash modes (Eq. 23) and generalised forces (Eq. 5).

The panel deflection is w(x, t) = L sum_i q_i(t) Phi_i(x), with the downwash mode
Phi_i(x) = phi_i((x - L0) / L) on the panel (L0 < x <= L0 + L) and 0 on the rigid support
(paper, after Eq. 5); phi_i are the cantilever modes of :mod:`flagflutter.structure.modes`.

Downwash (Eq. 23). The fluid's normal velocity must match the surface's,
v_z = dw/dt + U dw/dx, and the lattice kernel gives the downwash d = -v_z, so at collocation
point i, in the nondimensional units of :mod:`.uvlm` (w_bar = d / U, time t_bar = t / tau),

    w_bar_i = -[ (L / (U tau)) sum_k Phi_k(x_i) qdot_k + sum_k Phi_k'(x_i) q_k ],

Phi' = d phi / d(x/L) being the slope dw/dx per unit q.

Generalised force (Eq. 5), nondimensionalised like the structure (by D b / L^2, see
:mod:`flagflutter.structure.tensors`):

    Q_i = (rho U^2 L^3 / D) * F_i,   F_i = sum_elements Delta_p_bar Phi_i (dx / L) (dy / b),

a strip-area-weighted sum of the Eq. 4 pressure (dy / b = 1 in 2D).

Where Phi_i is sampled matters at coarse lattices (model notes, Section 3). Eq. 4's first term
is the Kutta-Joukowski load of the bound vortex, which acts at the vortex (quarter chord); its
second term is rho times the rate of change of the potential jump, which is uniform between
vortex j and vortex j + 1, an interval whose centre is the collocation point. The default,
``"split"``, samples each part where it acts; ``"vortex"`` and ``"collocation"`` sample both
parts at one point. All three converge to the same limit as dx -> 0 (shown by the convergence
study in the validation docs).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.lattice import Lattice

__all__ = ["ModalInterface", "modal_interface"]

ModeFunction = Callable[[NDArray[np.float64], int], NDArray[np.float64]]

_SAMPLINGS = ("split", "vortex", "collocation")


@dataclass(frozen=True)
class ModalInterface:
    """Mode shapes sampled on the lattice.

    Attributes
    ----------
    shape : ndarray, shape (n_body, n_modes)
        Phi_k at the collocation points (rows ordered like ``lattice.body_index``).
    slope : ndarray, shape (n_body, n_modes)
        d phi_k / d(x / L) at the collocation points.
    steady_weights : ndarray, shape (n_modes, n_body)
        F = steady_weights @ Delta_p_steady + unsteady_weights @ Delta_p_unsteady.
    unsteady_weights : ndarray, shape (n_modes, n_body)
    """

    shape: NDArray[np.float64]
    slope: NDArray[np.float64]
    steady_weights: NDArray[np.float64]
    unsteady_weights: NDArray[np.float64]


def _downwash_mode(
    modes: ModeFunction, x: NDArray[np.float64], support: float, length: float, derivative: int
) -> NDArray[np.float64]:
    """Phi (or its x/L-derivative) at lattice stations x (m); zero on the support."""
    xi = (x - support) / length
    on_panel = xi > 0.0
    out = np.zeros((len(x), modes(np.array([0.5]), 0).shape[0]))
    if np.any(on_panel):
        out[on_panel] = modes(xi[on_panel], derivative).T
    return out


def modal_interface(
    lattice: Lattice,
    modes: ModeFunction,
    panel_length: float,
    force_sampling: str = "split",
) -> ModalInterface:
    """Sample the structural modes on the lattice (Eqs. 5 and 23).

    Parameters
    ----------
    lattice : Lattice
        Its ``support_length`` is L0 and ``chord`` = L0 + L.
    modes : callable
        ``modes(xi, derivative)`` -> array (n_modes, len(xi)) of phi_k^(derivative)(xi),
        xi = x / L in [0, 1].
    panel_length : float
        L, m.
    force_sampling : {"split", "vortex", "collocation"}
        Where Phi weights each element's load (see the module docstring).

    Returns
    -------
    ModalInterface
    """
    if str(force_sampling) not in _SAMPLINGS:
        raise ValueError(
            f"lattice.force_sampling: must be one of {', '.join(map(repr, _SAMPLINGS))} "
            f"(got {force_sampling!r})"
        )
    sampling = str(force_sampling)
    n, m = lattice.chordwise, lattice.spanwise
    l0, length = lattice.support_length, panel_length
    xc = lattice.x_collocation
    xv = lattice.x_vortex[:n]
    shape_c = _downwash_mode(modes, xc, l0, length, 0)
    slope_c = _downwash_mode(modes, xc, l0, length, 1)
    shape_v = _downwash_mode(modes, xv, l0, length, 0)
    area = (lattice.dx / length) * (1.0 / m)
    steady_at = shape_c if sampling == "collocation" else shape_v
    unsteady_at = shape_v if sampling == "vortex" else shape_c
    return ModalInterface(
        shape=np.tile(shape_c, (m, 1)),
        slope=np.tile(slope_c, (m, 1)),
        steady_weights=np.tile(area * steady_at.T, (1, m)),
        unsteady_weights=np.tile(area * unsteady_at.T, (1, m)),
    )
