"""Large-amplitude aeroelastic time march in 3D: exact plate + nonlinear vortex-ring lattice.

The finite-span model of issue 8: the geometrically exact inextensible plate
(:mod:`flagflutter.structure.elastica.plate`) behind the rigid support, spanwise uniform as in the
paper, in the 3D vortex-ring lattice that follows the deformed surface and sheds its wake from
the actual trailing edge (:mod:`flagflutter.aero.nonlinear.rings3d`). Either nonlinearity can be
switched off: ``structure="linear"`` (the paper's linear modal plate, small-slope kinematics)
and ``aerodynamics="linear"`` (the planar lattice fed with the exact plate's normal velocity).
Both off, the model is the paper's linear discrete-time model (Eq. 24) with the same lattice.

Step t -> t + dt (dt = k dx / U, k = ``time_step_ratio``, 1 by default: the paper's lattice;
h = dt / tau), monolithic: one nonlinear system in the
structure's midpoint velocity v_m (n unknowns), the implicit midpoint rule in canonical form
(as :func:`~flagflutter.structure.elastica.march.march_elastica`),

    R(v_m) = 2 M(a_m) v_m - 2 p + h [K a_m - dT/da(a_m, v_m) + C v_m - Q(v_m)] = 0,
    a_m = a + h v_m / 2,  a' = a + h v_m,  p' = 2 M(a_m) v_m - p,  v' = M(a')^-1 p',

where Q(v_m) runs one lattice step to the plate's new position and velocity (a', v') and
takes the generalised forces of its loads (at t + 1/2, as the virtual work of the panel forces
at a_m). It is solved by quasi-Newton iterations with the Jacobian
dR/dv_m ~ J_struct - h dQ/dv_m|_linear: J_struct by finite differences of the structural
terms, dQ/dv_m of the planar linear lattice at rest (exact for small motions; it carries the
added mass, so light plates converge as heavy ones: no staggered-scheme instability), updated
by Broyden's rank-one formula between iterations, its structural part made current at every
step. The predictor of v_m solves the structural equations with the loads extrapolated from
the last steps (``Stepper3D._predict``). The step itself is
:class:`~flagflutter.large_amplitude.stepper3d.Stepper3D`; this module checks the arguments and
marches. C = diag(2 zeta lambda_i^2),
the package's modal damping.

Units: SI in and out; the structure works in the package's nondimensional form.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.nonlinear.rings3d import Wake3DOptions
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import (
    LargeAmplitudeResult,
    check_run,
    initial_state,
    one_blas_thread,
)
from flagflutter.large_amplitude.plate3d import INTERFACES, Plate3D
from flagflutter.large_amplitude.stepper3d import StepError, Stepper3D

__all__ = ["INTERFACES", "march_large_amplitude_3d", "Plate3D"]

Array = NDArray[np.float64]


@one_blas_thread
def march_large_amplitude_3d(
    case: Case,
    speed: float,
    duration: float,
    *,
    aerodynamics: str = "nonlinear",
    structure: str = "exact",
    interface: str = "exact",
    rest_shape: Array | None = None,
    a0: Array | None = None,
    adot0: Array | None = None,
    initial_amplitude: float = 0.01,
    wake: Wake3DOptions | None = None,
    time_step_ratio: int = 1,
    lumped_wake: int = 0,
    centred_loads: bool = True,
    tol: float = 1e-8,
    max_coupling: int = 30,
    jacobian_every: int = 100,
    frozen_geometry: bool = False,
    max_tip: float = 1.5,
    record_every: int = 1,
    progress: Callable[[float], None] | None = None,
) -> LargeAmplitudeResult:
    """March the 3D large-amplitude model from a deflected shape.

    Parameters
    ----------
    case : Case
        Plate, support, flow and lattice (``lattice.chordwise`` x ``lattice.spanwise`` rings,
        ``lattice.wake_rows`` wake elements with ``lattice.wake_relaxation``);
        ``model.modes`` Ritz functions.
    speed : float
        U, m/s.
    duration : float
        s.
    aerodynamics : {"nonlinear", "linear"}
        Lattice on the deformed surface with its wake shed where the trailing edge is, or the
        planar lattice (aerodynamic nonlinearity off).
    structure : {"exact", "linear"}
        Geometrically exact plate, or the linear modal plate (structural nonlinearity off).
    interface : {"exact", "paper", "paper-loads", "paper-downwash"}
        How the lattice sees the plate. "exact": the surface's own normal and velocity in
        the boundary condition, pressure loads along the deformed normal (follower loads).
        "paper": Eqs. 23 and 5 applied to the exact plate -- downwash U dw/ds + dw/dt from
        the true slope sin(theta) and vertical velocity, loads vertical -- which differs from
        "exact" at third order in the amplitude; with ``aerodynamics="linear"`` it is the
        paper's coupling (a diagnostic: the cubic model's aeroelastic interface on the
        exact plate). "paper-loads" / "paper-downwash": only the loads (vertical) or only
        the downwash (Eq. 23) as the paper, the other part exact.
    rest_shape : ndarray, shape (n,), optional
        Ritz coordinates of the stress-free shape, theta_0(s) = sum a0_i psi_i(s): a plate
        that is curved at rest (a flatness defect); the bending energy is
        1/2 (a - a0)^T K (a - a0). Default: flat.
    a0, adot0 : ndarray, shape (n,), optional
        Initial Ritz coordinates and d a / d(t / tau) (default: the rest shape plus
        ``initial_amplitude`` trailing-edge w/L in the first mode, at rest).
    initial_amplitude : float
    wake : Wake3DOptions, optional
        Prescribed wake without a core by default.
    time_step_ratio : int
        k = U dt / dx, an integer in [1, 20]: the time step in units of the element's
        convection time dx / U (nondimensional). 1 is the paper's lattice (the linear
        discrete-time model at small amplitude). k > 1 takes k times fewer steps; the wake
        keeps its rows one element long (``lattice.wake_rows`` > k of them) and sheds k of them
        a step, their strengths interpolated in time
        (:class:`~flagflutter.aero.nonlinear.rings3d.RingSheet3D`, ``rows_per_step``). An
        approximation (issue 14): its convergence study is in docs/large_amplitude_speed.md.
    lumped_wake : int
        0 (default): the wake's velocity at the body from every wake row. n > 0: the far wake
        in rings doubling in length after every n rings (the first n rows as they are;
        :func:`~flagflutter.aero.nonlinear.far_wake.lumped_wake`), prescribed wake only. An
        approximation (issue 14): on the paper's lattice at 30 m/s, n = 8 moves the cycle's
        r.m.s. by +0.018 % and its frequency by -0.0002 % and takes 26 wake stations instead
        of 60 (docs/large_amplitude_speed.md).
    centred_loads : bool
        The lattice's loads at t + 1/2 formed with the mean of the surface's terms at t and
        t + 1 (normals, tangential relative velocity, spanwise wake velocity; second order in
        dt), or with those of t + 1 (False: the scheme before issue 14, whose limit-cycle
        amplitude is first order in dt, 0.6 % low on the paper's lattice;
        docs/large_amplitude_speed.md). The same at small amplitude.
    tol : float
        Convergence of the step: max-norm of the Newton correction of v_m relative to the
        max-norm of v_m (or of the velocity at t, whichever is larger).
    max_coupling : int
        Iterations per step before the march stops.
    jacobian_every : int
        Steps between fresh step Jacobians by finite differences of the whole step (n lattice
        steps). In between, the structural part is made current at every step (finite
        differences of the structural terms alone, no lattice step) and the lattice's part
        Broyden-updated; refreshed at the next step when one needs more than three
        corrections. (Issue 14: on the paper's lattice at k = 6, tol = 1e-4, 10 / 50 / 100
        gave 2.04 / 1.79 / 1.77 lattice steps a step, the corrections unchanged.)
    frozen_geometry : bool
        The coupling's corrections within a step reuse the deformed lattice's influence
        matrix (its LU) and the wake's velocities at the body from the step's first
        evaluation; the geometry, boundary condition and loads stay those of each iterate.
        An approximation, with its convergence study in docs/large_amplitude_speed.md
        (lever 19); no effect with ``aerodynamics = 'linear'``.
    max_tip : float
        Stop when |w_tip / L| exceeds this.
    record_every : int
    progress : callable, optional
        Fraction done, 0..1.

    Returns
    -------
    LargeAmplitudeResult
        ``coupling_iterations`` is the largest number of iterations in one step; the wall
        time per step is in ``cost_per_step_s`` of the result's ``info``.
    """
    check_run(speed, duration)
    if aerodynamics not in ("nonlinear", "linear"):
        raise InputError(f"aerodynamics: must be 'nonlinear' or 'linear' (got {aerodynamics!r})")
    if structure not in ("exact", "linear"):
        raise InputError(f"structure: must be 'exact' or 'linear' (got {structure!r})")
    if interface not in INTERFACES:
        raise InputError(f"interface: must be one of {', '.join(map(repr, INTERFACES))} "
                         f"(got {interface!r})")
    if interface != "exact" and aerodynamics != "linear":
        raise InputError(f"interface: {interface!r} needs aerodynamics = 'linear' (the paper's "
                         "coupling is defined on the planar lattice)")
    if not (isinstance(record_every, int) and record_every >= 1):
        raise InputError(f"record_every: must be an integer >= 1 (got {record_every!r})")
    ratio = time_step_ratio
    if isinstance(ratio, float) and ratio.is_integer():  # 2.0 from a TOML file or a CLI
        ratio = int(ratio)
    if not (isinstance(ratio, int) and not isinstance(ratio, bool) and 1 <= ratio <= 20):
        raise InputError(f"time_step_ratio: must be an integer in [1, 20] (U dt / dx, got "
                         f"{ratio!r})")
    if ratio >= max(2, case.lattice.wake_rows):
        raise InputError(f"time_step_ratio: must be less than lattice.wake_rows = "
                         f"{case.lattice.wake_rows} (got {ratio!r})")
    if not (isinstance(lumped_wake, int) and not isinstance(lumped_wake, bool)
            and lumped_wake >= 0):
        raise InputError(f"lumped_wake: must be an integer >= 0 (wake rows kept as they are; 0 "
                         f"for none lumped; got {lumped_wake!r})")
    wake = wake if wake is not None else Wake3DOptions()
    if lumped_wake:
        if wake.free:
            raise InputError("lumped_wake: needs a prescribed wake (wake.free = false)")
        wake = replace(wake, lumped_beyond=lumped_wake)
    n = case.model.modes  # Ritz coordinates
    rest = np.zeros(n) if rest_shape is None else np.asarray(rest_shape, dtype=float)
    if rest.shape != (n,) or not np.all(np.isfinite(rest)):
        raise InputError(f"rest_shape: must be {n} finite Ritz coordinates for model.modes = "
                         f"{n} (got shape {rest.shape})")
    stepper = Stepper3D(case, speed, aerodynamics=aerodynamics, structure=structure,
                        interface=interface, rest=rest, wake=wake, time_step_ratio=ratio,
                        centred_loads=centred_loads, tol=tol, max_coupling=max_coupling,
                        jacobian_every=jacobian_every, frozen_geometry=bool(frozen_geometry))
    dt = stepper.dt
    a, v = initial_state(n, lambda x: float(stepper.tip(x)[1]), a0, adot0, initial_amplitude,
                          rest)
    state = stepper.start(a, v)
    coupling = stepper.coupling(state)
    steps = int(round(duration / dt))
    rec_t, rec_a, rec_v = [0.0], [a.copy()], [v.copy()]
    stopped = None
    tick = max(1, steps // 100)
    clock = time.perf_counter()
    done = 0
    for k in range(1, steps + 1):
        try:
            state = stepper.step(state, coupling)
        except StepError as exc:
            stopped = f"{exc} at t = {k * dt:.6g} s"
            break
        done = k
        tip_w = float(stepper.tip(state.a)[1])
        if not abs(tip_w) <= max_tip:
            stopped = f"trailing-edge |w/L| exceeded {max_tip:g} at t = {k * dt:.6g} s"
            break
        if k % record_every == 0:
            rec_t.append(k * dt)
            rec_a.append(state.a.copy())
            rec_v.append(state.v.copy())
        if progress is not None and k % tick == 0:
            progress(k / steps)
    wall = time.perf_counter() - clock
    aa = np.array(rec_a)
    tips = np.array([stepper.tip(x) for x in aa])
    return LargeAmplitudeResult(t=np.array(rec_t), a=aa, adot=np.array(rec_v),
                                tip_w_over_l=tips[:, 1], tip_x_over_l=tips[:, 0],
                                speed_m_s=float(speed), dt_s=dt,
                                coupling_iterations=coupling.worst, stopped=stopped,
                                info={"cost_per_step_s": wall / max(done, 1),
                                      "steps": done, "wall_s": wall,
                                      "mean_iterations": coupling.iterations / max(done, 1),
                                      "lattice_evaluations": coupling.evaluations,
                                      "frozen_evaluations": coupling.frozen_evaluations,
                                      "retried_steps": coupling.retries})
