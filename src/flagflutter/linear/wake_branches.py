"""Structural branches among a long wake's roots: each branch on its own, found again by search.

With thousands of wake rows the wake's roots of det F(z) crowd a line in the s-plane that can
lie to the right of a damped branch (2D, 20 elements, 4,000 rows: Re s ~ -1 1/s at 8 m/s
against -2.4 for the flutter branch). There the branch has no root of its own: its structural
content is shared among the wake roots beside it (shares 0.02-0.07 each), and no continuation
can follow it. It comes out again as an isolated root (share ~1) to the right of the line as
the speed rises, and that is where it crosses Re s = 0.

When the joint tracking of :func:`~flagflutter.linear.eigen.track_branches` stops, the branches
go on one by one here: a branch that can be continued (every step passing the tests of
:func:`~flagflutter.linear.eigen._step_roots`, its structural share included) is continued; one
that cannot is looked for at every later reporting speed by Newton's method from a grid of
starts in its own frequency window (between the geometric means of its in-vacuo frequency and
its neighbours'), the root taken being the rightmost one whose structural share is at least
``SHARE_FOUND`` (the one that matters for flutter). Such a root is marked as not linked to the
previous speed's, so that a flutter crossing on it is bracketed again by continuing it back
in speed (:func:`bracket_back`), not by interpolating between two different roots.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from flagflutter.linear.eigen import (
    SHARE_FOUND,
    BranchRoot,
    TrackLoss,
    _continue,
    _upper,
    newton_root,
    structural_share,
    wake_spacing,
)

__all__ = ["frequency_windows", "search_root", "go_on_alone", "continue_each", "bracket_back"]

SEARCH_RE = 8  # starts across Re s
SEARCH_IM = 16  # starts across Im s
SEARCH_ITER = 16  # Newton iterations per start (steps of half the spacing: 8 spacings)


def frequency_windows(s_vacuo: NDArray) -> list[tuple[float, float]]:
    """Im s windows of the branches: between geometric means of neighbouring in-vacuo |Im s|.

    Branch 1 reaches down to a tenth of its frequency (a frequency above zero: a neutral or
    real root is not an oscillation of the plate), the last up to 1.5 times its own.
    """
    w = np.abs(np.asarray(s_vacuo).imag)
    edges = np.sqrt(w[:-1] * w[1:])
    lo = np.concatenate([[0.1 * w[0]], edges])
    hi = np.concatenate([edges, [1.5 * w[-1]]])
    return [(float(a), float(b)) for a, b in zip(lo, hi, strict=True)]


def search_root(system, window: tuple[float, float], *, tol: float = 1e-11,
                right_of: float = -math.inf) -> tuple[BranchRoot | None, float]:
    """The rightmost root of det F in the frequency ``window`` with structural share >= SHARE_FOUND.

    Newton's method from ``SEARCH_RE`` x ``SEARCH_IM`` starts over Re s in [-w/2, w/4],
    Im s in the window (w its upper edge), each correction bounded by half the starts'
    spacing so that each start converges to a root near it. Only roots with Re s above
    ``right_of`` are wanted (starts further left are skipped).

    Returns
    -------
    root : BranchRoot or None
        None if no such root is found.
    wake_re : float
        Largest Re s of the roots of smaller share met on the way (the wake's line there;
        -inf if none).
    """
    lo, hi = window
    dt = system.dt
    d_im = (hi - lo) / SEARCH_IM
    best: BranchRoot | None = None
    seen: list[complex] = []
    wake_re = -math.inf
    for im in lo + d_im * (np.arange(SEARCH_IM) + 0.5):
        for re in np.linspace(-0.5 * hi, 0.25 * hi, SEARCH_RE):
            if re < max(right_of, best.s.real if best is not None else -math.inf) - d_im:
                continue  # cannot end right of the best root found
            try:
                r = _upper(newton_root(system, np.exp(complex(re, im) * dt), tol=tol,
                                       max_step=0.5 * d_im * dt, max_iter=SEARCH_ITER))
            except RuntimeError:
                continue
            if (not lo <= r.s.imag < hi or r.s.real <= right_of
                    or (best is not None and r.s.real <= best.s.real)):
                continue
            if any(abs(r.s - q) <= 1e-8 * abs(q) for q in seen):
                continue
            seen.append(r.s)
            if structural_share(system, r.z) >= SHARE_FOUND:
                best = r
            else:
                wake_re = max(wake_re, r.s.real)
    return best, wake_re


def go_on_alone(system_at, speeds: NDArray, start: int, s_out: NDArray, linked: NDArray,
                roots: list, z_start: NDArray, dt0: float, *, tol: float, rel_step: float,
                max_halvings: int, wake_rows: int | None, losses: list[TrackLoss],
                progress=None) -> None:
    """The branches one by one from row ``start`` (the ``alone`` hook of ``track_branches``).

    With ``start == 1`` the branches whose start root was a wake root (None in ``roots[0]``)
    are first searched for at ``speeds[0]``; then :func:`continue_each`. ``z_start`` are the
    in-vacuo roots (their frequencies set the windows), ``dt0`` the step at ``speeds[0]``.
    """
    windows = frequency_windows(np.log(np.asarray(z_start, dtype=complex)) / dt0)
    row = roots[0]
    line = [-math.inf] * len(row)
    if start == 1:  # start roots that are wake roots: search their windows at speeds[0]
        sys0 = system_at(float(speeds[0]))
        for j, r in enumerate(row):
            if r is None:
                r, line[j] = search_root(sys0, windows[j], tol=tol)
                row[j] = r
                if r is not None:
                    s_out[0, j] = r.s
        if progress is not None:
            progress(1, len(speeds))
    continue_each(system_at, speeds, start, s_out, linked, roots, windows, tol=tol,
                  rel_step=rel_step, max_halvings=max_halvings, wake_rows=wake_rows,
                  losses=losses, progress=progress, line=line)


def continue_each(system_at, speeds: NDArray, start: int, s_out: NDArray, linked: NDArray,
                  roots: list, windows: list[tuple[float, float]], *, tol: float,
                  rel_step: float, max_halvings: int, wake_rows: int | None,
                  losses: list[TrackLoss], progress=None, line: list[float] | None = None
                  ) -> None:
    """Fill rows ``start`` on of ``s_out`` (and ``linked``, ``roots``) branch by branch.

    Row ``start - 1`` holds the last jointly tracked roots (NaN for a branch not found there).
    A branch is continued from its last root while it can be; otherwise it is searched for
    (:func:`search_root`) at each speed, and stays NaN where no structural root is found. Each
    branch's failures are appended to ``losses``. ``line`` (optional): Re s of the wake's line
    in each window (``search_root``'s second result) where row ``start - 1`` was searched.
    """
    nb = s_out.shape[1]
    hist: list[tuple[list[float], list[NDArray]] | None] = []
    for j in range(nb):
        s_prev = s_out[start - 1, j] if start > 0 else complex(np.nan)
        ok = start > 0 and bool(np.isfinite(s_prev))
        hist.append(([float(speeds[start - 1])], [np.array([s_prev])]) if ok else None)
    # a branch not continued into row start - 1 (found by search there) is searched again
    searched = [h is None or not linked[start - 1, j] for j, h in enumerate(hist)]
    # Re s of the wake's line in each window, from the last search (-inf: not known yet)
    line = [-math.inf] * nb if line is None else list(line)
    for i in range(start, len(speeds)):
        u = float(speeds[i])
        sysu = system_at(u)
        row: list[BranchRoot | None] = []
        for j in range(nb):
            got = None
            if hist[j] is not None:
                hu, hs = hist[j]
                new, _, loss = _continue(system_at, hu, hs, u, u - hu[-1], tol=tol,
                                         rel_step=rel_step, max_halvings=max_halvings,
                                         wake_rows=wake_rows, lenient=True)
                if new is not None:
                    got = new[0]
                else:
                    hist[j] = None
                    if loss is not None:
                        losses.append(TrackLoss(loss.parameter, loss.target, (j,), loss.reason))
            gap = wake_spacing(wake_rows, sysu.dt)
            if searched[j] and got is not None and got.s.real > line[j] + 2.0 * gap:
                searched[j] = False  # right of the wake's line: nothing can overtake it there
            if searched[j] or got is None:
                # a branch found by search may be a lesser root while the branch is still
                # inside the wake's line: look again, keep the rightmost structural root;
                # a root more damped than the wake's line is none of the branch's (its
                # content is among the wake roots), so look only right of that line
                right = line[j] - 2.0 * gap
                if got is not None:
                    right = max(right, got.s.real + 1e-9 * abs(got.s))
                found, wake_re = search_root(sysu, windows[j], tol=tol, right_of=right)
                if math.isfinite(wake_re):
                    line[j] = wake_re
                if found is not None:
                    got = found
                    hist[j] = ([u], [np.array([found.s])])
                    linked[i, j] = False
                    searched[j] = True
                elif got is not None:
                    linked[i, j] = True
            else:
                linked[i, j] = True
            s_out[i, j] = got.s if got is not None else complex(np.nan, np.nan)
            row.append(got)
        _one_branch_per_root(s_out[i], linked[i], row, hist, searched)
        roots.append(row)
        if progress is not None:
            progress(i + 1, len(speeds))


def _one_branch_per_root(s_row: NDArray, link_row: NDArray, row: list, hist: list,
                         searched: list) -> None:
    """Two branches on one root (each followed on its own, nothing keeps them apart): the one
    that reached it by search, or else the later one, is dropped there (NaN, searched again)."""
    for a in range(len(row)):
        for b in range(a + 1, len(row)):
            if row[a] is None or row[b] is None:
                continue
            if abs(row[a].s - row[b].s) <= 1e-7 * abs(row[a].s):
                k = b if link_row[a] or not link_row[b] else a
                row[k], hist[k], searched[k] = None, None, True
                s_row[k], link_row[k] = complex(np.nan, np.nan), False


def bracket_back(system_at, u_lo: float, u_hi: float, s_hi: complex, *, tol: float = 1e-11,
                 wake_rows: int | None = None) -> tuple[float, complex, float, complex] | None:
    """Continue the unstable root ``s_hi`` at ``u_hi`` down in speed to where Re s < 0.

    Returns (u_a, s_a, u_b, s_b), u_a < u_b, with Re s_a < 0 <= Re s_b on one continuous
    root, or None if it cannot be continued so far (down to ``u_lo``).
    """
    hist_p, hist_s = [0.0], [np.array([s_hi])]
    _continue(lambda p: system_at(u_hi - p), hist_p, hist_s, u_hi - u_lo, 0.25 * (u_hi - u_lo),
              tol=tol, rel_step=0.08, max_halvings=12, wake_rows=wake_rows, lenient=True)
    for k in range(1, len(hist_p)):
        if hist_s[k][0].real < 0.0:
            return (u_hi - hist_p[k], complex(hist_s[k][0]), u_hi - hist_p[k - 1],
                    complex(hist_s[k - 1][0]))
    return None
