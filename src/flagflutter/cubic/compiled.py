"""Compiled inner loop of the time march (numba, with a pure-NumPy fallback).

The loop body is :class:`flagflutter.cubic.march.Stepper.step` written with plain arrays so
that numba can compile it (``cache=True``: compiled once per machine). Without numba the very
same Python function runs (slowly); the tests run both and compare them. Nothing here is
public: :func:`flagflutter.cubic.march.march` chooses the kernel.

Two loops live here: ``march_loop`` (the dense step of :class:`~.march.Stepper`, kept as the
reference) and ``split_loop`` (the step of :mod:`.split`, used by ``march``), the latter also
specialised per number of modes (:func:`split_loop_for`). See docs/performance.md.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import os
import sys
from pathlib import Path

import numpy as np

try:  # numba is optional at run time
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - depends on the environment
    numba = None
    HAVE_NUMBA = False

__all__ = ["HAVE_NUMBA", "march_loop_python", "march_loop", "split_loop_python", "split_loop",
           "split_loop_for"]

# status codes of the loop
OK, NEWTON_FAILED, NON_FINITE, TOO_LARGE = 0, 1, 2, 3


def _contract(mat, x, y, n):
    """out[i, k] = sum_rs mat[i*n + k, r*n + s] x_r y_s (mat is (n*n, n*n))."""
    out = np.zeros((n, n))
    for ik in range(n * n):
        acc = 0.0
        for r in range(n):
            xr = x[r]
            if xr != 0.0:
                base = r * n
                for s_ in range(n):
                    acc += mat[ik, base + s_] * xr * y[s_]
        out[ik // n, ik % n] = acc
    return out


def _residual(th, theta, h, k2, ma, mb, mt, use_k, use_m):
    """Nonlinear velocity-row terms g and d g / d theta' (see structure/cubic_terms.py)."""
    n = theta.shape[0] // 2
    qm = 0.5 * (th[n:] + theta[n:])
    vm = 0.5 * (th[:n] + theta[:n])
    g = np.zeros(n)
    jac = np.zeros((n, 2 * n))
    if use_k:
        kq = _contract(k2, qm, qm, n)  # sum_rs K_ikrs q_r q_s
        for i in range(n):
            acc = 0.0
            for k in range(n):
                acc += kq[i, k] * qm[k]
                jac[i, n + k] += 1.5 * h * kq[i, k]
            g[i] += h * acc
    if use_m:
        dv = th[:n] - theta[:n]
        dmat = _contract(mt, qm, qm, n)  # dM(q_m)
        mvv = _contract(ma, vm, vm, n)  # sum_rs M_ikrs v_r v_s
        a1 = _contract(ma, qm, dv, n)
        a2 = _contract(mb, qm, dv, n)
        mqv = _contract(mb, qm, vm, n)
        for i in range(n):
            acc = 0.0
            for k in range(n):
                acc += dmat[i, k] * dv[k] + h * mvv[i, k] * qm[k]
                jac[i, n + k] += 0.5 * (a1[i, k] + a2[i, k]) + 0.5 * h * mvv[i, k]
                jac[i, k] += dmat[i, k] + h * mqv[i, k]
            g[i] += acc
    return g, jac


def _pivot(a, c, m):
    """Partial pivoting: the row r >= c of the largest |a[r, c]| (the first of equals) and
    that modulus."""
    p = c
    big = abs(a[c, c])
    for r in range(c + 1, m):
        if abs(a[r, c]) > big:
            big = abs(a[r, c])
            p = r
    return p, big


def _solve_small(a, b):
    """Solve a x = b for a small dense a by Gaussian elimination with partial pivoting."""
    m = a.shape[0]
    a = a.copy()
    x = b.copy()
    for c in range(m):
        p, big = _pivot(a, c, m)
        if big == 0.0:
            x[:] = np.nan
            return x
        if p != c:
            for k in range(m):
                a[c, k], a[p, k] = a[p, k], a[c, k]
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, m):
            f = a[r, c] / a[c, c]
            if f != 0.0:
                for k in range(c, m):
                    a[r, k] -= f * a[c, k]
                x[r] -= f * x[c]
    for c in range(m - 1, -1, -1):
        acc = x[c]
        for k in range(c + 1, m):
            acc -= a[c, k] * x[k]
        x[c] = acc / a[c, c]
    return x


def march_loop_python(
    a, theta, steps, record_every, rec_start, out_q, out_v,
    t_a, g_a, h_a, k_a, k_t, s_mat, s_inv, h,
    k2, ma, mb, mt, use_k, use_m, tol, max_iter,
    tip, max_tip, f_vec, f_omega, f_phase, t_first, dt,
):
    """Advance ``steps`` steps; record every ``record_every``-th state from ``rec_start``.

    Returns (a, theta, rec, status, k, max_iterations): ``rec`` the next free record slot,
    ``k`` the number of steps taken, ``status`` one of OK / NEWTON_FAILED / NON_FINITE /
    TOO_LARGE. Harmonic forcing: Q_ext = f_vec cos(f_omega t + f_phase) at
    t = t_first + (k - 1/2) dt
    for step k = 1..steps (f_omega = 0 and f_vec = 0 for none).
    """
    n = theta.shape[0] // 2
    na = a.shape[0]
    nonlinear = use_k or use_m
    rec = rec_start
    max_it = 0
    forced = np.any(f_vec != 0.0)
    for k in range(1, steps + 1):
        b = k_t @ theta
        if na > 0:
            b += k_a @ a
        if forced:
            tt = t_first + (k - 0.5) * dt
            b[:n] += h * f_vec * math.cos(f_omega * tt + f_phase)
        th = s_inv @ b
        if nonlinear:
            converged = False
            it = 0
            while it < max_iter:
                it += 1
                g, jac = _residual(th, theta, h, k2, ma, mb, mt, use_k, use_m)
                r = s_mat @ th - b
                r[:n] += g
                j = s_mat.copy()
                j[:n, :] += jac
                d = _solve_small(j, r)
                th = th - d
                if not np.all(np.isfinite(th)):
                    return a, theta, rec, NON_FINITE, k, max_it
                if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(th))):
                    converged = True
                    break
            if it > max_it:
                max_it = it
            if not converged:
                return a, theta, rec, NEWTON_FAILED, k, max_it
        if na > 0:
            a = -(t_a @ a) + g_a @ th + h_a @ theta
        theta = th
        tipv = 0.0
        for i in range(n):
            tipv += tip[i] * theta[n + i]
        if not abs(tipv) <= max_tip:
            return a, theta, rec, TOO_LARGE, k, max_it
        if k % record_every == 0:
            out_q[rec, :] = theta[n:]
            out_v[rec, :] = theta[:n]
            rec += 1
    return a, theta, rec, OK, steps, max_it


if HAVE_NUMBA:
    _pivot = numba.njit(cache=True, inline="always")(_pivot)
    _contract = numba.njit(cache=True)(_contract)
    _residual = numba.njit(cache=True)(_residual)
    _solve_small = numba.njit(cache=True)(_solve_small)
    march_loop = numba.njit(cache=True)(march_loop_python)
else:  # pragma: no cover
    march_loop = march_loop_python


# ---------------------------------------------------------------------------------------------
# The split, allocation-free kernel (see flagflutter.cubic.split_step for the algebra).
#
# Every array is allocated once per call (a chunk of thousands of steps); inside the step loop
# only scalars are created. Newton's method runs on the n velocity unknowns: the displacement
# rows of the structural step are linear (S_qv v' + S_qq q' = b_q), so q' = Q_i b_q - P v' with
# P = S_qq^{-1} S_qv, Q_i = S_qq^{-1}, and the velocity rows become
#     r(v') = S_red v' + S_vq Q_i b_q - b_v + g(v', q'(v')) = 0,   S_red = S_vv - S_vq P,
# with Jacobian S_red + dg/dv' - (dg/dq') P. The stopping rule is the one of the dense loop:
# max |(dv, dq)| <= tol * max(1, max |theta'|).


def _lu_inplace(a, piv, m):
    """LU factorisation with partial pivoting in place; False if exactly singular."""
    for c in range(m):
        p, big = _pivot(a, c, m)
        piv[c] = p
        if big == 0.0:
            return False
        if p != c:
            for k in range(m):
                tmp = a[c, k]
                a[c, k] = a[p, k]
                a[p, k] = tmp
        for r in range(c + 1, m):
            f = a[r, c] / a[c, c]
            a[r, c] = f
            for k in range(c + 1, m):
                a[r, k] -= f * a[c, k]
    return True


def _lu_solve_inplace(a, piv, x, m):
    """Solve with the factors of :func:`_lu_inplace`; x holds the right-hand side on entry."""
    for c in range(m):
        p = piv[c]
        if p != c:
            tmp = x[c]
            x[c] = x[p]
            x[p] = tmp
        for r in range(c + 1, m):
            x[r] -= a[r, c] * x[c]
    for c in range(m - 1, -1, -1):
        acc = x[c]
        for k in range(c + 1, m):
            acc -= a[c, k] * x[k]
        x[c] = acc / a[c, c]


def split_loop_python(
    y, ad, theta, y_prev, ad_prev, theta_prev, g_last,
    steps, record_every, rec_start, out_q, out_v,
    d_indptr, d_indices, d_data, z_mat, z_active, w_mat, wy_indptr, wy_indices, wy_data,
    y_g, y_h, uses_old,
    k_t, s_inv, p_mat, q_inv, s_red, svq_qi,
    h, k2, ma, mb, mt, use_k, use_m, tol, max_iter,
    tip, max_tip, f_vec, f_omega, f_phase, t_first, dt, n_modes,
):
    """Advance ``steps`` split steps in place (y, ad, theta and their previous values).

    ``g_last`` (n,) holds the last converged nonlinear term g: the predictor is
    theta' = S^{-1} (b - [g_last; 0]) (g frozen over one step), which Newton then corrects.
    Returns (rec, status, k, max_iterations) like :func:`march_loop_python`; on a Newton
    failure the arrays keep the last good state, on TOO_LARGE the state that exceeded.
    ``n_modes`` = len(theta) // 2.
    """
    n = n_modes
    n2 = 2 * n
    ny = y.shape[0]
    nd = ad.shape[0]
    nonlinear = use_k or use_m
    forced = False
    for i in range(n):
        if f_vec[i] != 0.0:
            forced = True
    off_new = ny + nd if uses_old else ny
    ad_new = np.empty(nd)
    y_new = np.empty(ny)
    b = np.empty(n2)
    th = np.empty(n2)
    rv = np.empty(n)
    jr = np.empty((n, n))
    piv = np.empty(n, dtype=np.int64)
    g = np.empty(n)
    jv = np.empty((n, n))
    jq = np.empty((n, n))
    qm = np.empty(n)
    vm = np.empty(n)
    dvv = np.empty(n)
    nn = n * n
    qq = np.empty(nn)
    vv = np.empty(nn)
    qd = np.empty(nn)
    qv = np.empty(nn)
    f1 = np.empty(nn)
    f2 = np.empty(nn)
    cq = np.empty(n)
    rec = rec_start
    max_it = 0
    for k in range(1, steps + 1):
        # explicit delay states (wake convection)
        for i in range(nd):
            acc = 0.0
            for p in range(d_indptr[i], d_indptr[i + 1]):
                j = d_indices[p]
                acc += d_data[p] * (ad[j] if j < nd else y[j - nd])
            ad_new[i] = acc
        # right-hand side of the structural rows
        for i in range(n2):
            acc = 0.0
            for j in range(n2):
                acc += k_t[i, j] * theta[j]
            if z_active[i]:  # the aerodynamic force acts on the velocity rows only
                for j in range(ny):
                    acc -= z_mat[i, j] * y[j]
                if uses_old:
                    for j in range(nd):
                        acc -= z_mat[i, ny + j] * ad[j]
                for j in range(nd):
                    acc -= z_mat[i, off_new + j] * ad_new[j]
            b[i] = acc
        if forced:
            cs = h * math.cos(f_omega * (t_first + (k - 0.5) * dt) + f_phase)
            for i in range(n):
                b[i] += cs * f_vec[i]
        # predictor: linear step with the last g frozen
        for i in range(n2):
            acc = 0.0
            for j in range(n2):
                acc += s_inv[i, j] * b[j]
            if nonlinear:
                for j in range(n):
                    acc -= s_inv[i, j] * g_last[j]
            th[i] = acc
        if nonlinear:
            # c = S_vq Q_i b_q - b_v (constant over the iterations)
            for i in range(n):
                acc = -b[i]
                for j in range(n):
                    acc += svq_qi[i, j] * b[n + j]
                cq[i] = acc
            # Newton with the Jacobian of the predictor (factored once per step): the
            # first iteration is Newton's, later ones converge at the rate of the Jacobian's
            # change over the correction (tiny); the stopping rule is unchanged.
            converged = False
            it = 0
            while it < max_iter:
                it += 1
                fresh = it == 1 or it % 4 == 0
                # g(theta') and its Jacobian, written out here (structure/cubic_terms.py has
                # the same terms): helper calls with many arrays cost more than the flops.
                for i in range(n):
                    qm[i] = 0.5 * (th[n + i] + theta[n + i])
                    vm[i] = 0.5 * (th[i] + theta[i])
                    dvv[i] = th[i] - theta[i]
                    g[i] = 0.0
                for r in range(n):
                    for s_ in range(n):
                        qq[r * n + s_] = qm[r] * qm[s_]
                if fresh:
                    for i in range(n):
                        for j in range(n):
                            jv[i, j] = 0.0
                            jq[i, j] = 0.0
                if use_k:
                    for ik in range(nn):  # sum_rs K_ikrs q_r q_s
                        acc = 0.0
                        for j in range(nn):
                            acc += k2[ik, j] * qq[j]
                        f1[ik] = acc
                    for i in range(n):
                        acc = 0.0
                        for k_ in range(n):
                            acc += f1[i * n + k_] * qm[k_]
                        g[i] += h * acc
                    if fresh:
                        for i in range(n):
                            for k_ in range(n):
                                jq[i, k_] += 1.5 * h * f1[i * n + k_]
                if use_m:
                    for r in range(n):
                        for s_ in range(n):
                            vv[r * n + s_] = vm[r] * vm[s_]
                            qd[r * n + s_] = qm[r] * dvv[s_]
                            qv[r * n + s_] = qm[r] * vm[s_]
                    for ik in range(nn):
                        acc1 = 0.0  # dM(q_m)
                        acc2 = 0.0  # sum_rs M_ikrs v_r v_s
                        for j in range(nn):
                            acc1 += mt[ik, j] * qq[j]
                            acc2 += ma[ik, j] * vv[j]
                        f1[ik] = acc1
                        f2[ik] = acc2
                    for i in range(n):
                        acc = 0.0
                        for k_ in range(n):
                            acc += f1[i * n + k_] * dvv[k_] + h * f2[i * n + k_] * qm[k_]
                        g[i] += acc
                    if fresh:
                        for ik in range(nn):
                            acc3 = 0.0
                            acc5 = 0.0
                            for j in range(nn):
                                acc3 += (ma[ik, j] + mb[ik, j]) * qd[j]
                                acc5 += mb[ik, j] * qv[j]
                            i = ik // n
                            k_ = ik - i * n
                            jq[i, k_] += 0.5 * acc3 + 0.5 * h * f2[ik]
                            jv[i, k_] += f1[ik] + h * acc5
                for i in range(n):
                    acc = cq[i] + g[i]
                    for j in range(n):
                        acc += s_red[i, j] * th[j]
                    rv[i] = acc
                if fresh:
                    for i in range(n):
                        for j in range(n):
                            acc = s_red[i, j] + jv[i, j]
                            for m in range(n):
                                acc -= jq[i, m] * p_mat[m, j]
                            jr[i, j] = acc
                    if not _lu_inplace(jr, piv, n):
                        return rec, NON_FINITE, k, max_it
                _lu_solve_inplace(jr, piv, rv, n)
                big = 0.0
                for i in range(n):
                    th[i] -= rv[i]
                    if abs(rv[i]) > big:
                        big = abs(rv[i])
                for i in range(n):  # q' = Q_i b_q - P v' moves by P dv
                    dq = 0.0
                    for j in range(n):
                        dq += p_mat[i, j] * rv[j]
                    th[n + i] += dq
                    if abs(dq) > big:
                        big = abs(dq)
                size = 1.0
                finite = True
                for i in range(n2):
                    if not math.isfinite(th[i]):
                        finite = False
                    elif abs(th[i]) > size:
                        size = abs(th[i])
                if not finite:
                    return rec, NON_FINITE, k, max_it
                if big <= tol * size:
                    converged = True
                    break
            if it > max_it:
                max_it = it
            if not converged:
                return rec, NEWTON_FAILED, k, max_it
        # the stored functionals of the core states
        for i in range(ny):
            acc = 0.0
            for j in range(n2):
                acc += y_g[i, j] * th[j] + y_h[i, j] * theta[j]
            for p in range(wy_indptr[i], wy_indptr[i + 1]):  # sparse (ROM: block diagonal)
                acc += wy_data[p] * y[wy_indices[p]]
            if uses_old:
                for j in range(nd):
                    acc += w_mat[i, ny + j] * ad[j]
            for j in range(nd):
                acc += w_mat[i, off_new + j] * ad_new[j]
            y_new[i] = acc
        tipv = 0.0
        for i in range(n):
            tipv += tip[i] * th[n + i]
        # commit the step (also the one that exceeds max_tip: it is reported)
        for i in range(ny):
            y_prev[i] = y[i]
            y[i] = y_new[i]
        for i in range(nd):
            ad_prev[i] = ad[i]
            ad[i] = ad_new[i]
        for i in range(n2):
            theta_prev[i] = theta[i]
            theta[i] = th[i]
        if nonlinear:
            for i in range(n):
                g_last[i] = g[i]
        if not abs(tipv) <= max_tip:
            return rec, TOO_LARGE, k, max_it
        if k % record_every == 0:
            for i in range(n):
                out_q[rec, i] = theta[n + i]
                out_v[rec, i] = theta[i]
            rec += 1
    return rec, OK, steps, max_it


if HAVE_NUMBA:
    _lu_inplace = numba.njit(cache=True, inline="always")(_lu_inplace)
    _lu_solve_inplace = numba.njit(cache=True, inline="always")(_lu_solve_inplace)
    # Reassociation lets LLVM vectorise the long dot products (the wake rows); NaN and inf
    # semantics are kept (no "nnan"/"ninf"), so the finiteness checks still work. Results
    # differ from strict evaluation order by round-off only (tested against the Python loop).
    split_loop = numba.njit(cache=True, fastmath={"reassoc", "contract", "nsz", "arcp"})(
        split_loop_python)
else:  # pragma: no cover
    split_loop = split_loop_python


# ---------------------------------------------------------------------------------------------
# The split loop specialised for the number of modes.
#
# With n known at compile time LLVM unrolls the many 3-long loops of the Newton iteration:
# a third faster per step (ROM, n = 3). numba caches compiled code per source *file*, so the
# specialised source (split_loop_python with ``n = n_modes`` replaced by the constant) is
# written once to a cache folder and imported from there; any failure falls back to the
# generic compiled loop. The folder is $FLAGFLUTTER_CACHE_DIR, else $XDG_CACHE_HOME/flagflutter,
# else ~/.cache/flagflutter; the file name carries a hash of the source, so an edited kernel
# never picks up an old file.

_SPECIALISED: dict[int, object] = {}


def _cache_dir() -> Path:
    env = os.environ.get("FLAGFLUTTER_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "flagflutter"


def _specialised_source(n: int) -> str:
    body = inspect.getsource(split_loop_python)
    if "    n = n_modes\n" not in body:  # pragma: no cover - guards an edit of the loop
        raise RuntimeError("split_loop_python: 'n = n_modes' not found")
    body = body.replace("    n = n_modes\n", f"    n = {int(n)}  # specialised\n", 1)
    return (
        f"# generated by flagflutter.cubic.compiled for n_modes = {n}; do not edit\n"
        "import math\n\nimport numba\nimport numpy as np\n\n"
        "from flagflutter.cubic.compiled import (NEWTON_FAILED, NON_FINITE, OK, TOO_LARGE,\n"
        "                                          _lu_inplace, _lu_solve_inplace)\n\n\n"
        + body
        + '\n\nsplit_loop = numba.njit(cache=True, fastmath={"reassoc", "contract", "nsz", '
        '"arcp"})(split_loop_python)\n'
    )


def split_loop_for(n: int):
    """The compiled split loop for ``n`` modes (specialised if possible, else generic).

    Without numba this is :func:`split_loop_python`.
    """
    if not HAVE_NUMBA:  # pragma: no cover - depends on the environment
        return split_loop_python
    n = int(n)
    if n in _SPECIALISED:
        return _SPECIALISED[n]
    loop = split_loop
    try:
        src = _specialised_source(n)
        tag = hashlib.sha1(src.encode()).hexdigest()[:12]
        folder = _cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"split_loop_n{n}_{tag}.py"
        if not path.exists():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(src)
            os.replace(tmp, path)
        name = f"_flagflutter_split_n{n}_{tag}"
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod  # numba's cache re-imports the module by name
        spec.loader.exec_module(mod)
        loop = mod.split_loop
    except (OSError, ImportError, SyntaxError, RuntimeError):  # pragma: no cover
        loop = split_loop
    _SPECIALISED[n] = loop
    return loop
