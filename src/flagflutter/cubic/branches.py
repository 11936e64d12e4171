"""Limit-cycle branches by harmonic balance and pseudo-arclength continuation in flow speed.

Beyond the paper: the branch of limit cycles born at the flutter (Hopf) point is followed in U,
stable and unstable alike, through folds, so the criticality (supercritical or subcritical)
and any hysteresis band are computed rather than inferred from time marching.

* Equations: :class:`~flagflutter.cubic.harmonic_balance.HarmonicBalance` (exact discrete
  aerodynamics of the full model or the ROM at z_j = exp(i j omega dt), H harmonics), plus the
  phase condition s_1(q_k) = 0 (no sine part in the first harmonic of the mode k that dominates
  the flutter eigenvector) and the pseudo-arclength condition t . (y - y_pred) = 0 on the
  unknowns y = (coefficients, omega / omega_h, U / U_h).
* Start: the Hopf point from the linear flutter analysis, the flutter eigenvector as the first
  direction (two small-amplitude points at fixed amplitude, then arclength).
* Hopf normal form: with right and left null vectors v, w of F(z_h; U_h) and the first harmonic
  A^3 n1 of the cubic terms for X_1 = A v (A the trailing-edge amplitude, w/L), the branch
  leaves the Hopf point as U = U_h + mu2 A^2, omega = omega_h + nu2 A^2 with
  mu2 w^H F_U v + nu2 w^H F_omega v = -w^H n1 (cubic terms only: no quadratic corrections).
  With the growth rate slope d Re(s)/dU the first Lyapunov coefficient of the amplitude equation
  dA/dt = Re(ds/dU)(U - U_h) A + l1 A^3 is l1 = -mu2 Re(ds/dU): negative is supercritical.
* Stability: Floquet multipliers by Hill's method
  (:func:`~flagflutter.cubic.harmonic_balance.hill_multipliers`) on the state-space system
  (for the full model the Hill problem carries its whole aerodynamic state); folds are where
  the speed along the branch turns.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.cubic.harmonic_balance import (
    HarmonicBalance,
    hill_multipliers,
    hill_vector_of_orbit,
    tip_rms,
)
from flagflutter.errors import InputError
from flagflutter.linear.factored import factored_system
from flagflutter.linear.system import AeroelasticModel, DiscreteSystem, build_model
from flagflutter.structure.cubic_terms import Nonlinearity

__all__ = [
    "BranchPoint",
    "BranchResult",
    "HopfNormalForm",
    "hopf_normal_form",
    "limit_cycle_at_speed",
    "run_branches",
    "solve_periodic",
]

Array = NDArray[np.float64]


class _Structural:
    """F(z) of a DiscreteSystem with no aerodynamic states (structure alone)."""

    def __init__(self, system: DiscreteSystem) -> None:
        self.system = system
        self.dt = system.dt

    def structural_matrix(self, z: complex) -> NDArray[np.complex128]:
        s = self.system
        if s.n_aero == 0:
            return z * s.d2 + s.d1
        return s.structural_matrix(z)


@dataclass(frozen=True)
class BranchPoint:
    """One limit cycle of a branch.

    Attributes
    ----------
    speed_m_s, frequency_hz : float
    rms_tip_w_over_l, peak_tip_w_over_l : float
        R.m.s. and largest |w(L)/L| over the period.
    max_slope : float
        Largest |dw/dx| along the plate over the period (rad): where the cubic expansion in
        the slope stops being credible.
    stable : bool or None
        All non-trivial Floquet multipliers inside the unit circle (None: not computed).
    max_multiplier : float or None
        Largest modulus of the non-trivial Floquet multipliers.
    phase_multiplier_error : float or None
        |rho_phase - 1|: a check of the Hill computation (exactly 0 untruncated).
    coefficients : ndarray, shape (2n, 2H+1)
        Real Fourier coefficients of (qdot, q) (see :mod:`.harmonic_balance`).
    """

    speed_m_s: float
    frequency_hz: float
    rms_tip_w_over_l: float
    peak_tip_w_over_l: float
    max_slope: float
    stable: bool | None
    max_multiplier: float | None
    phase_multiplier_error: float | None
    coefficients: Array = field(repr=False)

    def to_dict(self) -> dict:
        return {
            "speed_m_s": self.speed_m_s,
            "rms_tip_w_over_l": self.rms_tip_w_over_l,
            "peak_tip_w_over_l": self.peak_tip_w_over_l,
            "frequency_hz": self.frequency_hz,
            "max_slope": self.max_slope,
            "stable": self.stable,
            "max_multiplier": self.max_multiplier,
        }


@dataclass(frozen=True)
class HopfNormalForm:
    """Leading-order behaviour of the branch at the Hopf point.

    Attributes
    ----------
    speed_m_s, frequency_hz : float
        Hopf (flutter) point.
    growth_rate_slope : float
        d Re(s) / dU of the critical eigenvalue, 1/(s m/s) = 1/m.
    speed_coefficient : float
        mu2 in U = U_h + mu2 A^2 (A = trailing-edge amplitude w/L), m/s.
    frequency_coefficient : float
        nu2 in f = f_h + nu2 A^2, Hz.
    lyapunov_coefficient : float
        l1 = -mu2 Re(ds/dU), 1/s (A in w/L): < 0 supercritical, > 0 subcritical.
    """

    speed_m_s: float
    frequency_hz: float
    growth_rate_slope: float
    speed_coefficient: float
    frequency_coefficient: float
    lyapunov_coefficient: float

    @property
    def criticality(self) -> str:
        return "supercritical" if self.lyapunov_coefficient < 0 else "subcritical"

    def to_dict(self) -> dict:
        return {
            "speed_m_s": self.speed_m_s,
            "frequency_hz": self.frequency_hz,
            "growth_rate_slope_per_m": self.growth_rate_slope,
            "speed_coefficient_m_s": self.speed_coefficient,
            "frequency_coefficient_hz": self.frequency_coefficient,
            "lyapunov_coefficient_per_s": self.lyapunov_coefficient,
            "criticality": self.criticality,
        }


@dataclass(frozen=True)
class BranchResult:
    """A limit-cycle branch from the Hopf point.

    Attributes
    ----------
    hopf : HopfNormalForm
    fold_speeds_m_s : list of float
        Speeds where the branch turns (saddle-node of limit cycles).
    points : list of BranchPoint
        In continuation order from the Hopf point.
    harmonics : int
    aero : str
    rom_modes : int or None
    nonlinearity : str
    stop_reason : str
    notes : list of str
    """

    hopf: HopfNormalForm
    fold_speeds_m_s: list[float]
    points: list[BranchPoint]
    harmonics: int
    aero: str
    rom_modes: int | None
    nonlinearity: str
    stop_reason: str
    notes: list[str] = field(default_factory=list)

    @property
    def criticality(self) -> str:
        return self.hopf.criticality

    def arrays(self) -> dict[str, Array]:
        """Branch columns as arrays (speed, rms, peak, frequency, stable as 1/0/NaN)."""
        pts = self.points
        return {
            "speed_m_s": np.array([p.speed_m_s for p in pts]),
            "rms_tip_w_over_l": np.array([p.rms_tip_w_over_l for p in pts]),
            "peak_tip_w_over_l": np.array([p.peak_tip_w_over_l for p in pts]),
            "frequency_hz": np.array([p.frequency_hz for p in pts]),
            "max_slope": np.array([p.max_slope for p in pts]),
            "stable": np.array(
                [np.nan if p.stable is None else float(p.stable) for p in pts]
            ),
            "max_multiplier": np.array(
                [np.nan if p.max_multiplier is None else p.max_multiplier for p in pts]
            ),
        }

    def to_dict(self) -> dict:
        return {
            "hopf_speed_m_s": self.hopf.speed_m_s,
            "hopf_frequency_hz": self.hopf.frequency_hz,
            "criticality": self.criticality,
            "lyapunov_coefficient_per_s": self.hopf.lyapunov_coefficient,
            "speed_coefficient_m_s": self.hopf.speed_coefficient,
            "fold_speeds_m_s": list(self.fold_speeds_m_s),
            "harmonics": self.harmonics,
            "aero": self.aero,
            "rom_modes": self.rom_modes,
            "nonlinearity": self.nonlinearity,
            "stop_reason": self.stop_reason,
            "branch": [p.to_dict() for p in self.points],
            "notes": list(self.notes),
        }

    def to_dataset(self):
        """xarray Dataset along the branch (dimension ``point``; folds along ``fold``)."""
        import xarray as xr

        cols = self.arrays()
        meta = {
            "rms_tip_w_over_l": ("1", "r.m.s. trailing-edge w/L over the period"),
            "peak_tip_w_over_l": ("1", "largest |w/L| at the trailing edge"),
            "frequency_hz": ("Hz", "limit-cycle frequency"),
            "max_slope": ("rad", "largest plate slope |dw/dx| over the period"),
            "stable": ("1", "1 stable, 0 unstable, NaN not computed"),
            "max_multiplier": ("1", "largest non-trivial Floquet multiplier modulus"),
        }
        data = {k: (("point",), cols[k], {"units": u, "long_name": ln})
                for k, (u, ln) in meta.items()}
        data["fold_speed_m_s"] = (("fold",), np.array(self.fold_speeds_m_s, dtype=float),
                                  {"units": "m/s", "long_name": "speed of a fold (turning "
                                   "point) of the branch"})
        ds = xr.Dataset(
            data,
            coords={
                "point": ("point", np.arange(len(self.points), dtype=np.int32),
                          {"units": "1", "long_name": "branch point, continuation order"}),
                "speed_m_s": (("point",), cols["speed_m_s"],
                              {"units": "m/s", "long_name": "flow speed"}),
            },
        )
        ds.attrs.update(
            hopf_speed_m_s=self.hopf.speed_m_s,
            hopf_frequency_hz=self.hopf.frequency_hz,
            criticality=self.criticality,
            lyapunov_coefficient_per_s=self.hopf.lyapunov_coefficient,
            speed_coefficient_m_s=self.hopf.speed_coefficient,
            harmonics=self.harmonics,
            aero=self.aero,
            nonlinearity=self.nonlinearity,
            stop_reason=self.stop_reason,
        )
        return ds


# ---------------------------------------------------------------------------------------------
# solvers


@dataclass
class _Problem:
    """Augmented HB problem at variable (omega, U) for one model and variant."""

    hb: HarmonicBalance
    system_at: Callable[[float], object]
    phase_index: tuple[int, int]  # (row of theta, coefficient) fixed to zero
    speed_ref: float
    omega_ref: float
    fd_step: float = 1e-6
    _cache: dict = field(default_factory=dict)

    def system(self, speed: float):
        key = float(speed)
        if key not in self._cache:
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[key] = self.system_at(key)
        return self._cache[key]

    def split(self, y: Array) -> tuple[Array, float, float]:
        hb = self.hb
        c = y[: hb.size].reshape(2 * hb.n, hb.basis.size)
        return c, y[hb.size] * self.omega_ref, y[hb.size + 1] * self.speed_ref

    def residual(self, y: Array, jacobian: bool = True) -> tuple[Array, Array | None]:
        """HB residual (size S) and d/dy (S x (S + 2)), omega/U columns by central differences."""
        c, omega, speed = self.split(y)
        r, jc = self.hb.residual(c, omega, self.system(speed), jacobian=jacobian)
        r = r.ravel()
        if not jacobian:
            return r, None
        cols = []
        for k in (0, 1):
            d = self.fd_step * max(1.0, abs(y[self.hb.size + k]))
            yp, ym = y.copy(), y.copy()
            yp[self.hb.size + k] += d
            ym[self.hb.size + k] -= d
            cp, op, sp = self.split(yp)
            cm, om, sm = self.split(ym)
            rp = self.hb.residual(cp, op, self.system(sp), jacobian=False)[0].ravel()
            rm = self.hb.residual(cm, om, self.system(sm), jacobian=False)[0].ravel()
            cols.append((rp - rm) / (2 * d))
        return r, np.column_stack([jc] + cols)

    def phase_row(self) -> Array:
        row = np.zeros(self.hb.size + 2)
        i, a = self.phase_index
        row[i * self.hb.basis.size + a] = 1.0
        return row


def _newton(
    prob: _Problem, y0: Array, extra_row: Array, extra_value: float, tol: float, max_iter: int
) -> tuple[Array, int, bool]:
    """Newton on [R; phase; extra . y - value] = 0."""
    y = y0.copy()
    prow = prob.phase_row()
    for it in range(1, max_iter + 1):
        r, j = prob.residual(y)
        full_r = np.concatenate([r, [prow @ y, extra_row @ y - extra_value]])
        full_j = np.vstack([j, prow, extra_row])
        try:
            d = np.linalg.solve(full_j, -full_r)
        except np.linalg.LinAlgError:
            return y, it, False
        y = y + d
        if not np.all(np.isfinite(y)):
            return y, it, False
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(y))):
            return y, it, True
    return y, max_iter, False


def _tangent(prob: _Problem, y: Array, previous: Array) -> Array:
    """Unit tangent of the branch at y, oriented along ``previous``."""
    _, j = prob.residual(y)
    a = np.vstack([j, prob.phase_row(), previous])
    rhs = np.zeros(a.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(a, rhs)
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t


def solve_periodic(
    hb: HarmonicBalance,
    system,
    coeffs0: Array,
    omega0: float,
    *,
    amplitude_index: tuple[int, int],
    tol: float = 1e-11,
    max_iter: int = 30,
) -> tuple[Array, float]:
    """Periodic solution at fixed speed and fixed amplitude coefficient (free frequency).

    For conservative or forced-free structural checks (backbones): the coefficient
    ``coeffs[amplitude_index]`` is held at its initial value, the sine coefficient of the
    same signal's first harmonic is zero (phase), and omega is solved for.

    Returns
    -------
    coeffs : ndarray, shape (2n, 2H+1)
    omega : float
        rad/s.
    """
    op = _Structural(system) if isinstance(system, DiscreteSystem) else system
    i, a = amplitude_index
    size = hb.basis.size
    value = coeffs0[i, a]
    x = np.concatenate([coeffs0.ravel(), [omega0]])
    for _ in range(max_iter):
        c, om = x[:-1].reshape(coeffs0.shape), x[-1]
        r, jc = hb.residual(c, om, op)
        d_om = 1e-7 * max(1.0, abs(om))
        rp = hb.residual(c, om + d_om, op, jacobian=False)[0]
        rm = hb.residual(c, om - d_om, op, jacobian=False)[0]
        jw = ((rp - rm) / (2 * d_om)).ravel()
        amp_row = np.zeros(x.size)
        amp_row[i * size + a] = 1.0
        ph_row = np.zeros(x.size)
        ph_row[i * size + a + 1] = 1.0
        full_j = np.vstack([np.column_stack([jc, jw]), amp_row, ph_row])
        full_r = np.concatenate([r.ravel(), [x[i * size + a] - value, x[i * size + a + 1]]])
        # (2n(2H+1) + 2) equations for 2n(2H+1) + 1 unknowns: the energy of a conservative
        # system makes one equation redundant; least squares on the consistent system
        d = np.linalg.lstsq(full_j, -full_r, rcond=None)[0]
        x = x + d
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(x))):
            return x[:-1].reshape(coeffs0.shape), float(x[-1])
    raise RuntimeError("harmonic balance did not converge")


# ---------------------------------------------------------------------------------------------
# Hopf normal form


def hopf_normal_form(
    hb: HarmonicBalance,
    system_at: Callable[[float], object],
    speed: float,
    omega: float,
    vector: NDArray[np.complex128],
    tip: Array,
    *,
    tol: float = 1e-12,
) -> tuple[HopfNormalForm, float, float, NDArray[np.complex128]]:
    """Refine the Hopf point and compute the branch's leading-order coefficients.

    Parameters
    ----------
    hb : HarmonicBalance
        Any H (only the first harmonic is used).
    system_at : callable
        U -> linear system with ``dt`` and ``structural_matrix(z)``.
    speed, omega : float
        Estimate of the Hopf point, m/s and rad/s.
    vector : ndarray, complex, shape (2n,)
        Estimate of the flutter eigenvector (qdot, q).
    tip : ndarray, shape (n,)
        phi_i(1).

    Returns
    -------
    normal_form : HopfNormalForm
    speed, omega : float
        Refined Hopf point.
    v : ndarray, complex, shape (2n,)
        Right null vector with tip . v_q = 1.
    """
    n = hb.n
    tau = hb.time_scale

    def fmat(u: float, om: float) -> NDArray[np.complex128]:
        s = system_at(u)
        return s.structural_matrix(complex(np.exp(1j * om * s.dt))) / (s.dt / tau)

    # Newton on F v = 0, tip . v_q = 1, unknowns (v, U, omega)
    v = np.asarray(vector, dtype=complex) / (tip @ vector[n:])
    u, om = float(speed), float(omega)
    for _ in range(40):
        f = fmat(u, om)
        du, dw = 1e-6 * u, 1e-6 * om
        fu = (fmat(u + du, om) - fmat(u - du, om)) / (2 * du)
        fw = (fmat(u, om + dw) - fmat(u, om - dw)) / (2 * dw)
        res = np.concatenate([f @ v, [tip @ v[n:] - 1.0]])
        jac = np.zeros((2 * n + 1, 2 * n + 2), dtype=complex)
        jac[: 2 * n, : 2 * n] = f
        jac[: 2 * n, 2 * n] = fu @ v
        jac[: 2 * n, 2 * n + 1] = fw @ v
        jac[2 * n, n: 2 * n] = tip
        # real unknowns (Re v, Im v, U, omega); real equations (Re, Im)
        jr = np.block([
            [jac[:, : 2 * n].real, -jac[:, : 2 * n].imag, jac[:, 2 * n:].real],
            [jac[:, : 2 * n].imag, jac[:, : 2 * n].real, jac[:, 2 * n:].imag],
        ])
        rr = np.concatenate([res.real, res.imag])
        d = np.linalg.lstsq(jr, -rr, rcond=None)[0]
        v = v + d[: 2 * n] + 1j * d[2 * n: 4 * n]
        u += d[4 * n]
        om += d[4 * n + 1]
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(v))) and abs(d[4 * n]) < 1e-9 * u:
            break
    f = fmat(u, om)
    du, dw = 1e-6 * u, 1e-6 * om
    fu = (fmat(u + du, om) - fmat(u - du, om)) / (2 * du)
    fw = (fmat(u, om + dw) - fmat(u, om - dw)) / (2 * dw)
    # left null vector: smallest singular vector of F^H
    _, _, vh = np.linalg.svd(f.conj().T)
    w = vh[-1].conj()
    # first harmonic of the cubic terms for X_1 = v (A = 1), from the AFT with amplitude eps
    eps = 1e-4
    size = hb.basis.size
    coeffs = np.zeros((2 * n, size))
    coeffs[:, 1], coeffs[:, 2] = (eps * v).real, -(eps * v).imag
    s = system_at(u)
    gc, _ = hb.nonlinear(coeffs, om, s.dt)
    n1 = (gc[:, 1] - 1j * gc[:, 2]) / eps**3 / (s.dt / tau)
    n1 = np.concatenate([n1, np.zeros(n)])
    a_u, a_w, b = w.conj() @ fu @ v, w.conj() @ fw @ v, -(w.conj() @ n1)
    m = np.array([[a_u.real, a_w.real], [a_u.imag, a_w.imag]])
    mu2, nu2 = np.linalg.solve(m, [b.real, b.imag])
    # growth-rate slope: F(e^{s dt}; U) v = 0 -> ds/dU = -(w^H F_U v) / (w^H F_s v), F_s = -i F_w
    ds_du = -a_u / (-1j * a_w)
    l1 = -mu2 * ds_du.real
    nf = HopfNormalForm(
        speed_m_s=u,
        frequency_hz=om / (2 * math.pi),
        growth_rate_slope=float(ds_du.real),
        speed_coefficient=float(mu2),
        frequency_coefficient=float(nu2 / (2 * math.pi)),
        lyapunov_coefficient=float(l1),
    )
    return nf, u, om, v


# ---------------------------------------------------------------------------------------------
# driver


class _Tracker:
    """Floquet multipliers of the full model followed along the branch (structural Hill).

    The Hill problem with the aerodynamics eliminated, T(mu) p = 0
    (:func:`~flagflutter.cubic.harmonic_balance.structural_hill`), is solved by Newton's
    method for the phase multiplier (the check, exactly 1), the amplitude multiplier (seeded at
    the first point by the normal form, sigma = 2 l1 A^2) and one multiplier of each
    non-critical structural branch (seeded by its linear eigenvalue at the Hopf point); each
    later point starts from the previous one. The aerodynamic (wake) multipliers are not
    followed: they are those of the linear wake, far inside the unit circle.
    """

    def __init__(self, hb, nf, flutter, system_at, tip) -> None:
        self.hb, self.nf, self.flutter, self.system_at, self.tip = hb, nf, flutter, system_at, tip
        self.roots: list[tuple[complex, NDArray]] | None = None

    def _seeds(self, c: Array, om: float, system) -> list[tuple[complex, NDArray]]:
        hb, n = self.hb, self.hb.n
        dt = system.dt
        nh = 2 * hb.harmonics + 1
        amp = float(np.hypot(*(self.tip @ c[n:, 1:3])))
        seeds = [
            (1.0 + 0j, hill_vector_of_orbit(hb, c, derivative=True)),
            (complex(np.exp(2 * self.nf.lyapunov_coefficient * amp**2 * dt)),
             hill_vector_of_orbit(hb, c, derivative=False)),
        ]
        fl = self.flutter
        u_h = self.nf.speed_m_s
        for b in range(n):
            if b == fl.critical_branch:
                continue
            s_lin = complex(np.interp(u_h, fl.speeds, fl.eigenvalues[:, b].real)
                            + 1j * np.interp(u_h, fl.speeds, fl.eigenvalues[:, b].imag))
            z = np.exp(s_lin * dt)
            f = system.structural_matrix(complex(z))
            vec = np.linalg.svd(f)[2][-1].conj()
            p = np.zeros((nh, 2 * n), dtype=complex)
            p[hb.harmonics] = vec
            seeds.append((complex(z), p.reshape(-1)))
        return seeds

    def update(self, c: Array, om: float, system) -> tuple[float, float]:
        from flagflutter.cubic.harmonic_balance import amplitude_multiplier, refine_multiplier

        seeds = self.roots if self.roots is not None else self._seeds(c, om, system)
        steps_per_period = 2 * math.pi / om / system.dt
        new, rho = [], []
        for k, (mu0, p0) in enumerate(seeds):
            if k == 1:  # the amplitude mode: real, next to the phase root
                lam0 = float(np.log(abs(mu0)) * steps_per_period)
                lam, ok = amplitude_multiplier(self.hb, c, om, system, lam0)
                if not ok:
                    lam = lam0
                mu = complex(math.exp(lam / steps_per_period))
                new.append((mu, p0))
                rho.append(math.exp(lam))
                continue
            mu, p, ok = refine_multiplier(self.hb, c, om, system, mu0, p0)
            if not ok:
                mu, p = mu0, p0
            new.append((mu, p))
            rho.append(np.exp(np.log(complex(mu)) * steps_per_period))
        self.roots = new
        err = float(abs(rho[0] - 1.0))
        return float(max(abs(r) for r in rho[1:])), err


def _shape_stats(model: AeroelasticModel, coeffs: Array, basis) -> tuple[float, float]:
    """Peak |w(L)/L| and peak |w'| over the period (samples of the HB signal)."""
    from flagflutter.structure.modes import mode_shapes

    n = model.n_modes
    qc = coeffs[n:]
    fine = np.linspace(0, 2 * np.pi, 8 * basis.samples, endpoint=False)
    cols = [np.ones_like(fine)]
    for j in range(1, basis.harmonics + 1):
        cols += [np.cos(j * fine), np.sin(j * fine)]
    q_t = qc @ np.array(cols)  # (n, T)
    peak = float(np.max(np.abs(model.tensors.tip @ q_t)))
    xi = np.linspace(0.0, 1.0, 41)
    slope = mode_shapes(n, xi, 1)  # (n, 41), d phi / d xi
    max_slope = float(np.max(np.abs(slope.T @ q_t)))
    return peak, max_slope


def run_branches(
    case: Case | None = None,
    *,
    aero: str = "full",
    rom_modes: int = 11,
    harmonics: int = 5,
    nonlinearity: str | Nonlinearity = "full",
    speed_min: float | None = None,
    speed_max: float | None = None,
    amplitude_max: float = 0.3,
    max_points: int = 120,
    step: float = 0.01,
    step_max: float = 0.04,
    tol: float = 1e-10,
    stability: bool = True,
    hill: str = "auto",
    model: AeroelasticModel | None = None,
    flutter=None,
    progress: Callable[[int, int], None] | None = None,
) -> BranchResult:
    """Follow the limit-cycle branch from the flutter (Hopf) point.

    Parameters
    ----------
    case : Case, optional
        Default: the built-in paper case.
    aero : {"full", "rom"}
        Exact full lattice model (Eq. 24) or the ROM (Eq. 25) in the HB equations.
    rom_modes : int
        Ra of the ROM.
    harmonics : int
        H >= 1.
    nonlinearity : {"full", "stiffness", "inertia"}
    speed_min, speed_max : float, optional
        Stop outside [speed_min, speed_max], m/s (default 0.5 U_h and 1.5 U_h).
    amplitude_max : float
        Stop when the r.m.s. trailing-edge deflection w/L exceeds this (> 0, <= 1).
    max_points : int
        Branch points at most.
    step, step_max : float
        Initial and largest arclength step in the scaled unknowns (coefficients of q in units
        of L, U / U_h, omega / omega_h).
    tol : float
        Newton tolerance on the update (max-norm, relative).
    stability : bool
        Compute Floquet multipliers (Hill's method) at every point.
    hill : {"auto", "dense", "tracked"}
        "dense": every multiplier from the state-space Hill problem (its size is
        (2H+1)(na+2n): the default for the ROM); "tracked": the phase, amplitude and structural
        multipliers followed by Newton on the Hill problem with the aerodynamics eliminated
        (exact for any aerodynamic size: the default for the full model).
    model, flutter : optional
        Prebuilt operators and a flutter result of the same case and aero.
    progress : callable, optional
        ``progress(done, max_points)``.

    Returns
    -------
    BranchResult
    """
    from flagflutter.linear.flutter import run_flutter

    case = case if case is not None else Case()
    aero = str(aero)
    if aero not in ("full", "rom"):
        raise InputError(f"aero: must be one of 'full', 'rom' (got {aero!r})")
    variant = Nonlinearity(str(nonlinearity))
    if variant is Nonlinearity.NONE:
        raise InputError("nonlinearity: must be one of 'full', 'stiffness', 'inertia' "
                         "(a linear system has no limit-cycle branch)")
    if not (isinstance(harmonics, int) and 1 <= harmonics <= 40):
        raise InputError(f"harmonics: must be an integer in [1, 40] (got {harmonics!r})")
    if not (0 < amplitude_max <= 1):
        raise InputError(f"amplitude_max: must be in (0, 1] (got {amplitude_max!r})")
    if not (isinstance(max_points, int) and max_points >= 3):
        raise InputError(f"max_points: must be an integer >= 3 (got {max_points!r})")
    if hill not in ("auto", "dense", "tracked"):
        raise InputError(f"hill: must be one of 'auto', 'dense', 'tracked' (got {hill!r})")
    if not (0 < step <= step_max):
        raise InputError(f"step: must be in (0, step_max] (got {step!r}, {step_max!r})")
    model = model if model is not None else build_model(case)
    if flutter is None:
        flutter = run_flutter(case, aero=aero, rom_modes=rom_modes, model=model)
    if flutter.flutter_speed_m_s is None:
        raise InputError("speed_range: no flutter in the analysed speed range, so no branch")

    def system_at(u: float):
        # the full model through its factored body kernel: F(z) in microseconds, exact
        return factored_system(model, u) if aero == "full" else model.rom(u, rom_modes)

    hb = HarmonicBalance(model.tensors, variant, harmonics, model.time_scale)
    n = model.n_modes
    tip = model.tensors.tip
    u0 = flutter.flutter_speed_m_s
    om0 = 2 * math.pi * flutter.flutter_frequency_hz
    nf, u_h, om_h, v = hopf_normal_form(hb, system_at, u0, om0, flutter.mode_vector, tip)
    speed_min = 0.5 * u_h if speed_min is None else float(speed_min)
    speed_max = 1.5 * u_h if speed_max is None else float(speed_max)
    if not (0 < speed_min < u_h < speed_max):
        raise InputError(f"speed_min, speed_max: must bracket the Hopf speed {u_h:.3f} m/s "
                         f"(got {speed_min!r}, {speed_max!r})")
    k = int(np.argmax(np.abs(v[n:])))
    v = v * (abs(v[n + k]) / v[n + k])  # q_k real positive
    v = v / (tip @ v[n:])  # tip amplitude 1 (keeps q_k real: tip . v_q is real here)
    prob = _Problem(hb, system_at, (n + k, 2), u_h, om_h)
    size = hb.basis.size
    notes: list[str] = []

    def initial(amplitude: float) -> Array:
        c = np.zeros((2 * n, size))
        c[:, 1], c[:, 2] = (amplitude * v).real, -(amplitude * v).imag
        u_g = u_h + nf.speed_coefficient * amplitude**2
        om_g = om_h + 2 * math.pi * nf.frequency_coefficient * amplitude**2
        return np.concatenate([c.ravel(), [om_g / om_h, u_g / u_h]])

    amp_row = np.zeros(hb.size + 2)
    amp_row[(n + k) * size + 1] = 1.0
    pts_y: list[Array] = []
    a_start = 2e-3
    for amp in (a_start, 2 * a_start):
        y0 = initial(amp)
        y, _, ok = _newton(prob, y0, amp_row, y0[(n + k) * size + 1], tol, 30)
        if not ok:
            raise RuntimeError("harmonic balance did not converge near the Hopf point")
        pts_y.append(y)

    def weights() -> Array:
        wgt = np.ones(hb.size + 2)
        c = wgt[: hb.size].reshape(2 * n, size)
        c[:n] = 1.0 / max(1.0, om_h * hb.time_scale)  # velocities ~ omega tau q
        return wgt

    wv = weights()

    method = ("tracked" if aero == "full" else "dense") if hill == "auto" else hill
    tracker = _Tracker(hb, nf, flutter, system_at, tip) if method == "tracked" else None

    def make_point(y: Array) -> BranchPoint:
        c, om, u = prob.split(y)
        peak, slope = _shape_stats(model, c, hb.basis)
        stable = max_mult = err = None
        if stability:
            ssys = system_at(u)
            if tracker is None:  # state-space system: every multiplier, dense Hill
                ssys = model.full(u) if aero == "full" else ssys
                rho, _, triv = hill_multipliers(hb, c, om, ssys)
                others = np.delete(np.abs(rho), triv)
                max_mult = float(others.max()) if others.size else 0.0
                err = float(abs(rho[triv] - 1.0))
            else:
                max_mult, err = tracker.update(c, om, ssys)
            stable = bool(max_mult < 1.0)
        return BranchPoint(
            speed_m_s=float(u), frequency_hz=float(om / (2 * math.pi)),
            rms_tip_w_over_l=tip_rms(c[n:], tip), peak_tip_w_over_l=peak, max_slope=slope,
            stable=stable, max_multiplier=max_mult, phase_multiplier_error=err,
            coefficients=c.copy(),
        )

    points = [make_point(y) for y in pts_y]
    t_prev = (pts_y[1] - pts_y[0]) * wv
    t_prev /= np.linalg.norm(t_prev)
    ds = step
    y = pts_y[1]
    stop = "max_points"
    folds: list[float] = []
    while len(points) < max_points:
        t = _tangent(prob, y, t_prev / wv) * 1.0
        tw = t * wv
        tw /= np.linalg.norm(tw)
        if tw @ t_prev < 0:
            tw = -tw
        t_scaled = tw / wv  # step in unknowns for unit scaled arclength
        accepted = False
        while ds >= 1e-5:
            y_pred = y + ds * t_scaled
            row = tw * wv
            y_new, it, ok = _newton(prob, y_pred, row, row @ y_pred, tol, 12)
            if ok and y_new[hb.size + 1] > 0:
                accepted = True
                break
            ds *= 0.5
        if not accepted:
            stop = "step_too_small"
            notes.append(f"continuation stopped: no convergence with step {ds:.1e}")
            break
        dy = (y_new - y) * wv
        t_new = dy / np.linalg.norm(dy)
        y, t_prev = y_new, t_new
        pt = make_point(y)
        points.append(pt)
        if len(points) >= 3:
            fold = _fold_between(points[-3:])
            if fold is not None:
                folds.append(fold)
        if progress is not None:
            progress(len(points), max_points)
        if it <= 4:
            ds = min(step_max, 1.5 * ds)
        elif it > 8:
            ds *= 0.5
        if pt.speed_m_s > speed_max or pt.speed_m_s < speed_min:
            stop = "speed_range"
            break
        if pt.rms_tip_w_over_l > amplitude_max:
            stop = "amplitude_max"
            break
    stab = [p.stable for p in points if p.stable is not None]
    if stability and len(stab) > 2:
        flips = sum(1 for a, b in zip(stab, stab[1:], strict=False) if a != b)
        if flips > len(folds):
            notes.append(f"{flips} stability changes but {len(folds)} folds: a secondary "
                         "(torus or period-doubling) bifurcation on the branch")
    return BranchResult(
        hopf=nf, fold_speeds_m_s=folds, points=points, harmonics=harmonics, aero=aero,
        rom_modes=rom_modes if aero == "rom" else None, nonlinearity=str(variant),
        stop_reason=stop, notes=notes,
    )


def limit_cycle_at_speed(
    result: BranchResult,
    speed: float,
    *,
    model: AeroelasticModel,
    harmonics: int | None = None,
    tol: float = 1e-11,
) -> BranchPoint:
    """The limit cycle of a computed branch at a given speed (Newton with U fixed).

    Starts from the branch point nearest in speed; ``harmonics`` (default the branch's) may
    differ from the branch's, for convergence studies in H. Stability is not computed.
    """
    aero = result.aero
    big_h = result.harmonics if harmonics is None else int(harmonics)
    hb = HarmonicBalance(model.tensors, Nonlinearity(result.nonlinearity), big_h,
                         model.time_scale)

    def system_at(u: float):
        return factored_system(model, u) if aero == "full" else model.rom(u, result.rom_modes)

    n = model.n_modes
    best = min(result.points, key=lambda p: abs(p.speed_m_s - speed))
    c0 = best.coefficients
    size = hb.basis.size
    c = np.zeros((2 * n, size))
    m = min(size, c0.shape[1])
    c[:, :m] = c0[:, :m]
    k = int(np.argmax(np.abs(c[n:, 1]))) + n
    if abs(c[k, 2]) > 1e-12 * max(1.0, abs(c[k, 1])):
        k = next(i for i in range(n, 2 * n) if abs(c0[i, 2]) <= 1e-12 * max(1.0, abs(c0[i, 1])))
    prob = _Problem(hb, system_at, (k, 2), result.hopf.speed_m_s,
                    2 * math.pi * result.hopf.frequency_hz)
    y0 = np.concatenate([c.ravel(), [best.frequency_hz / result.hopf.frequency_hz,
                                     speed / result.hopf.speed_m_s]])
    row = np.zeros(hb.size + 2)
    row[-1] = 1.0
    y, _, ok = _newton(prob, y0, row, speed / result.hopf.speed_m_s, tol, 30)
    if not ok:
        raise RuntimeError(f"harmonic balance did not converge at {speed} m/s")
    cc, om, u = prob.split(y)
    peak, slope = _shape_stats(model, cc, hb.basis)
    return BranchPoint(
        speed_m_s=float(u), frequency_hz=float(om / (2 * math.pi)),
        rms_tip_w_over_l=tip_rms(cc[n:], model.tensors.tip), peak_tip_w_over_l=peak,
        max_slope=slope, stable=None, max_multiplier=None, phase_multiplier_error=None,
        coefficients=cc.copy(),
    )


def _fold_between(last: list[BranchPoint]) -> float | None:
    """Fold speed if the speed turns at the middle of three branch points, else None.

    The vertex of the parabola through (amplitude, speed) of the three points (the amplitude
    is monotonic through a fold in speed).
    """
    u = [p.speed_m_s for p in last]
    a = [p.rms_tip_w_over_l for p in last]
    if (u[1] - u[0]) * (u[2] - u[1]) >= 0:
        return None
    coef = np.polyfit(a, u, 2)
    if coef[0] == 0 or len(set(a)) < 3:
        return float(u[1])
    a_v = -coef[1] / (2 * coef[0])
    if not min(a) <= a_v <= max(a):
        return float(u[1])
    return float(np.polyval(coef, a_v))
