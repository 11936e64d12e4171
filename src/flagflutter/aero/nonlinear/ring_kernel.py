"""Compiled Biot-Savart kernel of vortex-ring lattices on arbitrary (deformed) surfaces.

A lattice of vortex rings is given by its corner grid ``corners[k, e]`` (k = 0..R-1 chordwise
stations, e = 0..E-1 spanwise edges). Ring (k, j) has the corners
A = c[k, j] -> B = c[k, j+1] -> C = c[k+1, j+1] -> D = c[k+1, j] -> A: its front (spanwise)
segment points along +y, so that on a planar lattice it is the bound vortex of the package's
horseshoe convention (:mod:`flagflutter.aero.kernel`) and carries lift for Gamma > 0.
Optionally the last row is a semi-infinite horseshoe: front segment c[R-1, j] -> c[R-1, j+1]
and two legs to +infinity along +x (the linear lattice's far-wake element).

Each straight segment from a to b of unit circulation induces (Biot-Savart; Katz & Plotkin,
*Low-Speed Aerodynamics*, 2nd ed., Eq. 10.115)

    v(p) = 1 / (4 pi) * (r1 x r2) / |r1 x r2|^2 * r0 . (r1 / |r1| - r2 / |r2|),

r0 = b - a, r1 = p - a, r2 = p - b, and a semi-infinite one from a along the unit vector e

    v(p) = 1 / (4 pi) * (e x r1) / (|r1| (|r1| - e . r1)).

With a core radius r_c > 0 both are multiplied by the Vatistas (n = 2) factor
d^2 / sqrt(d^4 + r_c^4), d the distance from the segment's line (Vatistas, Kozel & Mih 1991):
finite on the line, Biot-Savart outside the core. With r_c = 0 a point on a segment's line (or
at an end point) gets nothing from it, as :func:`flagflutter.aero.kernel.segment_velocity`.

Every segment is shared by two rings; the kernel evaluates each once per field point and
combines them, so a ring costs two segment evaluations. Loops over the field points run in
parallel (numba ``prange``) only for calls of at least ``PARALLEL_MIN_SEGMENTS`` segment
evaluations; smaller ones (every lattice of the package's cases) run on one thread, which is
faster there, and much faster on a loaded machine.

Spanwise-uniform grids (every strip the same chordwise section, equally spaced strips: the
package's body always, a prescribed wake always) seen from strip centres have influences that
depend on the strip offset only: :func:`ring_velocities_uniform` evaluates each offset once per
chordwise point, and its fused forms give what the lattice needs without the (P, rings, m, 3)
array -- :func:`ring_normal_influence_uniform` the normal-velocity matrix with mirrored strips
folded into their half-span unknowns, :func:`ring_induced_uniform` the velocity induced by
rings of given strengths (issue 14).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "UniformGrid",
    "ring_induced_uniform",
    "ring_normal_influence_uniform",
    "ring_velocities",
    "ring_velocities_uniform",
]

_INV_FOUR_PI = 1.0 / (4.0 * math.pi)
_EPS_REL = 1e-12  # relative line distance under which a core-free segment induces nothing


@numba.njit(cache=True, inline="always")
def _segment(px, py, pz, ax, ay, az, bx, by, bz, rc4, out):
    r0x, r0y, r0z = bx - ax, by - ay, bz - az
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    l2 = r0x * r0x + r0y * r0y + r0z * r0z
    if n1 == 0.0 or n2 == 0.0 or l2 == 0.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        return
    if rc4 > 0.0:
        # Vatistas: (1 / c2) d^2 / sqrt(d^4 + rc^4) with d^2 = c2 / l2
        denom = math.sqrt(c2 * c2 + rc4 * l2 * l2)
        if denom == 0.0:
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
            return
    else:
        if c2 <= (_EPS_REL * _EPS_REL) * l2 * l2:
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
            return
        denom = c2
    proj = (r0x * (r1x / n1 - r2x / n2) + r0y * (r1y / n1 - r2y / n2)
            + r0z * (r1z / n1 - r2z / n2))
    f = _INV_FOUR_PI * proj / denom
    out[0] = f * cx
    out[1] = f * cy
    out[2] = f * cz


@numba.njit(cache=True, inline="always")
def _semi_infinite_x(px, py, pz, ax, ay, az, rc4, out):
    """Semi-infinite segment from a along +x."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    # e x r1 with e = (1, 0, 0)
    cy = -r1z
    cz = r1y
    d2 = r1y * r1y + r1z * r1z
    if rc4 > 0.0:
        if d2 == 0.0:
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
            return
        smooth = d2 / math.sqrt(d2 * d2 + rc4)
    else:
        if d2 <= 1e-24 * (n1 * n1 + 1e-300):
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
            return
        smooth = 1.0
    along = r1x
    if along > 0.0:
        denom = d2 / (n1 + along)
    else:
        denom = n1 - along
    f = _INV_FOUR_PI * smooth / (n1 * denom)
    out[0] = 0.0
    out[1] = f * cy
    out[2] = f * cz


@numba.njit(cache=True)
def _point_velocities(p, points, corners, semi_infinite, rc4, out):
    """out[p] for the field point p: every ring of the grid, each segment evaluated once."""
    rows, edges = corners.shape[0], corners.shape[1]
    strips = edges - 1
    n_rings = rows if semi_infinite else rows - 1
    px, py, pz = points[p, 0], points[p, 1], points[p, 2]
    span = np.empty((rows, strips, 3))
    chord = np.empty((rows, edges, 3))  # chord[k, e]: c[k, e] -> c[k+1, e]; last row: +inf
    tmp = np.empty(3)
    for k in range(rows):
        for j in range(strips):
            _segment(px, py, pz, corners[k, j, 0], corners[k, j, 1], corners[k, j, 2],
                     corners[k, j + 1, 0], corners[k, j + 1, 1], corners[k, j + 1, 2],
                     rc4, tmp)
            span[k, j, 0] = tmp[0]
            span[k, j, 1] = tmp[1]
            span[k, j, 2] = tmp[2]
    for k in range(rows - 1):
        for e in range(edges):
            _segment(px, py, pz, corners[k, e, 0], corners[k, e, 1], corners[k, e, 2],
                     corners[k + 1, e, 0], corners[k + 1, e, 1], corners[k + 1, e, 2],
                     rc4, tmp)
            chord[k, e, 0] = tmp[0]
            chord[k, e, 1] = tmp[1]
            chord[k, e, 2] = tmp[2]
    if semi_infinite:
        k = rows - 1
        for e in range(edges):
            _semi_infinite_x(px, py, pz, corners[k, e, 0], corners[k, e, 1],
                             corners[k, e, 2], rc4, tmp)
            chord[k, e, 0] = tmp[0]
            chord[k, e, 1] = tmp[1]
            chord[k, e, 2] = tmp[2]
    for k in range(n_rings):
        for j in range(strips):
            for d in range(3):
                v = span[k, j, d] + chord[k, j + 1, d] - chord[k, j, d]
                if k + 1 < rows:
                    v -= span[k + 1, j, d]
                out[p, k, j, d] = v


@numba.njit(cache=True, parallel=True)
def _ring_velocities_parallel(points, corners, semi_infinite, rc4, out):
    for p in numba.prange(points.shape[0]):
        _point_velocities(p, points, corners, semi_infinite, rc4, out)


@numba.njit(cache=True, nogil=True)
def _ring_velocities_serial(points, corners, semi_infinite, rc4, out):
    for p in range(points.shape[0]):
        _point_velocities(p, points, corners, semi_infinite, rc4, out)


# Segment evaluations of one call above which the field points are shared among threads.
# Below it the threads' start and join cost more than they save: on the 2-core machine, with
# other processes running (load 3.7), a parallel call of the 20 x 3 or 60 x 5 lattice waited
# ~8 ms for its threads whatever its size (lattice step 24 ms against 0.7 ms and 8.5 ms
# serial; issue 14). 2e6 evaluations are ~50 ms of serial work.
PARALLEL_MIN_SEGMENTS = 2_000_000


def ring_velocities(
    points: NDArray[np.float64],
    corners: NDArray[np.float64],
    *,
    semi_infinite: bool = False,
    core: float = 0.0,
) -> NDArray[np.float64]:
    """Velocity at ``points`` per unit circulation of each ring of a corner grid.

    Parameters
    ----------
    points : ndarray, shape (P, 3)
        Field points.
    corners : ndarray, shape (R, E, 3)
        Ring corners: R chordwise stations by E spanwise edges (E - 1 strips).
    semi_infinite : bool
        The last station starts a horseshoe to +infinity along +x (R rings per strip);
        otherwise the rings are closed (R - 1 per strip).
    core : float
        Vatistas core radius r_c (same length unit as the points); 0 for the bare kernel.

    Returns
    -------
    ndarray, shape (P, n_rings, E - 1, 3)
        Velocity per unit ring circulation (inverse length unit).
    """
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    c = np.ascontiguousarray(corners, dtype=np.float64)
    if c.ndim != 3 or c.shape[2] != 3 or c.shape[0] < (1 if semi_infinite else 2) or c.shape[1] < 2:
        raise ValueError(f"corners: must have shape (R, E, 3) with E >= 2 (got {c.shape})")
    rings = c.shape[0] if semi_infinite else c.shape[0] - 1
    out = np.empty((pts.shape[0], rings, c.shape[1] - 1, 3))
    segments = c.shape[0] * (c.shape[1] - 1) + c.shape[0] * c.shape[1]
    kernel = (_ring_velocities_parallel if pts.shape[0] * segments >= PARALLEL_MIN_SEGMENTS
              else _ring_velocities_serial)
    kernel(pts, c, bool(semi_infinite), float(core) ** 4, out)
    return out


@numba.njit(cache=True, inline="always")
def _offset_tables(px, pz, stations, y0, strip, yc0, n_y, semi_infinite, rc4, span, chord, tmp,
                   inv):
    """Segment velocities at (px, yc0, pz) of every strip offset: span[k, q] the spanwise
    segment of station k on virtual strip q, chord[k, q] the chordwise one on virtual edge q
    (y = y0 + (q - n_y + 1) strip); the last station's legs to +infinity if semi-infinite.

    Biot-Savart of the segment (module docstring) in closed form for this grid: with the
    field point at y = 0, d_k = p - station k in the x-z plane and y_q the edge offsets, every
    end-point distance is |r| = sqrt(|d_k|^2 + y_q^2), shared by the spanwise segment of
    station k and the chordwise segments from and to it (one square root per station and
    edge, ``inv`` holds 1/|r|). Spanwise segment (station k, y_q -> y_q+1):
    v = (y_q+1/|r_k,q+1| - y_q/|r_kq|) (d_z, 0, -d_x) / (4 pi |d_k|^2); chordwise (edge q,
    station k -> k+1, r0 = d_k - d_k+1): v = (r0 . d_k/|r_kq| - r0 . d_k+1/|r_k+1,q|)
    (y_q r0_z, d_kz d_k+1,x - d_kx d_k+1,z, -y_q r0_x) / (4 pi |r1 x r2|^2); the same
    expressions as :func:`_segment`, term by term, the same cut-offs and cores (issue 14)."""
    rows, n_q = stations.shape[0], chord.shape[1]
    for k in range(rows):
        dx, dz = px - stations[k, 0], pz - stations[k, 1]
        rho2 = dx * dx + dz * dz
        for q in range(n_q):
            ya = y0 + (q - (n_y - 1)) * strip - yc0
            n = math.sqrt(rho2 + ya * ya)
            inv[k, q] = 1.0 / n if n > 0.0 else 0.0
        # spanwise segments: |r1 x r2|^2 = strip^2 rho2, |r0|^2 = strip^2
        if rc4 > 0.0:
            den = math.sqrt(rho2 * rho2 + rc4)
            fac = _INV_FOUR_PI / den if den > 0.0 else 0.0
        else:
            fac = _INV_FOUR_PI / rho2 if rho2 > (_EPS_REL * _EPS_REL) * strip * strip else 0.0
        for q in range(n_q - 1):
            ya = y0 + (q - (n_y - 1)) * strip - yc0
            if inv[k, q] == 0.0 or inv[k, q + 1] == 0.0:
                f = 0.0
            else:
                f = fac * ((ya + strip) * inv[k, q + 1] - ya * inv[k, q])
            span[k, q, 0] = f * dz
            span[k, q, 1] = 0.0
            span[k, q, 2] = -f * dx
    for k in range(rows - 1):
        dxa, dza = px - stations[k, 0], pz - stations[k, 1]
        dxb, dzb = px - stations[k + 1, 0], pz - stations[k + 1, 1]
        r0x, r0z = dxa - dxb, dza - dzb
        l2 = r0x * r0x + r0z * r0z
        cross_y = dza * dxb - dxa * dzb
        pa = r0x * dxa + r0z * dza
        pb = r0x * dxb + r0z * dzb
        for q in range(n_q):
            ya = y0 + (q - (n_y - 1)) * strip - yc0
            c2 = ya * ya * l2 + cross_y * cross_y
            f = 0.0
            if l2 > 0.0 and inv[k, q] > 0.0 and inv[k + 1, q] > 0.0:
                if rc4 > 0.0:
                    den = math.sqrt(c2 * c2 + rc4 * l2 * l2)
                    if den > 0.0:
                        f = _INV_FOUR_PI * (pa * inv[k, q] - pb * inv[k + 1, q]) / den
                elif c2 > (_EPS_REL * _EPS_REL) * l2 * l2:
                    f = _INV_FOUR_PI * (pa * inv[k, q] - pb * inv[k + 1, q]) / c2
            chord[k, q, 0] = f * ya * r0z
            chord[k, q, 1] = f * cross_y
            chord[k, q, 2] = -f * ya * r0x
    if semi_infinite:
        k = rows - 1
        for q in range(n_q):
            ya = y0 + (q - (n_y - 1)) * strip - yc0
            _semi_infinite_x(px, 0.0, pz, stations[k, 0], ya, stations[k, 1], rc4, tmp)
            chord[k, q, 0] = tmp[0]
            chord[k, q, 1] = tmp[1]
            chord[k, q, 2] = tmp[2]


@numba.njit(cache=True, inline="always")
def _ring(span, chord, k, q, d, rows):
    """Ring (k, virtual strip q), component d, from the offset tables."""
    v = span[k, q, d] + chord[k, q + 1, d] - chord[k, q, d]
    if k + 1 < rows:
        v -= span[k + 1, q, d]
    return v


@numba.njit(cache=True, nogil=True)
def _uniform_velocities(stations, y0, strip, points, yc0, n_y, semi_infinite, rc4, out):
    rows, strips = stations.shape[0], out.shape[2]
    span = np.empty((rows, strips + n_y - 1, 3))
    chord = np.empty((rows, strips + n_y, 3))
    tmp = np.empty(3)
    inv = np.empty((rows, strips + n_y))
    for kp in range(points.shape[0]):
        _offset_tables(points[kp, 0], points[kp, 1], stations, y0, strip, yc0, n_y,
                       semi_infinite, rc4, span, chord, tmp, inv)
        for h in range(n_y):
            for k in range(out.shape[1]):
                for j in range(strips):
                    q = j - h + n_y - 1  # strip j seen from point h = virtual strip q from 0
                    for d in range(3):
                        out[kp * n_y + h, k, j, d] = _ring(span, chord, k, q, d, rows)


@numba.njit(cache=True, nogil=True)
def _uniform_induced(stations, y0, strip, points, yc0, n_y, semi_infinite, rc4, gamma, out):
    """out[p] = sum_kj gamma[k, j] v_kj(p), (P, 3)."""
    rows, strips = stations.shape[0], gamma.shape[1]
    n_rings = gamma.shape[0]
    span = np.empty((rows, strips + n_y - 1, 3))
    chord = np.empty((rows, strips + n_y, 3))
    ring = np.empty((n_rings, strips + n_y - 1, 3))
    tmp = np.empty(3)
    inv = np.empty((rows, strips + n_y))
    for kp in range(points.shape[0]):
        _offset_tables(points[kp, 0], points[kp, 1], stations, y0, strip, yc0, n_y,
                       semi_infinite, rc4, span, chord, tmp, inv)
        _ring_table(span, chord, rows, ring)
        for h in range(n_y):
            ax = 0.0
            ay = 0.0
            az = 0.0
            for k in range(n_rings):
                for j in range(strips):
                    q = j - h + n_y - 1
                    g = gamma[k, j]
                    ax += g * ring[k, q, 0]
                    ay += g * ring[k, q, 1]
                    az += g * ring[k, q, 2]
            out[kp * n_y + h, 0] = ax
            out[kp * n_y + h, 1] = ay
            out[kp * n_y + h, 2] = az


@numba.njit(cache=True, inline="always")
def _ring_table(span, chord, rows, ring):
    """ring[k, q] = ring (k, virtual strip q) from the offset tables, every ring once."""
    for k in range(ring.shape[0]):
        for q in range(ring.shape[1]):
            for d in range(3):
                ring[k, q, d] = _ring(span, chord, k, q, d, rows)


@numba.njit(cache=True, nogil=True)
def _uniform_normal(stations, y0, strip, points, yc0, n_y, rc4, normals, fold, out):
    """out[p, k, fold[j]] += n_p . v_kj(p), (P, rings, unknowns), closed rings."""
    rows, strips = stations.shape[0], fold.shape[0]
    span = np.empty((rows, strips + n_y - 1, 3))
    chord = np.empty((rows, strips + n_y, 3))
    tmp = np.empty(3)
    inv = np.empty((rows, strips + n_y))
    ring = np.empty((rows - 1, strips + n_y - 1, 3))
    out[:] = 0.0
    for kp in range(points.shape[0]):
        _offset_tables(points[kp, 0], points[kp, 1], stations, y0, strip, yc0, n_y,
                       False, rc4, span, chord, tmp, inv)
        _ring_table(span, chord, rows, ring)
        for h in range(n_y):
            p = kp * n_y + h
            nx, ny, nz = normals[p, 0], normals[p, 1], normals[p, 2]
            for k in range(rows - 1):
                for j in range(strips):
                    q = j - h + n_y - 1
                    out[p, k, fold[j]] += (nx * ring[k, q, 0] + ny * ring[k, q, 1]
                                           + nz * ring[k, q, 2])


def _uniform_args(stations, y_edges, points, n_points_y, semi_infinite):
    st = np.ascontiguousarray(stations, dtype=np.float64)
    ye = np.asarray(y_edges, dtype=np.float64)
    pts = np.ascontiguousarray(points, dtype=np.float64)
    strips = ye.size - 1
    if st.ndim != 2 or st.shape[1] != 2 or st.shape[0] < (1 if semi_infinite else 2) or strips < 1:
        raise ValueError(f"stations: must have shape (R, 2) (got {st.shape})")
    strip = (ye[-1] - ye[0]) / strips
    if float(np.max(np.abs(np.diff(ye) - strip))) > 1e-12 * abs(strip):
        raise ValueError("y_edges: must be equally spaced")
    if not 1 <= n_points_y <= strips:
        raise ValueError(f"n_points_y: must be in 1..{strips} (got {n_points_y})")
    return st, float(ye[0]), float(strip), pts, float(ye[0] + 0.5 * strip), int(n_points_y)


def ring_induced_uniform(stations, y_edges, points, n_points_y, gamma, *,
                         semi_infinite: bool = False, core: float = 0.0) -> NDArray[np.float64]:
    """Velocity ``sum_kj gamma[k, j] v_kj`` induced by a spanwise-uniform grid of strengths
    ``gamma`` (rings, E - 1) at the points of :func:`ring_velocities_uniform`, shape (P, 3)."""
    args = _uniform_args(stations, y_edges, points, n_points_y, semi_infinite)
    g = np.ascontiguousarray(gamma, dtype=np.float64)
    rings = args[0].shape[0] if semi_infinite else args[0].shape[0] - 1
    if g.shape != (rings, np.asarray(y_edges).size - 1):
        raise ValueError(f"gamma: must have shape ({rings}, E - 1) (got {g.shape})")
    out = np.empty((args[3].shape[0] * args[5], 3))
    _uniform_induced(*args, bool(semi_infinite), float(core) ** 4, g, out)
    return out


def ring_normal_influence_uniform(stations, y_edges, points, n_points_y, normals, fold,
                                  unknowns: int) -> NDArray[np.float64]:
    """Normal velocity ``n_p . v_kj`` of the closed rings of a spanwise-uniform grid, summed
    over the strips j of each unknown ``fold[j]``: shape (P, rings, unknowns)."""
    args = _uniform_args(stations, y_edges, points, n_points_y, False)
    nrm = np.ascontiguousarray(normals, dtype=np.float64)
    fl = np.ascontiguousarray(fold, dtype=np.int64)
    out = np.empty((args[3].shape[0] * args[5], args[0].shape[0] - 1, int(unknowns)))
    _uniform_normal(*args, 0.0, nrm, fl, out)
    return out


class UniformGrid:
    """The spanwise edges and field-point strips of :func:`ring_induced_uniform` and
    :func:`ring_normal_influence_uniform`, checked once: the same kernels without the
    per-call argument checks (~50 us a call, a fifth of a 60 x 5 lattice step's kernel
    time once the kernels were fast; issue 14). The caller passes contiguous float64 arrays
    of the documented shapes.
    """

    def __init__(self, y_edges: NDArray[np.float64], n_points_y: int) -> None:
        probe = np.zeros((2, 2))
        _, self.y0, self.strip, _, self.yc0, self.n_y = _uniform_args(
            probe, y_edges, probe, n_points_y, False)
        self.strips = int(np.asarray(y_edges).size - 1)

    def induced(self, stations: NDArray[np.float64], points: NDArray[np.float64],
                gamma: NDArray[np.float64], *, semi_infinite: bool = False,
                core: float = 0.0) -> NDArray[np.float64]:
        """As :func:`ring_induced_uniform`, shape (len(points) * n_points_y, 3)."""
        out = np.empty((points.shape[0] * self.n_y, 3))
        _uniform_induced(stations, self.y0, self.strip, points, self.yc0, self.n_y,
                         semi_infinite, core**4, gamma, out)
        return out

    def normal_influence(self, stations: NDArray[np.float64], points: NDArray[np.float64],
                         normals: NDArray[np.float64], fold: NDArray[np.int64],
                         unknowns: int) -> NDArray[np.float64]:
        """As :func:`ring_normal_influence_uniform`, shape (P, rings, unknowns)."""
        out = np.empty((points.shape[0] * self.n_y, stations.shape[0] - 1, unknowns))
        _uniform_normal(stations, self.y0, self.strip, points, self.yc0, self.n_y, 0.0,
                        normals, fold, out)
        return out


def ring_velocities_uniform(
    stations: NDArray[np.float64],
    y_edges: NDArray[np.float64],
    points: NDArray[np.float64],
    n_points_y: int,
    *,
    semi_infinite: bool = False,
    core: float = 0.0,
) -> NDArray[np.float64]:
    """:func:`ring_velocities` of a spanwise-uniform grid at the centres of its first strips.

    The grid's corners are ``(stations[k, 0], y_edges[e], stations[k, 1])`` with equally
    spaced ``y_edges``; the field points are ``(points[i, 0], yc_h, points[i, 1])`` at the
    centres ``yc_h`` of strips ``h = 0 .. n_points_y - 1``, chord-major (point ``i * n_y + h``).
    A segment's velocity then depends on the strip offset only, so each offset is evaluated
    once per chordwise point: ``(E + n_y - 1)`` segments a station instead of ``n_y (2 E - 1)``
    (the 60 x 5 lattice at its 3 half-span points: 2.2 times fewer; issue 14). Equal to
    :func:`ring_velocities` on the same points to round-off.

    Returns
    -------
    ndarray, shape (len(points) * n_points_y, n_rings, E - 1, 3)
    """
    args = _uniform_args(stations, y_edges, points, n_points_y, semi_infinite)
    st, strips = args[0], np.asarray(y_edges).size - 1
    rings = st.shape[0] if semi_infinite else st.shape[0] - 1
    out = np.empty((args[3].shape[0] * n_points_y, rings, strips, 3))
    _uniform_velocities(*args, bool(semi_infinite), float(core) ** 4, out)
    return out


@numba.njit(cache=True, nogil=True)
def _weighted_fold(v, weights, fold, out):
    out[:] = 0.0
    for p in range(v.shape[0]):
        for k in range(v.shape[1]):
            wk = weights[k]
            for j in range(v.shape[2]):
                u = fold[j]
                for d in range(3):
                    out[p, d, u] += wk * v[p, k, j, d]


def weighted_fold(v: NDArray[np.float64], weights: NDArray[np.float64],
                  fold: NDArray[np.int64], unknowns: int) -> NDArray[np.float64]:
    """``out[p, d, fold[j]] += weights[k] v[p, k, j, d]``: ring velocities (P, K, m, 3) of
    :func:`ring_velocities_uniform` weighted over the rings and summed over the strips of
    each unknown, shape (P, 3, unknowns)."""
    out = np.empty((v.shape[0], 3, int(unknowns)))
    _weighted_fold(np.ascontiguousarray(v, dtype=np.float64),
                   np.ascontiguousarray(weights, dtype=np.float64),
                   np.ascontiguousarray(fold, dtype=np.int64), out)
    return out
