"""Planar vortex-lattice geometry of support + panel + wake (paper Section 2.1, Fig. 1).

The rigid support (length L0) and the elastic panel (length L) form one flat lifting surface of
chord c = L0 + L, divided into ``chordwise`` equal elements of length dx = c / chordwise; the
wake continues with ``wake_rows`` elements of the same length (paper: "all the flow elements are
of equal size dx"). In element k (counted from the support's leading edge, x = 0, body first,
then wake) the bound vortex sits at the quarter chord, x = (k + 1/4) dx, and, on the body, the
collocation point at the three-quarter chord, x = (k + 3/4) dx. Across the span b the surface is
cut into ``spanwise`` equal strips; every element is a horseshoe vortex whose trailing legs run
along the strip edges to +infinity, and each collocation point lies at its strip's mid-span.

The clamp x = L0 need not fall on an element boundary (with the paper's 60 elements over
c = 0.37 m it falls inside element 17): the downwash mode Phi is zero on the support and
continuous with its slope at the clamp (phi(0) = phi'(0) = 0), so sampling it at any point is
well defined. ``span = inf`` gives the infinite-span ("2d") lattice of one strip.

Circulations are ordered strip-major: index = strip * rows + k, rows = chordwise + wake_rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.kernel import horseshoe_downwash, vortex_2d_downwash

__all__ = ["Lattice", "influence_matrix", "influence_matrix_direct", "symmetric_strip_basis"]


@dataclass(frozen=True)
class Lattice:
    """Uniform planar lattice of horseshoe vortices.

    Parameters
    ----------
    chord : float
        Total body chord c = L0 + L, m.
    chordwise : int
        Number of body elements along the chord.
    wake_rows : int
        Number of wake elements (each dx long) per strip.
    span : float
        Span b, m; ``math.inf`` for the two-dimensional lattice.
    spanwise : int
        Number of spanwise strips (must be 1 when ``span`` is infinite).
    support_length : float
        Length L0 of the rigid part at the front, m (0 <= L0 < c).
    """

    chord: float
    chordwise: int
    wake_rows: int
    span: float = math.inf
    spanwise: int = 1
    support_length: float = 0.0

    def __post_init__(self) -> None:
        if not (self.chord > 0 and math.isfinite(self.chord)):
            raise ValueError(f"chord: must be a finite number > 0 (got {self.chord!r})")
        if self.chordwise < 1 or self.wake_rows < 1 or self.spanwise < 1:
            raise ValueError("chordwise, wake_rows and spanwise must be >= 1")
        if not self.span > 0:
            raise ValueError(f"span: must be > 0 (got {self.span!r})")
        if math.isinf(self.span) and self.spanwise != 1:
            raise ValueError("an infinite-span lattice has exactly one strip")
        if not 0.0 <= self.support_length < self.chord:
            raise ValueError("support_length: must satisfy 0 <= L0 < chord")

    # -- sizes -----------------------------------------------------------------------------
    @property
    def is_2d(self) -> bool:
        """True for the infinite-span lattice."""
        return math.isinf(self.span)

    @property
    def dx(self) -> float:
        """Element length, m."""
        return self.chord / self.chordwise

    @property
    def rows(self) -> int:
        """Vortices per strip, body plus wake."""
        return self.chordwise + self.wake_rows

    @property
    def n_body(self) -> int:
        """Number of body (bound) vortices = number of collocation points."""
        return self.chordwise * self.spanwise

    @property
    def n_gamma(self) -> int:
        """Number of vortices, body plus wake."""
        return self.rows * self.spanwise

    @property
    def strip_width(self) -> float:
        """Width of a strip, m (inf for 2D)."""
        return self.span / self.spanwise

    # -- geometry (m) ---------------------------------------------------------------------
    @cached_property
    def x_vortex(self) -> NDArray[np.float64]:
        """Streamwise positions of the vortices of one strip, body then wake, shape (rows,)."""
        return (np.arange(self.rows) + 0.25) * self.dx

    @cached_property
    def x_collocation(self) -> NDArray[np.float64]:
        """Streamwise positions of the collocation points of one strip, shape (chordwise,)."""
        return (np.arange(self.chordwise) + 0.75) * self.dx

    @cached_property
    def y_edges(self) -> NDArray[np.float64]:
        """Strip edges (trailing-leg stations), shape (spanwise + 1,); [-inf, inf] in 2D."""
        if self.is_2d:
            return np.array([-np.inf, np.inf])
        return np.linspace(-0.5 * self.span, 0.5 * self.span, self.spanwise + 1)

    @cached_property
    def y_centres(self) -> NDArray[np.float64]:
        """Strip mid-span stations, where the collocation points lie, shape (spanwise,)."""
        if self.is_2d:
            return np.zeros(1)
        return 0.5 * (self.y_edges[:-1] + self.y_edges[1:])

    @cached_property
    def body_index(self) -> NDArray[np.intp]:
        """Indices of the body vortices in the circulation vector, shape (spanwise, chordwise)."""
        strips = np.arange(self.spanwise)[:, None] * self.rows
        return strips + np.arange(self.chordwise)[None, :]

    @cached_property
    def mirror(self) -> NDArray[np.intp]:
        """Permutation of the circulation vector that reflects the lattice about y = 0."""
        idx = np.arange(self.n_gamma).reshape(self.spanwise, self.rows)
        return idx[::-1].ravel()

    def symmetric_basis(self) -> NDArray[np.float64]:
        """Orthonormal basis of spanwise-symmetric circulation vectors.

        Returns
        -------
        ndarray, shape (n_gamma, n_sym)
            Columns (e_m + e_mirror(m)) / sqrt(2) for strip pairs and e_m for a centre strip;
            n_sym = rows * ceil(spanwise / 2). The influence and wake equations commute with
            the mirror, so this subspace is invariant and holds every response of a
            spanwise-uniform structure exactly.
        """
        return symmetric_strip_basis(self.spanwise, self.rows)


def symmetric_strip_basis(spanwise: int, per_strip: int) -> NDArray[np.float64]:
    """Orthonormal basis of strip-major vectors that are symmetric under the span mirror.

    Parameters
    ----------
    spanwise : int
        Number of strips m (strip s mirrors strip m - 1 - s).
    per_strip : int
        Entries per strip (the vector is strip-major, size m * per_strip).

    Returns
    -------
    ndarray, shape (m * per_strip, ceil(m / 2) * per_strip)
    """
    m = spanwise
    half = (m + 1) // 2
    basis = np.zeros((m * per_strip, half * per_strip))
    idx = np.arange(per_strip)
    for s in range(half):
        t = m - 1 - s
        w = 1.0 if s == t else 1.0 / math.sqrt(2.0)
        cols = s * per_strip + idx
        basis[s * per_strip + idx, cols] += w
        if t != s:
            basis[t * per_strip + idx, cols] += w
    return basis


def influence_matrix(lattice: Lattice) -> NDArray[np.float64]:
    """Nondimensional downwash influence matrix of the lattice (paper Eq. 1).

    Uses the translation invariance of the uniform lattice: the downwash at a collocation
    point depends only on the chordwise index offset and the strip offset, so the kernel is
    evaluated once per distinct offset and gathered.

    Parameters
    ----------
    lattice : Lattice

    Returns
    -------
    ndarray, shape (n_body, n_gamma)
        K_bar[i, j] = dx * K_ij: downwash at collocation point i (rows ordered like
        ``lattice.body_index``) per unit circulation Gamma_j / dx. With Gamma = U dx Gamma_bar
        and downwash w = U w_bar, sum_j K_bar[i, j] Gamma_bar_j = w_bar_i.
    """
    n, rows, m = lattice.chordwise, lattice.rows, lattice.spanwise
    # chordwise offset i - k runs over -(rows - 1) .. n - 1; distance (i - k + 1/2) dx.
    offsets = np.arange(-(rows - 1), n) + 0.5
    if lattice.is_2d:
        table = vortex_2d_downwash(offsets, 0.0)[None, :]
    else:
        h = lattice.strip_width / lattice.dx  # strip width in units of dx
        dm = np.arange(-(m - 1), m)  # strip offset (source strip - receiving strip)
        # receiving point at y = 0; source strip spans [(dm - 1/2) h, (dm + 1/2) h].
        table = horseshoe_downwash(
            offsets[None, :], 0.0, 0.0, ((dm - 0.5) * h)[:, None], ((dm + 0.5) * h)[:, None]
        )
    i = np.arange(n)
    k = np.arange(rows)
    col_chord = (i[:, None] - k[None, :]) + rows - 1  # (n, rows)
    strip_r = np.arange(m)
    col_strip = (strip_r[None, :] - strip_r[:, None]) + m - 1  # (m_recv, m_src)
    big = table[col_strip[:, None, :, None], col_chord[None, :, None, :]]  # (m, n, m, rows)
    return big.reshape(m * n, m * rows)


def influence_matrix_direct(lattice: Lattice) -> NDArray[np.float64]:
    """Same as :func:`influence_matrix` by brute force over all point-vortex pairs.

    Every horseshoe is evaluated with the general Biot-Savart kernel at every collocation
    point; meant for verification on small lattices.
    """
    xc = np.broadcast_to(lattice.x_collocation[None, :], (lattice.spanwise, lattice.chordwise))
    yc = np.broadcast_to(lattice.y_centres[:, None], (lattice.spanwise, lattice.chordwise))
    xv = np.broadcast_to(lattice.x_vortex[None, :], (lattice.spanwise, lattice.rows))
    ya = np.broadcast_to(lattice.y_edges[:-1, None], (lattice.spanwise, lattice.rows))
    yb = np.broadcast_to(lattice.y_edges[1:, None], (lattice.spanwise, lattice.rows))
    xi, yi = xc.ravel()[:, None], yc.ravel()[:, None]
    xj, yaj, ybj = xv.ravel()[None, :], ya.ravel()[None, :], yb.ravel()[None, :]
    if lattice.is_2d:
        return lattice.dx * vortex_2d_downwash(xi, xj)
    return lattice.dx * horseshoe_downwash(xi, yi, xj, yaj, ybj)
