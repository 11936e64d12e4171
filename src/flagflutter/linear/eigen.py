"""Aeroelastic eigenvalues of the structural branches, tracked in flow speed.

The coupled discrete-time system (z L2 + L1) x = 0 has one eigenvalue per aerodynamic state plus
2 n structural ones. Eliminating the aerodynamic states gives the exact nonlinear eigenproblem
of structural size (see :meth:`~flagflutter.linear.system.DiscreteSystem.structural_matrix`)

    F(z) theta = 0,   F(z) = z D2 + D1 + (z C2 + C1) (z A2 + A1)^{-1} (z E2 + E1),

whose roots are exactly the coupled eigenvalues that are not aerodynamic poles. Each
structural branch is followed from its in-vacuo value by Newton's method on det F(z), with the
step -1 / trace(F^{-1} dF/dz) (no determinant is formed), and continued in speed with linear
extrapolation. Dense eigen-solves of the whole pencil are kept for verification
(:func:`dense_growth_rate`).

Long wakes. A wake of W rows adds W roots of det F(z) (coupled wake modes, each next to a pole
of F, a zero of det K(z)) that crowd a circle |z| ~ |c|^(1/W) -> 1, spaced 2 pi / W in arg z:
in s, a line Re s ~ ln|c| U / (W dx) with spacing 2 pi / (W dt) = 2 pi U / (W dx), which at
low speed or with thousands of rows is finer than the structural branches' damping and their
move between reporting speeds. Newton's method from an in-vacuo guess or a coarse predictor
then converges to whichever root is nearest, often a wake root, and the tracking follows that
root on (a branch silently replaced by a wake mode: "no flutter" where there is flutter).
Hence (i) every Newton correction of the continuation must stay below a fraction
``WAKE_GAP`` of that spacing (else the substep is halved), and (ii) the roots at the first
speed are checked by a homotopy in the aerodynamic coupling from the in-vacuo roots (where
the wake roots sit on their poles and cannot capture a branch), under the same step control.

Structural or wake root. Newton's correction alone cannot tell a branch from a wake root once
the branch has to cross the wake's line (thousands of rows: the line lies right of a damped
branch at low speed). The test is the structural share of the root (:func:`structural_share`),
|u^H D2 v| / |u^H F'(z) v| with u, v the left and right null vectors of F(z): u^H F' v is the
pencil's y^H L2 x, the structural term plus the aerodynamic states' part, so the share is
about 1 for a branch and small for a wake root (there F' ~ R / (z - p)^2 beside its pole p;
measured 0.004-0.07 against 0.87-1.0 at 4,000 rows). A continuation step that gives a root of
share below ``SHARE_MIN`` (or below half the previous one) is refused; where a branch cannot be
followed it is looked for again at each later speed (:mod:`.wake_branches`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.linear.system import DiscreteSystem

__all__ = ["BranchRoot", "TrackLoss", "newton_root", "in_vacuo_guesses", "wake_spacing",
           "start_roots", "track_branches", "dense_growth_rate"]

SystemAt = Callable[[float], DiscreteSystem]

WAKE_GAP = 0.3  # largest Newton correction of a continuation step, in wake-root spacings
NEUTRAL = 1e-9  # |ln z| below which a dense eigenvalue is neutral to round-off
# Structural share below which a continued root is taken for a wake root (a step is also
# refused where the share falls below half its previous value). Measured: 2D, 20 elements,
# 4,000 rows, 8 m/s: branches 0.87-1.05, wake roots 0.004-0.07; the paper case (60 rows),
# branch 1 near 80 m/s: down to 0.18 (strong aerodynamic damping, a branch all the same).
SHARE_MIN = 0.1
# Share at least this for a root found by search (wake_branches.search_root): an isolated
# root of the structure, not a hybrid beside the wake's line (0.17-0.44 at 1,000 rows).
SHARE_FOUND = 0.5
WAKE_REASONS = ("a branch became a wake root", "a branch jumped among the wake's roots")


@dataclass(frozen=True)
class BranchRoot:
    """A converged structural root of F(z) theta = 0.

    Attributes
    ----------
    z : complex
        Discrete-time eigenvalue.
    s : complex
        Continuous-time eigenvalue ln(z) / dt, 1/s.
    theta : ndarray, complex, shape (2n,)
        Right null vector (qdot, q) of F(z), unit 2-norm.
    iterations : int
    """

    z: complex
    s: complex
    theta: NDArray[np.complex128]
    iterations: int


def newton_root(
    system: DiscreteSystem, z0: complex, *, tol: float = 1e-11, max_iter: int = 50,
    max_step: float = 0.1,
) -> BranchRoot:
    """Converge a root of det F(z) from the guess ``z0`` by Newton's method.

    Parameters
    ----------
    system : DiscreteSystem
    z0 : complex
        Initial guess of the discrete-time eigenvalue.
    tol : float
        Stop when |dz| < tol * |z|.
    max_iter : int
    max_step : float
        Largest Newton step, relative to |z|.

    Returns
    -------
    BranchRoot

    Raises
    ------
    RuntimeError
        If Newton's method does not converge, or F(z) is not finite or its SVD fails on the
        way (never a ``LinAlgError``).
    """
    z = complex(z0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for it in range(1, max_iter + 1):
            f, df = system.structural_matrix_and_derivative(z)
            if not (np.all(np.isfinite(f)) and np.all(np.isfinite(df))):
                # a long wake inside |z| < 1 weighs its far rows by |z|^-W: overflow
                raise RuntimeError(f"F(z) is not finite at |z| = {abs(z):.6g} (the wake "
                                   "transfer z^-W overflows)")
            try:
                tr = np.trace(np.linalg.solve(f, df))
            except np.linalg.LinAlgError:  # F(z) exactly singular: z is a root to round-off
                tr = np.inf
            if tr == 0 or np.isnan(tr):
                raise RuntimeError(f"Newton on det F(z) broke down at z = {z}")
            dz = -1.0 / tr
            # damp steps larger than max_step of the distance to the origin (keeps ln z defined)
            lim = max_step * abs(z)
            if abs(dz) > lim:
                dz *= lim / abs(dz)
            z += dz
            if abs(dz) < tol * abs(z):
                f = system.structural_matrix(z)
                try:
                    _, _, vh = np.linalg.svd(f)
                except np.linalg.LinAlgError as exc:
                    raise RuntimeError(f"the null vector of F(z) at z = {z:.6g}: {exc}") from None
                theta = np.conj(vh[-1])
                return BranchRoot(z=z, s=complex(np.log(z) / system.dt), theta=theta,
                                  iterations=it)
    raise RuntimeError(f"Newton on det F(z) did not converge from z0 = {z0}")


def structural_share(system, z: complex) -> float:
    """Structural share |u^H D2 v| / |u^H F'(z) v| of the root z of det F (see the module text).

    About 1 for a structural branch (exactly 1 without aerodynamics), small for a wake root
    beside its pole. NaN if F(z) cannot be evaluated or decomposed.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        f, df = system.structural_matrix_and_derivative(complex(z))
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(df))):
            return math.nan
        try:
            u, _, vh = np.linalg.svd(f)
        except np.linalg.LinAlgError:
            return math.nan
        left, right = u[:, -1], np.conj(vh[-1])
        den = abs(np.conj(left) @ df @ right)
        if den == 0.0:
            return math.nan
        return float(abs(np.conj(left) @ system.d2 @ right) / den)


def share_floor(s: NDArray, gap: float) -> NDArray:
    """Least structural share of a branch's root: ``SHARE_FOUND`` where the root's damping
    |Re s| exceeds the wake-root spacing ``gap`` (its width then covers several wake roots,
    which share its structural content: a root of share below that is a hybrid, not the
    branch), else ``SHARE_MIN``; 0 (no test) where the spacing exceeds both 2 |Re s| and
    |s| / 10."""
    s = np.asarray(s)
    floor = np.where(np.abs(s.real) > gap, SHARE_FOUND, SHARE_MIN)
    # no test where the wake's roots are too sparse to be mistaken for the branch: spacing
    # beyond twice its damping and a tenth of |s| (short wakes: the paper's 60 rows)
    return np.where(gap < np.maximum(2.0 * np.abs(s.real), 0.1 * np.abs(s)), floor, 0.0)


def in_vacuo_guesses(omega: NDArray, zeta: float, time_scale: float, dt: float) -> NDArray:
    """Discrete-time (Tustin) eigenvalues of the damped structure alone, upper half-plane.

    s_k = omega_k / tau (-zeta + i sqrt(1 - zeta^2)); z_k = (1 + s dt / 2) / (1 - s dt / 2).
    """
    s = np.asarray(omega) / time_scale * (-zeta + 1j * math.sqrt(1.0 - zeta**2))
    return (1.0 + 0.5 * s * dt) / (1.0 - 0.5 * s * dt)


def _upper(root: BranchRoot) -> BranchRoot:
    """The member of the conjugate pair in the upper half-plane (the system is real)."""
    if root.s.imag >= 0.0:
        return root
    return BranchRoot(z=np.conj(root.z), s=np.conj(root.s), theta=np.conj(root.theta),
                      iterations=root.iterations)


def _met(new: NDArray) -> tuple[int, int] | None:
    """The first pair of branches converged to the same root, or None."""
    if len(new) < 2:
        return None
    gap = np.abs(new[:, None] - new[None, :])
    np.fill_diagonal(gap, np.inf)
    bad = gap < 1e-7 * np.maximum(np.abs(new), 1e-12)[:, None]
    if not bad.any():
        return None
    i, j = np.argwhere(bad)[0]
    return int(min(i, j)), int(max(i, j))


def _small_move(prev: NDArray, new: NDArray, rel_step: float) -> bool:
    """Every branch moved by less than ``rel_step`` of its size."""
    return bool(np.all(np.abs(new - prev) <= rel_step * np.maximum(np.abs(prev), 1e-12)))


def wake_spacing(wake_rows: int | None, dt: float) -> float:
    """Spacing 2 pi / (W dt) of the wake's roots along their line in the s-plane, 1/s.

    ``inf`` without a wake (the ROM): nothing crowds the branches.
    """
    if not wake_rows:
        return math.inf
    return 2.0 * math.pi / (wake_rows * dt)


@dataclass(frozen=True)
class TrackLoss:
    """Where and why a continuation stopped.

    Attributes
    ----------
    parameter : float
        Last parameter (speed in m/s, or coupling in [0, 1]) reached.
    target : float
        The parameter it could not reach.
    branches : tuple of int
        The branches concerned (0-based).
    reason : str
    """

    parameter: float
    target: float
    branches: tuple[int, ...]
    reason: str


class _Coupling:
    """F(z) with the aerodynamic term scaled by ``lam``: z D2 + D1 + lam (F(z) - z D2 - D1)."""

    def __init__(self, system, lam: float) -> None:
        self.system, self.lam, self.dt = system, float(lam), system.dt
        self.d2, self.d1 = system.d2, system.d1

    def structural_matrix_and_derivative(self, z: complex):
        f, df = self.system.structural_matrix_and_derivative(z)
        lam = self.lam
        return (lam * f + (1.0 - lam) * (z * self.d2 + self.d1),
                lam * df + (1.0 - lam) * self.d2)

    def structural_matrix(self, z: complex):
        return self.structural_matrix_and_derivative(z)[0]


def _step_roots(sysu, pred: NDArray, prev: NDArray, tol: float, rel_step: float,
                gap: float, prev_share: NDArray | None = None
                ) -> tuple[list[BranchRoot] | None, str, tuple[int, ...], NDArray | None]:
    """Newton from the predicted s of each branch; (roots, "", (), shares) if acceptable.

    A step is refused when Newton fails, when two branches meet, when a branch moves by more
    than ``rel_step`` of its size, or when Newton's correction from the predictor exceeds
    ``WAKE_GAP`` of the wake-root spacing ``gap`` (it may have landed on a neighbouring root),
    or, with a wake (finite ``gap``), when a root's structural share falls below ``SHARE_MIN``
    or below half of ``prev_share`` (the branch became a wake root).
    """
    cand = []
    for j, p in enumerate(pred):
        try:
            cand.append(_upper(newton_root(sysu, np.exp(p * sysu.dt), tol=tol)))
        except RuntimeError as exc:
            return None, f"Newton failed ({exc})", (j,), None
    s_new = np.array([r.s for r in cand])
    pair = _met(s_new)
    if pair is not None:
        return None, "two branches met", pair, None
    moved = np.abs(s_new - prev) > rel_step * np.maximum(np.abs(prev), 1e-12)
    if moved.any():
        return None, "a branch moved too far", tuple(
            int(j) for j in np.nonzero(moved)[0]), None
    jump = np.abs(s_new - pred) > WAKE_GAP * gap
    if jump.any():
        return None, "a branch jumped among the wake's roots", tuple(
            int(j) for j in np.nonzero(jump)[0]), None
    if math.isfinite(gap):
        share = np.array([structural_share(sysu, r.z) for r in cand])
        floor = share_floor(s_new, gap)
        if prev_share is not None:  # (a share above 1, near a double root, counts as 1)
            floor = np.where(floor > 0, np.maximum(floor, 0.5 * np.minimum(prev_share, 1.0)),
                             0.0)
        weak = ~(share >= floor)
        if weak.any():
            return None, "a branch became a wake root (structural share " + ", ".join(
                f"{share[j]:.3f}" for j in np.nonzero(weak)[0]) + ")", tuple(
                int(j) for j in np.nonzero(weak)[0]), None
        return cand, "", (), share
    return cand, "", (), None


def _continue(family, hist_p: list[float], hist_s: list[NDArray], target: float, h: float,
              *, tol: float, rel_step: float, max_halvings: int, wake_rows: int | None,
              lenient: bool, share_hist: list | None = None
              ) -> tuple[list[BranchRoot] | None, float, TrackLoss | None]:
    """Continue the roots from ``hist_p[-1]`` to ``target`` with substeps (histories extended).

    Returns (roots at target or None, last step, loss or None). With ``lenient`` a step that
    only moves a branch too far is accepted after ``max_halvings`` (a pair meeting the real
    axis moves like a square root); a meeting, a failed Newton, a jump among wake roots or a
    root that is a wake root by its structural share never is. ``share_hist`` (optional)
    receives the structural shares of the accepted steps (its last entry, if any, is the
    reference of the next step's share test).
    """
    share_hist = [] if share_hist is None else share_hist
    p = hist_p[-1]
    halvings = 0
    row = None
    while p < target:
        step = min(h, target - p)
        p_new = p + step
        if len(hist_p) >= 2:  # secant predictor in s
            w = step / (hist_p[-1] - hist_p[-2])
            pred = hist_s[-1] + w * (hist_s[-1] - hist_s[-2])
        else:
            pred = hist_s[-1]
        sysu = family(p_new)
        gap = wake_spacing(wake_rows, sysu.dt)
        prev_share = share_hist[-1] if share_hist else None
        cand, why, who, share = _step_roots(sysu, pred, hist_s[-1], tol, rel_step, gap,
                                            prev_share)
        if cand is None:
            halvings += 1
            if halvings <= max_halvings:
                h = step / 2.0
                continue
            if not (lenient and why == "a branch moved too far"):
                return None, step, TrackLoss(p, p_new, who, why)
            cand = [_upper(newton_root(sysu, np.exp(q * sysu.dt), tol=tol)) for q in pred]
            if math.isfinite(gap):
                share = np.array([structural_share(sysu, r.z) for r in cand])
                weak = ~(share >= share_floor(np.array([r.s for r in cand]), gap))
                if weak.any():
                    return None, step, TrackLoss(p, p_new, tuple(
                        int(j) for j in np.nonzero(weak)[0]), "a branch became a wake root")
        if share is not None:
            share_hist.append(share)
        halvings = max(halvings - 1, 0)
        h = 2.0 * step  # let the substep grow back after a hard spot
        p = p_new
        hist_p.append(p)
        hist_s.append(np.array([r.s for r in cand]))
        row = cand
    return row, h, None


def start_roots(
    system, z_guess: NDArray, *, tol: float = 1e-11, wake_rows: int | None = None,
    rel_step: float = 0.08, max_halvings: int = 12,
) -> tuple[list[BranchRoot], TrackLoss | None]:
    """The structural roots at one speed, each the continuation of its in-vacuo root.

    Newton's method from the in-vacuo guesses is checked against a homotopy in the
    aerodynamic coupling, F_lam(z) = z D2 + D1 + lam (F(z) - z D2 - D1), lam from 0 (the
    structure alone: the roots are the guesses, the wake roots sit on their poles) to 1, with
    the step control of the tracking. Where both agree (to 1e-8) the direct root is kept, so
    short wakes get the roots they always had; where the direct root is another one (a
    wake root captured it), the homotopy's root is returned.

    Returns
    -------
    roots : list of BranchRoot (or None)
        Upper half-plane. With a wake, a branch whose homotopy fails, or whose root is a wake
        root by its structural share, is None (not found at this speed).
    loss : TrackLoss or None
        If the homotopy could not be completed (then, without a wake, ``roots`` are the
        direct ones).
    """
    guesses = np.asarray(z_guess, dtype=complex)
    direct: list[BranchRoot | None] = []
    for g in guesses:
        try:
            direct.append(_upper(newton_root(system, g, tol=tol)))
        except RuntimeError:
            direct.append(None)
    s_ok = [r.s for r in direct if r is not None]
    spread = wake_spacing(wake_rows, system.dt)
    if (all(r is not None for r in direct) and _met(np.array(s_ok)) is None
            and not math.isfinite(spread)):
        return direct, None  # no wake to capture a branch: the direct roots stand
    # homotopy in the coupling
    row0 = [_upper(newton_root(_Coupling(system, 0.0), g, tol=tol)) for g in guesses]
    hist_p, hist_s = [0.0], [np.array([r.s for r in row0])]
    row, _, loss = _continue(lambda lam: _Coupling(system, lam), hist_p, hist_s, 1.0, 0.125,
                             tol=tol, rel_step=rel_step, max_halvings=max_halvings,
                             wake_rows=wake_rows, lenient=True)
    if row is None and math.isfinite(spread):
        # one branch lost in the wake's roots: the others on their own (the lost one None)
        row = []
        for g in guesses:
            r0 = _upper(newton_root(_Coupling(system, 0.0), g, tol=tol))
            one, _, _ = _continue(lambda lam: _Coupling(system, lam), [0.0],
                                  [np.array([r0.s])], 1.0, 0.125, tol=tol, rel_step=rel_step,
                                  max_halvings=max_halvings, wake_rows=wake_rows,
                                  lenient=True)
            row.append(None if one is None else one[0])
    if row is None:
        if all(r is not None for r in direct):
            return direct, loss
        return [], loss
    out: list[BranchRoot | None] = []
    for d, h in zip(direct, row, strict=True):
        same = d is not None and h is not None and abs(d.s - h.s) <= 1e-8 * abs(h.s)
        out.append(d if same else h)
    # a root that is a wake root by its structural share is no branch (None: searched later)
    out = [r if r is not None and structural_share(system, r.z) >= share_floor(r.s, spread)
           else None for r in out]
    return out, (loss if any(r is None for r in out) else None)


def track_branches(
    system_at: SystemAt,
    speeds: NDArray,
    z_start: NDArray,
    *,
    tol: float = 1e-11,
    rel_step: float = 0.08,
    max_halvings: int = 10,
    progress: Callable[[int, int], None] | None = None,
    wake_rows: int | None = None,
    losses: list[TrackLoss] | None = None,
    linked: list | None = None,
    alone: Callable | None = None,
) -> tuple[NDArray[np.complex128], list[list[BranchRoot]]]:
    """Follow structural branches over increasing speeds, with step control.

    The roots at ``speeds[0]`` are those of :func:`start_roots`. Between two reporting speeds
    the continuation takes substeps, halved until every branch moves by less than
    ``rel_step`` of its magnitude from the previous root (predicted by secant extrapolation
    in s), Newton's correction from the prediction stays below ``WAKE_GAP`` of the spacing of
    the wake's roots (``wake_rows``), and no two branches collapse onto one root. Roots are
    kept in the upper half-plane. Where a complex pair meets the real axis the roots move like
    a square root of the speed; after ``max_halvings`` refinements a step is accepted if only
    the move is large. Otherwise the tracking stops, the remaining rows are NaN and the
    reason is appended to ``losses`` (the caller reports it). With a wake (``wake_rows``) and
    ``alone``, the branches then go on one by one, a lost one searched for again at each later
    speed (NaN where it is not found), and so does a branch whose start root is a wake root.

    Parameters
    ----------
    system_at : callable
        ``system_at(U)`` returns the system at speed U (anything with ``dt``, ``d2``, ``d1``
        and ``structural_matrix_and_derivative``).
    speeds : ndarray, shape (k,)
        Increasing speeds at which the branches are reported, m/s.
    z_start : ndarray, shape (b,)
        Guesses of the discrete-time eigenvalues at ``speeds[0]`` (in-vacuo roots).
    rel_step : float
        Largest accepted relative change of a root over one substep.
    max_halvings : int
        Substep refinements allowed per interval before giving up.
    progress : callable, optional
        Called as ``progress(done, total)`` after each reporting speed.
    wake_rows : int, optional
        Rows of the lattice's wake (None for a model without one, the ROM).
    losses : list, optional
        Receives a :class:`TrackLoss` if the tracking stops (per branch with a wake).
    linked : list, optional
        Receives a bool array (k, b): True where branch j at speed i is the continuation of
        its root at speed i - 1 (False where it was found by search or not found).
    alone : callable, optional
        How the branches go on one by one after a loss among the wake's roots (or from start
        roots that are wake roots): :func:`flagflutter.linear.wake_branches.go_on_alone`
        (passed in by the caller: that module builds on this one). Without it the tracking
        stops there.

    Returns
    -------
    s : ndarray, complex, shape (k, b)
        Continuous-time eigenvalues, 1/s.
    roots : list of list of BranchRoot
        ``roots[i][j]``: branch j at speed i.

    Raises
    ------
    RuntimeError
        If the roots at ``speeds[0]`` cannot be found.
    """
    speeds = np.asarray(speeds, dtype=float)
    losses = [] if losses is None else losses
    sys0 = system_at(float(speeds[0]))
    row, loss = start_roots(sys0, z_start, tol=tol, wake_rows=wake_rows)
    if not row:
        raise RuntimeError(f"the in-vacuo roots could not be continued to the coupled ones "
                           f"({loss.reason} at coupling {loss.parameter:.3g})")
    s_out = np.zeros((len(speeds), len(row)), dtype=complex)
    link = np.zeros((len(speeds), len(row)), dtype=bool)
    link[0] = [r is not None for r in row]
    s_out[0] = [r.s if r is not None else complex(np.nan, np.nan) for r in row]
    roots: list[list[BranchRoot | None]] = [row]
    per_branch = wake_rows and any(r is None for r in row)
    if per_branch and loss is not None:
        losses.append(TrackLoss(float(speeds[0]), float(speeds[0]), tuple(
            j for j, r in enumerate(row) if r is None), f"{loss.reason} (start roots)"))
    start = 1
    if not per_branch:
        hist_u, hist_s = [float(speeds[0])], [s_out[0].copy()]
        if progress is not None:
            progress(1, len(speeds))
        for i in range(1, len(speeds)):
            h = float(speeds[i]) - hist_u[-1]
            new, h, loss = _continue(system_at, hist_u, hist_s, float(speeds[i]), h, tol=tol,
                                     rel_step=rel_step, max_halvings=max_halvings,
                                     wake_rows=wake_rows, lenient=True)
            if new is None:
                s_out[i:] = np.nan
                losses.append(loss)
                # a branch lost among the wake's roots goes on alone; other losses (two
                # branches met: a coalescence) stop the tracking as before
                per_branch = bool(wake_rows) and loss.reason.startswith(WAKE_REASONS)
                start = i
                break
            s_out[i] = hist_s[-1]
            link[i] = True
            roots.append(new)
            if progress is not None:
                progress(i + 1, len(speeds))
    if per_branch and alone is not None:  # a long wake: the branches on their own
        alone(system_at, speeds, start, s_out, link, roots, z_start, sys0.dt, tol=tol,
              rel_step=rel_step, max_halvings=max_halvings, wake_rows=wake_rows,
              losses=losses, progress=progress)
    elif per_branch and start == 1:  # no one to go on with: the track stops at the start
        s_out[1:] = np.nan
        link[:] = False
    if linked is not None:
        linked.append(link)
    return s_out, roots


def dense_growth_rate(system: DiscreteSystem, *, exclude_neutral: bool = False
                      ) -> tuple[float, complex]:
    """Largest real part over *all* eigenvalues of the pencil, by a dense eigen-solve.

    Parameters
    ----------
    system : DiscreteSystem
    exclude_neutral : bool
        Leave out eigenvalues on the unit circle to round-off, |ln |z|| < ``NEUTRAL`` (e.g.
        the wake's conserved-circulation mode z = 1 of ``wake_relaxation = 1``, whose s is
        +-1e-10 by round-off): neutral is not unstable.

    Returns
    -------
    growth : float
        max Re(s), 1/s (-inf if every eigenvalue is left out).
    s : complex
        The eigenvalue that attains it.
    """
    s = system.continuous(system.eigenvalues())
    s = s[np.isfinite(s)]
    if exclude_neutral:
        s = s[np.abs(s.real) * system.dt >= NEUTRAL]
        if len(s) == 0:
            return -math.inf, complex(np.nan)
    k = int(np.argmax(s.real))
    return float(s[k].real), complex(s[k])
