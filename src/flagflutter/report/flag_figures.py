"""The figures of the report's bare-flag section (:mod:`.flag_stages`), from the run's data only.

* ``flag_thresholds`` -- U*_c(M*) and omega*_c(M*) on a log M* axis: infinite span and the case's
  aspect ratio, every lattice of the refinement (the coarse ones faded, labelled with their
  lattice), the 2D Richardson values, the finest lattice's points marked by branch number, the
  case's own M* marked;
* ``flag_lco`` -- the 2D limit cycles of the sweep: r.m.s. trailing-edge w/L and omega* against
  U*, up (filled) and down (open), with the linear U*_c and omega*_c of the same lattice.

Both return None (nothing drawn) when the run had no flag stage.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

from flagflutter.report.figure_tools import new_figure, save_figure

__all__ = ["fig_flag_lco", "fig_flag_thresholds"]

_SPAN_COLOR = {"flag_thresholds_2d": "C0", "flag_thresholds_3d": "C3"}
_MARKERS = "os^Dv<>p"


def fig_flag_thresholds(data: dict[str, Any], nums: dict[str, Any], refs: dict[str, Any],
                        out: Path) -> str | None:
    """U*_c and omega*_c against M* (log), 2D and at the case's H*."""
    if "flag_thresholds_2d" not in data:
        return None
    fig, axes = new_figure(7.5, 7.0, rows=2, sharex=True)
    ax_u, ax_w = axes[0, 0], axes[1, 0]
    for name in ("flag_thresholds_2d", "flag_thresholds_3d"):
        ds = data.get(name)
        if ds is None:
            continue
        h = float(ds.attrs.get("aspect_ratio", -1.0))
        span = "infinite span" if h < 0 else f"H* = {h:g}"
        color = _SPAN_COLOR[name]
        m = ds["mass_ratio"].values
        labels = [str(x) for x in ds["lattice"].values]
        for k, lab in enumerate(labels):
            last = k == len(labels) - 1
            alpha = 1.0 if last else 0.25 + 0.5 * k / max(1, len(labels) - 1)
            ax_u.plot(m, ds["ustar_c"].values[:, k], "-", color=color, alpha=alpha,
                      lw=1.6 if last else 0.9, label=f"{span}, {lab}")
            ax_w.plot(m, ds["omega_star_c"].values[:, k], "-", color=color, alpha=alpha,
                      lw=1.6 if last else 0.9)
        rich = ds["richardson_ustar_c"].values
        if np.isfinite(rich).any():
            ax_u.plot(m, rich, "--", color=color, lw=1.0, label=f"{span}, Richardson")
        branch = ds["branch"].values
        fine_u, fine_w = ds["ustar_c"].values[:, -1], ds["omega_star_c"].values[:, -1]
        for b in sorted(set(int(x) for x in branch)):
            sel = branch == b
            mk = "o" if b < 1 else _MARKERS[(b - 1) % len(_MARKERS)]
            lab = None if b < 1 else f"{span}, branch {b}"
            ax_u.plot(m[sel], fine_u[sel], mk, color=color, ms=5, mfc="none", label=lab)
            ax_w.plot(m[sel], fine_w[sel], mk, color=color, ms=5, mfc="none")
    own = nums.get("flag_2d_own_mass_ratio")
    if own is not None:
        for ax in (ax_u, ax_w):
            ax.axvline(own, color="k", ls=":", lw=1.0)
        ax_u.annotate(f"this case, M* = {own:.3g}", (own, 0.97), xycoords=("data", "axes fraction"),
                      rotation=90, va="top", ha="right", fontsize=8)
    ax_u.set_xscale("log")
    ax_u.set_yscale("log")
    ax_u.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    ax_u.yaxis.set_major_formatter(ScalarFormatter())
    ax_u.yaxis.set_minor_formatter(NullFormatter())
    ax_u.set_ylabel("critical reduced velocity U*_c (nondimensional)")
    ax_w.set_ylabel("omega*_c = omega_c tau (nondimensional)")
    ax_w.set_xlabel("mass ratio M* = rho_f L / (rho_m h) (nondimensional)")
    ax_u.legend(fontsize=7, ncol=2)
    return save_figure(fig, out, "flag_thresholds")


def fig_flag_lco(data: dict[str, Any], nums: dict[str, Any], refs: dict[str, Any],
                 out: Path) -> str | None:
    """Amplitude and frequency of the 2D flag's limit cycles against U*, up and down."""
    ds = data.get("flag_lco")
    if ds is None:
        return None
    fig, axes = new_figure(7.0, 6.0, rows=2, sharex=True)
    ax_a, ax_f = axes[0, 0], axes[1, 0]
    u = ds["ustar"].values
    leg = np.array([str(x) for x in ds["direction"].values])
    settled = np.array([str(x) in ("lco", "decay") for x in ds["outcome"].values])
    for d, mk, fill in (("up", "^", None), ("down", "v", "none")):
        for ok, alpha in ((True, 1.0), (False, 0.35)):
            sel = (leg == d) & (settled == ok)
            if not sel.any():
                continue
            lab = f"{d}{'' if ok else ' (not settled)'}"
            ax_a.plot(u[sel], ds["rms"].values[sel], mk, color="C0", mfc=fill, alpha=alpha,
                      ms=7, label=lab)
            ax_f.plot(u[sel], ds["omega_star"].values[sel], mk, color="C1", mfc=fill,
                      alpha=alpha, ms=7)
    uc, wc = ds.attrs.get("ustar_c"), ds.attrs.get("omega_star_c")
    if uc is not None:
        for ax in (ax_a, ax_f):
            ax.axvline(float(uc), color="k", ls=":", lw=1.0)
        ax_a.annotate(f"linear U*_c = {float(uc):.3f}", (float(uc), 0.95),
                      xycoords=("data", "axes fraction"), rotation=90, va="top", ha="right",
                      fontsize=8)
    if wc is not None:
        ax_f.axhline(float(wc), color="k", ls="--", lw=0.8, label="linear omega*_c")
        ax_f.legend(fontsize=8)
    ax_a.set_ylabel("r.m.s. trailing-edge w/L (nondimensional)")
    ax_a.set_ylim(bottom=0)
    ax_f.set_ylabel("omega* = 2 pi f tau (nondimensional)")
    ax_f.set_xlabel("reduced velocity U* = U L sqrt(rho_m h / D) (nondimensional)")
    ax_a.legend(fontsize=8)
    return save_figure(fig, out, "flag_lco")
