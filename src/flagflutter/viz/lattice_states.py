"""The lattices' circulations over time, for drawing and for ParaView.

Linear model (:mod:`flagflutter.linear.system`): the aerodynamic state is Gamma_bar, the
horseshoe strengths of the planar lattice in units of U dx (:mod:`flagflutter.aero.uvlm`),
strip-major over body and wake.

* :func:`flutter_circulation`: the flutter mode's aerodynamic part, from
  (z A2 + A1) a = (z E2 + E1) theta at z = e^{s dt}, s = 2 pi i f (Re s = 0 at U_f), with theta
  the mode's structural eigenvector (tip w/L = 1);
* :func:`march_circulation`: a march's aerodynamic states replayed from its structural history
  (every step recorded, started from no circulation, as :func:`flagflutter.cubic.lco.run_lco`
  does): A2 a^{k+1} + A1 a^k = E2 theta^{k+1} + E1 theta^k, the march's own aerodynamic
  equation, which is linear (the cubic terms are structural); for the ROM, Gamma = X a +
  (A + B)^{-1} E theta (Eq. 25's static correction).

Large-amplitude model, 3D: :func:`replay_rings` runs the ring lattice
(:class:`~flagflutter.aero.nonlinear.rings3d.RingSheet3D`) along the march's recorded plate
(every step recorded), step by step as the march did with the accepted state, and keeps the
:class:`~flagflutter.aero.nonlinear.rings3d.RingState` (corners and ring strengths) of the
steps asked for.

Units: circulations in m^2/s (SI) unless said.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.linear.system import AeroelasticModel

__all__ = ["flutter_circulation", "march_circulation", "replay_rings"]

Array = NDArray[np.float64]


def _full_lattice(model: AeroelasticModel, gamma_model: NDArray, speed: float) -> NDArray:
    """Model coordinates (na,) or (k, na) -> every vortex of the lattice (n_gamma), m^2/s."""
    scale = speed * model.lattice.dx
    return scale * (np.asarray(gamma_model) @ model.aero.basis.T)


def flutter_circulation(model: AeroelasticModel, result) -> NDArray[np.complex128]:
    """Complex horseshoe strengths of the flutter mode (tip w/L = 1), m^2/s, (n_gamma,).

    Parameters
    ----------
    model : AeroelasticModel
        The operators of the case the flutter result was computed on (full lattice).
    result : FlutterResult
    """
    if result.flutter_speed_m_s is None:
        raise InputError("--paraview: no flutter mode to write (no flutter in the speed range)")
    u = float(result.flutter_speed_m_s)
    s = 2j * math.pi * float(result.flutter_frequency_hz)
    z = np.exp(s * model.time_step(u))
    e = model.downwash_matrix(u)
    theta = np.asarray(result.mode_vector, dtype=complex)
    a = np.linalg.solve(z * model.aero.A + model.aero.B, z * (e @ theta))
    return _full_lattice(model, a, u)


def march_circulation(model: AeroelasticModel, result, indices: NDArray[np.intp]) -> Array:
    """Horseshoe strengths (len(indices), n_gamma), m^2/s, of a cubic-model run's records.

    Parameters
    ----------
    model : AeroelasticModel
        The operators of the run's case.
    result : LcoResult
        A single run of :func:`~flagflutter.cubic.lco.run_lco` (every step recorded from rest
        of the aerodynamics; the ROM at its own step dx / U).
    indices : ndarray of int
        Records wanted, increasing.
    """
    h = result.history
    u = float(result.speed_m_s)
    if h.t.size > 1 and not math.isclose(h.t[1] - h.t[0], h.dt, rel_tol=1e-9):
        raise InputError("--paraview: the march must record every step")
    if result.aero == "rom":
        if not math.isclose(h.dt, model.time_step(u), rel_tol=1e-9):
            raise InputError("--paraview: the ROM's step must be the lattice's dx / U")
        system = model.rom(u, int(result.rom_modes))
        x = model.rom_basis(int(result.rom_modes))[0]
        sv, sd = model._static_parts  # (A + B)^{-1} E, Eq. 25's static correction
        s_e = np.hstack([model.velocity_scale(u) * sv, sd])
    else:
        system = model.full(u)
    theta = np.hstack([h.qdot, h.q])  # (k, 2n): theta = (qdot, q)
    lu = sla.lu_factor(system.a2)
    t_mat = sla.lu_solve(lu, system.a1)
    g2, g1 = sla.lu_solve(lu, system.e2), sla.lu_solve(lu, system.e1)
    idx = np.asarray(indices, dtype=np.intp)
    a = np.zeros(system.n_aero)
    out = np.empty((idx.size, system.n_aero))
    want = {int(k): j for j, k in enumerate(idx)}
    if 0 in want:
        out[want[0]] = a
    drive = theta @ g2.T  # G2 theta^{k}, all k at once
    drive[1:] += theta[:-1] @ g1.T
    for k in range(1, int(idx.max()) + 1):
        a = drive[k] - t_mat @ a
        if k in want:
            out[want[k]] = a
    if result.aero == "rom":
        out = out @ x.T + theta[idx] @ s_e.T
    return _full_lattice(model, out, u)


def replay_rings(case: Case, result, indices: NDArray[np.intp]) -> list:
    """Ring-lattice states of a 3D large-amplitude run at the records ``indices``.

    Parameters
    ----------
    case : Case
        The run's case (``model.aerodynamics = "3d"``).
    result : LargeAmplitudeLcoResult
        A run with its march (every step recorded), prescribed wake (the default).
    indices : ndarray of int
        Records wanted, increasing.

    Returns
    -------
    list of RingState
    """
    from flagflutter.aero.nonlinear.rings3d import RingSheet3D
    from flagflutter.large_amplitude.march3d import Plate3D
    from flagflutter.structure.elastica.plate import elastica

    if case.model.aerodynamics != "3d":
        raise InputError("--paraview: the large-amplitude lattice is written for "
                         "model.aerodynamics = '3d' (got '2d')")
    m = result.march
    if m is None:
        raise InputError("--paraview: this result has no march history")
    if m.t.size > 1 and not math.isclose(m.t[1] - m.t[0], m.dt_s, rel_tol=1e-9):
        raise InputError("--paraview: the march must record every step")
    plate = Plate3D(case, elastica(case.model.modes), linear=result.structure == "linear",
                    interface=result.interface)
    lat = case.lattice
    sheet = RingSheet3D(lat.chordwise, case.plate.width, lat.spanwise, max(2, lat.wake_rows),
                        lat.wake_relaxation, plate.dx, float(result.speed_m_s),
                        case.flow.density, planar=result.aerodynamics == "linear")
    tau = case.plate.time_scale
    idx = [int(k) for k in indices]
    state = sheet.start(plate.body(m.a[0], m.adot[0], tau))
    out = {0: state} if 0 in idx else {}
    for k in range(1, max(idx) + 1):
        state, _ = sheet.step(state, plate.body(m.a[k], m.adot[k], tau))
        if k in idx:
            out[k] = state
    return [out[k] for k in idx]
