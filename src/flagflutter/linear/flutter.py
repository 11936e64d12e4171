"""Linear flutter: eigenvalues against speed, flutter speed and frequency (paper Section 4.1.2).

With the nonlinear terms off, Eq. 24 (full model) or Eq. 25 (reduced-order model) is a linear
discrete-time system at each speed U. Its structural eigenvalue branches are tracked in U from
their in-vacuo values (:mod:`.eigen`); the flutter speed is where the first branch's growth rate
Re(s), s = ln(z) / dt, crosses zero, found by Brent's method to a stated tolerance (not read
off the grid), and checked by a dense eigen-solve of the whole pencil.

The full model is tracked through its exact wake-condensed z-domain form
(:mod:`flagflutter.linear.transfer`, body-sized solves), the ROM through its small dense pencil.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.linear.eigen import (
    NEUTRAL,
    SHARE_FOUND,
    SHARE_MIN,
    BranchRoot,
    TrackLoss,
    in_vacuo_guesses,
    newton_root,
    structural_share,
    track_branches,
)
from flagflutter.linear.factored import factored_system
from flagflutter.linear.system import AeroelasticModel, DiscreteSystem, build_model
from flagflutter.linear.wake_branches import bracket_back, go_on_alone
from flagflutter.structure.modes import mode_shapes

DENSE_CHECK_MAX = 2500  # largest aerodynamic size (vortices) for the dense verification solve

__all__ = ["FlutterResult", "run_flutter", "flutter_speed", "refine_flutter"]


@dataclass(frozen=True)
class FlutterResult:
    """Outcome of a linear flutter analysis.

    Attributes
    ----------
    flutter_speed_m_s : float or None
        U_f, m/s (None if the structure is stable over the whole speed range).
    flutter_frequency_hz : float or None
        Im(s) / (2 pi) of the critical branch at U_f, Hz.
    critical_branch : int or None
        Index (0-based, ordered like the in-vacuo modes) of the branch that goes unstable.
    mode_participation : ndarray, shape (n,)
        |q_i| / ||q|| of the flutter eigenvector's displacement part (orthonormal modes, so the
        squares sum to 1).
    mode_shape : ndarray, complex, shape (p,)
        Flutter deflection w(x)/w(L) at ``mode_x`` (tip normalised to 1).
    mode_x : ndarray, shape (p,)
        x / L stations of ``mode_shape``.
    mode_vector : ndarray, complex, shape (2n,)
        Flutter eigenvector (qdot, q) in nondimensional units, scaled so that the tip
        deflection sum_i q_i phi_i(1) is 1 (qdot is d/d(t/tau)).
    speeds : ndarray, shape (k,)
        Speeds of the branch tracking, m/s.
    eigenvalues : ndarray, complex, shape (k, n)
        Continuous-time eigenvalues s of the n structural branches (upper half-plane), 1/s.
    aero : str
        "full" or "rom".
    rom_modes : int or None
        Number of real aerodynamic ROM coordinates (None for the full model).
    aero_states : int
        Size of the aerodynamic model used.
    natural_frequencies_hz : ndarray, shape (n,)
    reduced_flutter_velocity : float or None
        U* = U_f L sqrt(m_p / D), nondimensional.
    dense_growth_rate_per_s : float or None
        Max Re(s) over all eigenvalues of the pencil at U_f by a dense solve (should be ~0).
    tolerance_m_s : float
        Bracketing tolerance of U_f.
    notes : list of str
        Warnings raised by the checks.
    """

    flutter_speed_m_s: float | None
    flutter_frequency_hz: float | None
    critical_branch: int | None
    mode_participation: NDArray[np.float64]
    mode_shape: NDArray[np.complex128]
    mode_x: NDArray[np.float64]
    mode_vector: NDArray[np.complex128]
    speeds: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]
    aero: str
    rom_modes: int | None
    aero_states: int
    natural_frequencies_hz: NDArray[np.float64]
    reduced_flutter_velocity: float | None
    dense_growth_rate_per_s: float | None
    tolerance_m_s: float
    notes: list[str] = field(default_factory=list)

    @property
    def damping(self) -> NDArray[np.float64]:
        """Re(s) of the branches, 1/s, shape (k, n)."""
        return self.eigenvalues.real

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        """Im(s) / (2 pi) of the branches, Hz, shape (k, n)."""
        return self.eigenvalues.imag / (2.0 * math.pi)

    def to_dataset(self):
        """Damping and frequency of the branches against speed (paper Fig. 4) as xarray.

        Requires the optional ``xarray`` dependency (``pip install 'flagflutter[data]'``).
        """
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_dataset needs xarray: pip install 'flagflutter[data]'") from exc
        branch = np.arange(1, self.eigenvalues.shape[1] + 1)
        ds = xr.Dataset(
            {
                "damping": (("speed", "branch"), self.damping,
                            {"units": "1/s", "long_name": "Re(s), growth rate"}),
                "frequency": (("speed", "branch"), self.frequencies_hz,
                              {"units": "Hz", "long_name": "Im(s) / 2 pi"}),
                "mode_shape_real": (("x",), self.mode_shape.real,
                                    {"units": "1", "long_name": "flutter mode w/w_tip, real"}),
                "mode_shape_imag": (("x",), self.mode_shape.imag,
                                    {"units": "1", "long_name": "flutter mode w/w_tip, imag"}),
                "mode_participation": (("mode",), self.mode_participation,
                                       {"units": "1", "long_name": "|q_i| / ||q||"}),
            },
            coords={
                "speed": ("speed", self.speeds, {"units": "m/s", "long_name": "flow speed U"}),
                "branch": ("branch", branch, {"long_name": "structural branch (in-vacuo mode)"}),
                "x": ("x", self.mode_x, {"units": "1", "long_name": "x / L from the clamp"}),
                "mode": ("mode", branch, {"long_name": "cantilever mode"}),
            },
            attrs={
                "title": "flagflutter linear flutter",
                "aero": self.aero,
                "flutter_speed_m_s": np.nan if self.flutter_speed_m_s is None
                else self.flutter_speed_m_s,
                "flutter_frequency_hz": np.nan if self.flutter_frequency_hz is None
                else self.flutter_frequency_hz,
            },
        )
        return ds

    def branches_csv(self) -> str:
        """The branch eigenvalues as CSV text: speed_m_s, branch, damping_per_s, frequency_hz."""
        lines = ["speed_m_s,branch,damping_per_s,frequency_hz"]
        for u, row in zip(self.speeds, self.eigenvalues, strict=True):
            for j, s in enumerate(row, start=1):
                lines.append(f"{u:.10g},{j},{s.real:.10g},{s.imag / (2 * math.pi):.10g}")
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict:
        """The headline numbers (the JSON of ``flagflutter flutter``)."""
        return {
            "flutter_speed_m_s": self.flutter_speed_m_s,
            "flutter_frequency_hz": self.flutter_frequency_hz,
            "mode_participation": self.mode_participation.tolist(),
            "critical_branch": self.critical_branch,
            "reduced_flutter_velocity": self.reduced_flutter_velocity,
            "aero": self.aero,
            "rom_modes": self.rom_modes,
            "aero_states": self.aero_states,
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "dense_growth_rate_per_s": self.dense_growth_rate_per_s,
            "tolerance_m_s": self.tolerance_m_s,
            "notes": list(self.notes),
        }

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


def _speed_grid(speed_range: tuple[float, float], points: int) -> NDArray[np.float64]:
    lo, hi = (float(v) for v in speed_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi <= 1e4):
        raise InputError(
            f"speed_range: must satisfy 0 < speed_min < speed_max <= 1e4 m/s (got {lo}, {hi})"
        )
    if not 3 <= points <= 10000:
        raise InputError(f"points: must be in [3, 10000] (got {points})")
    return np.linspace(lo, hi, int(points))


def run_flutter(
    case: Case | None = None,
    *,
    aero: str = "full",
    rom_modes: int = 11,
    speed_range: tuple[float, float] = (5.0, 60.0),
    points: int = 56,
    tolerance: float = 1e-3,
    model: AeroelasticModel | None = None,
    progress: Callable[[int, int], None] | None = None,
    solver: str = "factored",
) -> FlutterResult:
    """Linear flutter analysis of a case.

    Parameters
    ----------
    case : Case, optional
        Default: the built-in paper case.
    aero : {"full", "rom"}
        Full vortex-lattice model (Eq. 24) or the reduced-order model (Eq. 25).
    rom_modes : int
        Aerodynamic eigenmodes of the ROM (Ra), ignored for ``aero="full"``.
    speed_range : (float, float)
        Speeds scanned, m/s. The low end should keep dt = dx / U small against the highest
        structural period (the Tustin step warps frequency by (omega dt)^2 / 12).
    points : int
        Speeds of the tracking grid (the root is then refined, not read off the grid).
    tolerance : float
        Absolute tolerance of U_f, m/s.
    model : AeroelasticModel, optional
        Prebuilt operators of ``case`` (saves the build when sweeping options).
    progress : callable, optional
        ``progress(done, total)`` after each speed of the tracking grid.
    solver : {"factored", "condensed"}
        How the full model's F(z) is evaluated: from one factorisation of the body kernel
        with the low-rank wake term by Woodbury (:mod:`.factored`, default), or with an LU of
        the condensed body matrix at every trial z (:mod:`flagflutter.linear.transfer`). The two are
        the same F(z) to round-off; the first is ~10x faster. Ignored for the ROM.

    Returns
    -------
    FlutterResult
    """
    case = case if case is not None else Case()
    model = model if model is not None else build_model(case)
    aero = str(aero)
    if aero not in ("full", "rom"):
        raise InputError(f"aero: must be one of 'full', 'rom' (got {aero!r})")
    if not (0 < tolerance < 1):
        raise InputError(f"tolerance: must be in (0, 1) m/s (got {tolerance})")
    if str(solver) not in ("factored", "condensed"):
        raise InputError(f"solver: must be one of 'factored', 'condensed' (got {solver!r})")
    speeds = _speed_grid(speed_range, points)

    def system_at(u: float):
        if aero == "rom":
            return model.rom(u, rom_modes)
        if str(solver) == "factored":
            return factored_system(model, u)
        return model.condensed(u)

    sys0 = system_at(float(speeds[0]))
    z0 = in_vacuo_guesses(
        model.tensors.omega, case.plate.damping_ratio, model.time_scale, sys0.dt
    )
    wake_rows = model.lattice.wake_rows if aero == "full" else None
    losses: list[TrackLoss] = []
    linked_out: list = []
    try:
        s_hist, _ = track_branches(system_at, speeds, z0, progress=progress,
                                   wake_rows=wake_rows, losses=losses, linked=linked_out,
                                   alone=go_on_alone)
    except RuntimeError as exc:
        w_max = float(model.tensors.omega.max() / model.time_scale)
        w_dt = w_max * sys0.dt
        hint = (f"; the step dx/U resolves the highest mode by omega dt = {w_dt:.2f} rad there "
                f"(omega dt <= 1 from {w_max * model.lattice.dx:.3g} m/s): raise speed_min, use "
                "fewer model.modes or a finer lattice.chordwise") if w_dt > 1.0 else ""
        raise InputError(f"speed_range: the structural roots could not be followed from "
                         f"speed_min = {speeds[0]:g} m/s ({exc}){hint}") from None
    n = model.n_modes
    rom_used = model.rom_basis(rom_modes)[3] if aero == "rom" else None
    aero_states = model.lattice.n_gamma if aero == "full" else rom_used
    notes: list[str] = []
    tracked = np.all(np.isfinite(s_hist), axis=1)
    linked = linked_out[0]
    loss = losses[0] if losses else None
    found_rows = np.isfinite(s_hist)
    per_branch = bool(wake_rows) and not tracked.all() and found_rows[-1].any()
    stop = float(speeds[np.argmin(tracked)])
    if per_branch:  # branches followed one by one among the wake's roots (eigen.py)
        notes.extend(_branch_notes(s_hist, speeds, losses))
    elif not tracked.all():
        stop = float(speeds[np.argmin(tracked)])
        notes.append(
            f"eigenvalue tracking stopped below {stop:g} m/s: {_loss_text(loss)}; results "
            "above are missing"
        )
        # dt = dx / U: at low speed the highest in-vacuo mode may be sampled too coarsely
        w_dt = float(model.tensors.omega.max() / model.time_scale * model.time_step(stop))
        if w_dt > 1.0:
            notes.append(
                f"at {stop:g} m/s the time step dx/U resolves the highest mode by "
                f"omega dt = {w_dt:.2f} rad (> 1; aliasing beyond pi): raise speed_range's low "
                "end, use fewer model.modes or a finer lattice.chordwise"
            )
    if per_branch:
        growth = s_hist.real.max(axis=1, initial=-np.inf, where=found_rows)
    else:
        growth = np.where(tracked, s_hist.real.max(axis=1, initial=-np.inf,
                                                   where=tracked[:, None]), -np.inf)
    unstable = np.nonzero(growth > 0.0)[0]
    common = dict(
        speeds=speeds,
        eigenvalues=s_hist,
        aero=aero,
        rom_modes=rom_used,
        aero_states=aero_states,
        natural_frequencies_hz=model.natural_frequencies_hz,
        tolerance_m_s=tolerance,
        mode_x=np.linspace(0.0, 1.0, 101),
    )
    p = case.plate

    def result(u_f: float, root, branch: int | None) -> FlutterResult:
        tip = mode_shapes(n, np.array([1.0]), 0)[:, 0] @ root.theta[n:]
        vector = root.theta / tip
        q = vector[n:]
        participation = np.abs(q) / np.linalg.norm(q)
        shape = mode_shapes(n, common["mode_x"], 0).T @ q
        dense: float | None = None
        if aero == "rom" or model.lattice.n_gamma <= DENSE_CHECK_MAX:
            dense_sys = _dense_system(model, u_f, aero, rom_modes)
            s_all = dense_sys.continuous(dense_sys.eigenvalues())
            s_all = s_all[np.isfinite(s_all)]
            dense = float(s_all.real.max())  # reported as computed, neutral roots included
            live = s_all[np.abs(s_all.real) * dense_sys.dt >= NEUTRAL]  # judged without them
            rate = float(live.real.max()) if len(live) else -math.inf
            s_dense = complex(live[np.argmax(live.real)]) if len(live) else 0j
            if rate > 0 and abs(s_dense - root.s) > 1e-6 * abs(root.s):
                notes.append(
                    f"dense check: another eigenvalue (s = {s_dense:.4g}) is unstable at U_f; "
                    "a branch that the tracking does not follow"
                )
        else:
            notes.append(f"dense check skipped: {model.lattice.n_gamma} vortices")
        return FlutterResult(
            flutter_speed_m_s=u_f,
            flutter_frequency_hz=root.s.imag / (2.0 * math.pi),
            critical_branch=int(np.argmax(participation)) if branch is None else branch,
            mode_participation=participation,
            mode_shape=shape,
            mode_vector=vector,
            reduced_flutter_velocity=u_f * p.length * math.sqrt(p.mass_per_area
                                                                 / p.bending_stiffness),
            dense_growth_rate_per_s=dense,
            notes=notes,
            **common,
        )

    if len(unstable) == 0:
        dense_ok = aero == "rom" or model.lattice.n_gamma <= DENSE_CHECK_MAX
        if not tracked.all() and dense_ok:
            # the tracking stopped where branches met (a coalescence is a common way to
            # flutter): go on with dense eigenvalues of the whole pencil above that speed
            found = _dense_continuation(model, aero, rom_modes, speeds, int(np.argmin(tracked)),
                                        system_at, tolerance)
            if found is not None:
                u_f, root = found
                notes.append(
                    "flutter found by dense eigenvalues after the tracking stopped; "
                    "critical_branch is the mode of largest participation"
                )
                return result(u_f, root, None)
            notes.append(f"dense eigenvalues of the whole pencil from {stop:g} m/s on: no "
                         "unstable mode")
        elif not tracked.all() and not per_branch:
            raise InputError(_lost_message(loss, speeds, model, wake_rows), field="speed_range")
        # (one by one among the wake's roots, a branch without a root of its own was searched
        # for at each speed: no root of share >= SHARE_FOUND in its window, up to Re s =
        # w / 4, i.e. none unstable there)
        top = speeds[-1]
        notes.append(f"no flutter between {speeds[0]:g} and {top:g} m/s")
        return FlutterResult(
            flutter_speed_m_s=None,
            flutter_frequency_hz=None,
            critical_branch=None,
            mode_participation=np.full(n, np.nan),
            mode_shape=np.full(101, np.nan, dtype=complex),
            mode_vector=np.full(2 * n, np.nan, dtype=complex),
            reduced_flutter_velocity=None,
            dense_growth_rate_per_s=None,
            notes=notes,
            **common,
        )
    i = int(unstable[0])
    if i == 0:
        raise InputError(
            f"speed_range: the system is already unstable at speed_min = {speeds[0]:g} m/s; "
            "lower it"
        )
    branch = int(np.argmax(np.where(found_rows[i], s_hist[i].real, -np.inf)))
    u_lo, u_hi = float(speeds[i - 1]), float(speeds[i])
    s_lo, s_hi = s_hist[i - 1, branch], s_hist[i, branch]
    if not (linked[i, branch] and np.isfinite(s_lo)):
        # found by search at u_hi (not the continuation of the root at u_lo): bracket the
        # crossing on this root by continuing it back in speed
        got = bracket_back(system_at, u_lo, u_hi, complex(s_hi), wake_rows=wake_rows)
        if got is None:
            raise InputError(
                f"speed_range: the branch of mode {branch + 1} is unstable at {u_hi:g} m/s "
                f"but could not be followed back to a stable root above {u_lo:g} m/s (the "
                "wake's roots crowd it); try a finer tracking grid (more points) or fewer "
                "lattice.wake_rows", field="speed_range")
        u_lo, s_lo, u_hi, s_hi = got

    def guess(u: float) -> complex:
        w = (u - u_lo) / (u_hi - u_lo)
        return complex(np.exp((s_lo + w * (s_hi - s_lo)) * model.time_step(u)))

    def growth_at(u: float) -> float:
        return newton_root(system_at(u), guess(u)).s.real

    try:
        u_f = float(brentq(growth_at, u_lo, u_hi, xtol=tolerance, rtol=1e-12))
        root = newton_root(system_at(u_f), guess(u_f))
    except RuntimeError as exc:
        raise InputError(
            f"speed_range: the flutter point of mode {branch + 1}'s branch between {u_lo:g} and "
            f"{u_hi:g} m/s could not be refined ({exc}); try --speed-min/--speed-max closer "
            "around it (a finer tracking grid)", field="speed_range") from None
    return result(u_f, root, branch)


def _branch_notes(s_hist, speeds, losses: list[TrackLoss]) -> list[str]:
    """Where each branch had no structural root of its own (it was among the wake's roots)."""
    out = []
    for j in range(s_hist.shape[1]):
        gone = ~np.isfinite(s_hist[:, j])
        if not gone.any():
            continue
        us = speeds[gone]
        why = [ls.reason for ls in losses if j in ls.branches]
        why = f"; last lost: {why[-1]}" if why else ""
        out.append(
            f"branch of mode {j + 1}: no root of its own at {len(us)} of {len(speeds)} "
            f"speeds ({us.min():g}-{us.max():g} m/s{why}): the search found no root of "
            f"structural share >= {SHARE_FOUND:g} in its frequency window right of the wake's "
            "roots there (its structural content is shared among them: damped like them); "
            "not plotted there"
        )
    return out


def _loss_text(loss: TrackLoss | None) -> str:
    """What stopped the tracking, in words."""
    if loss is None:
        return "two branches met and could not be told apart"
    modes = " and ".join(f"mode {j + 1}" for j in loss.branches)
    return f"{loss.reason} (the branch of {modes}, between {loss.parameter:.4g} and " \
           f"{loss.target:.4g} m/s)"


def _lost_message(loss: TrackLoss | None, speeds, model: AeroelasticModel,
                  wake_rows: int | None) -> str:
    """The one-line error of a tracking that stopped where no dense check can take over."""
    at = f" at {loss.parameter:.4g} m/s" if loss is not None else ""
    why = _loss_text(loss)
    wake = (f", fewer lattice.wake_rows ({wake_rows}: the wake's roots crowd the branches)"
            if wake_rows and wake_rows > 240 else "")
    return (f"speed_range: the flutter tracking lost the branches{at}: {why}; the answer above "
            f"that speed is unknown (the dense check is off beyond {DENSE_CHECK_MAX} vortices, "
            f"here {model.lattice.n_gamma}); try --speed-min/--speed-max closer around the "
            f"flutter speed (a finer tracking grid){wake}")


def _plate_oscillation(system, s_all: NDArray, z_all: NDArray, dt: float) -> int | None:
    """Index of the eigenvalue of largest Re s that is an oscillation of the plate, or None.

    Left out: eigenvalues neutral to round-off (|Re s| dt < ``NEUTRAL``, e.g. the wake's
    conserved circulation z = 1), real ones and the lower half-plane (frequency not above
    zero: Im s dt < ``NEUTRAL``), and wake roots (structural share of the root of det F,
    evaluated on ``system``, below ``SHARE_MIN``).
    """
    ok = (np.isfinite(s_all) & (np.abs(s_all.real) * dt >= NEUTRAL)
          & (s_all.imag * dt >= NEUTRAL))
    for k in np.argsort(np.where(ok, -s_all.real, np.inf)):
        if not ok[k]:
            return None
        share = structural_share(system, complex(z_all[k]))
        if share >= SHARE_MIN:
            return int(k)
    return None


def _dense_continuation(model: AeroelasticModel, aero: str, rom_modes: int, speeds, start: int,
                        system_at, tolerance: float):
    """First crossing of Re s of the plate's least stable oscillation among all eigenvalues of
    the pencil (:func:`_plate_oscillation`), from ``speeds[start-1]``.

    Returns (U_f, root of F(z) at U_f) or None if every speed of the grid is stable.
    """

    def growth(u: float) -> float:
        sys_d = _dense_system(model, u, aero, rom_modes)
        z = sys_d.eigenvalues()
        s_all = sys_d.continuous(z)
        k = _plate_oscillation(system_at(u), s_all, z, sys_d.dt)
        return -1e12 if k is None else float(s_all[k].real)  # finite for Brent

    lo = max(start - 1, 0)
    g_prev = growth(float(speeds[lo]))
    if g_prev > 0:
        return None
    for j in range(lo + 1, len(speeds)):
        g = growth(float(speeds[j]))
        if g > 0:
            u_f = float(brentq(growth, float(speeds[j - 1]), float(speeds[j]), xtol=tolerance,
                               rtol=1e-12))
            sys_f = _dense_system(model, u_f, aero, rom_modes)
            z, vec = sys_f.eigenvalues(vectors=True)
            s_all = sys_f.continuous(z)
            k = _plate_oscillation(system_at(u_f), s_all, z, sys_f.dt)
            if k is None:
                return None
            try:
                root = newton_root(system_at(u_f), complex(z[k]))
                if abs(root.s - s_all[k]) > 1e-6 * abs(s_all[k]):
                    raise RuntimeError("Newton left the dense eigenvalue")
            except RuntimeError:  # the dense eigenpair itself (its structural part)
                theta = vec[sys_f.n_aero:, k]
                root = BranchRoot(z=complex(z[k]), s=complex(s_all[k]),
                                  theta=theta / np.linalg.norm(theta), iterations=0)
            return u_f, root
    return None


def _dense_system(model: AeroelasticModel, speed: float, aero: str, rom_modes: int):
    """The dense system of the final check: ``model.system`` without the full model's Schur
    form (which only the Schur-based resolvent uses; a dense eigen-solve does not need it)."""
    if aero == "rom":
        return model.rom(speed, rom_modes)
    d2, d1 = model.structural_blocks(speed)
    c2, c1 = model.force_blocks(speed)
    e = model.downwash_matrix(speed)
    return DiscreteSystem(speed=float(speed), dt=model.time_step(speed), a2=model.aero.A,
                          a1=model.aero.B, e2=e, e1=np.zeros_like(e), c2=c2, c1=c1, d2=d2,
                          d1=d1)


def refine_flutter(
    system_at, speed_guess: float, s_guess: complex, *, tolerance: float = 1e-3
) -> tuple[float, complex]:
    """Correct a predicted flutter point on another (finer or exact) model by the secant method.

    Re s(U) of the branch through ``s_guess`` is driven to zero; at each trial speed the root
    of det F(z) is converged by Newton from the previous one. Used with a cheap predictor
    (a coarser lattice or the ROM) for models too large for branch tracking.

    Parameters
    ----------
    system_at : callable
        U -> object with ``dt`` and ``structural_matrix_and_derivative`` (a
        :class:`~flagflutter.linear.system.DiscreteSystem` or
        :class:`~flagflutter.linear.transfer.CondensedSystem`).
    speed_guess : float
        Predicted U_f, m/s.
    s_guess : complex
        Predicted continuous-time eigenvalue at U_f, 1/s.
    tolerance : float
        Stop when the secant step is below this, m/s.

    Returns
    -------
    (U_f, s_f) : (float, complex)
    """
    state = {"s": complex(s_guess)}

    def growth(u: float) -> float:
        sysu = system_at(u)
        root = newton_root(sysu, complex(np.exp(state["s"] * sysu.dt)))
        state["s"] = root.s
        return root.s.real

    u0, u1 = float(speed_guess), float(speed_guess) * 1.01
    g0 = growth(u0)
    g1 = growth(u1)
    for _ in range(30):
        if g1 == g0:
            break
        u2 = u1 - g1 * (u1 - u0) / (g1 - g0)
        u0, g0 = u1, g1
        u1, g1 = u2, growth(u2)
        if abs(u1 - u0) < tolerance:
            return u1, state["s"]
    raise RuntimeError(f"flutter refinement did not converge near U = {speed_guess:g} m/s")


def flutter_speed(case: Case | None = None, **kwargs) -> tuple[float | None, float | None]:
    """(U_f in m/s, f_f in Hz) of :func:`run_flutter`, for studies."""
    r = run_flutter(case, **kwargs)
    return r.flutter_speed_m_s, r.flutter_frequency_hz
