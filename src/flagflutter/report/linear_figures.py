"""The report's figures of the linear analyses (the stages of :mod:`.linear_stages`).

The in-vacuo modes, the lattice, flutter (paper Figs. 4 and 5, the flutter mode), the lattice
convergence of U_f and the 2D theory; each function returns the figure's file stem.
"""

from __future__ import annotations

import numpy as np

from flagflutter.report.figure_tools import PAPER_STYLE, new_figure, ref_value, save_figure


def fig_modes(data, nums, refs, out):
    ds = data["modes"]
    fig, ax = new_figure(6.5, 4.0)
    ax = ax[0, 0]
    for i, m in enumerate(ds["mode"].values):
        f = float(ds["frequency"].values[i])
        ax.plot(ds["x"], ds["shape"].values[i], label=f"mode {m}: {f:.2f} Hz", color=f"C{i}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("x / L from the clamp (nondimensional)")
    ax.set_ylabel(r"mode shape $\phi_i$ (nondimensional, $\int\phi^2 = 1$)")
    ax.set_title("In-vacuo bending modes of the panel")
    ax.legend()
    return save_figure(fig, out, "modes")


def fig_lattice(data, nums, refs, out):
    ds = data["lattice"]
    a = ds.attrs
    xv, xc = ds["x_vortex"].values, ds["x_collocation"].values
    ye, yc = ds["y_edge"].values, ds["y_centre"].values
    chord, l0, dx = float(a["chord_m"]), float(a["support_length_m"]), float(a["dx_m"])
    nb = int(a["chordwise"])
    two_d = bool(int(a["two_dimensional"]))
    x_end = xv[-1] + 0.75 * dx
    fig, axes = new_figure(9.0, 5.2, 2, 1, gridspec_kw={"height_ratios": [1, 1.4]})
    for k, ax in enumerate(axes[:, 0]):
        y0, y1 = ye[0], ye[-1]
        ax.fill_between([0, l0], y0, y1, color="0.75", label="rigid support")
        ax.fill_between([l0, chord], y0, y1, color="#cfe3f5", label="elastic panel")
        ax.fill_between([chord, x_end], y0, y1, color="#fbeee0", label="wake")
        for y in ye:
            ax.plot([0, x_end], [y, y], color="0.5", lw=0.4)
        for j in range(len(yc)):
            lo, hi = ye[j], ye[j + 1]
            ax.plot(np.vstack([xv[:nb], xv[:nb]]), np.vstack([np.full(nb, lo), np.full(nb, hi)]),
                    color="C0", lw=0.6)
            ax.plot(np.vstack([xv[nb:], xv[nb:]]),
                    np.vstack([np.full(len(xv) - nb, lo), np.full(len(xv) - nb, hi)]),
                    color="C1", lw=0.4)
            ax.plot(xc, np.full(nb, yc[j]), ".", color="C3", ms=2.5)
        ax.axvline(l0, color="k", lw=1.5)
        ax.set_ylabel("y (m)")
        if k == 0:
            ax.set_xlim(-0.01, x_end + 0.01)
            ax.set_title(
                f"Vortex lattice: {nb} x {int(a['spanwise'])} on support + panel, "
                f"{int(a['wake_rows'])} wake rows, dx = {1000 * dx:.2f} mm"
                + (" (infinite span)" if two_d else "")
            )
            ax.legend(loc="upper right", fontsize=8, ncols=3)
        else:
            ax.set_xlim(l0 - 6 * dx, l0 + 10 * dx)
            ax.set_title("close-up at the clamp: bound vortices (blue lines, quarter chord), "
                         "collocation points (red dots, three-quarter chord), clamp (black)",
                         fontsize=9)
        ax.set_xlabel("x (m) from the support's leading edge, flow to the right")
    return save_figure(fig, out, "lattice")



def fig_damping(data, nums, refs, out):
    fig, axes = new_figure(11.0, 4.5, 1, 2)
    styles = {"full": dict(ls="-", lw=1.5), "rom": dict(ls="--", lw=1.2)}
    label = {"full": "full model", "rom": f"ROM Ra = {int(ref_value(refs, 'rom_modes') or 11)}"}
    for aero in ("full", "rom"):
        ds = data[f"flutter_{aero}"]
        u = ds["speed"].values
        for b in range(ds.sizes["branch"]):
            c = f"C{b}"
            axes[0, 0].plot(u, ds["damping"].values[:, b], color=c, **styles[aero],
                            label=f"{label[aero]}, branch {b + 1}")
            axes[0, 1].plot(ds["damping"].values[:, b], ds["frequency"].values[:, b], color=c,
                            **styles[aero], marker="o" if aero == "full" else ".", ms=2.5)
        uf = nums.get(f"flutter_{aero}_speed_m_s")
        ff = nums.get(f"flutter_{aero}_frequency_hz")
        if uf is not None:
            mk = "o" if aero == "full" else "s"
            axes[0, 0].plot([uf], [0], mk, mfc="none", mec="k", ms=8,
                            label=f"U_f {label[aero]}: {uf:.2f} m/s")
            axes[0, 1].plot([0], [ff], mk, mfc="none", mec="k", ms=8)
    up, fp = ref_value(refs, "flutter_speed_m_s"), ref_value(refs, "flutter_frequency_hz")
    axes[0, 0].plot([up], [0], "*", color="k", ms=10, label=f"paper U_f = {up} m/s")
    axes[0, 1].plot([0], [fp], "*", color="k", ms=10, label=f"paper f_f = {fp} Hz")
    axes[0, 0].axhline(0, color="k", lw=0.7)
    axes[0, 1].axvline(0, color="k", lw=0.7)
    axes[0, 0].set_xlabel("flow speed U (m/s)")
    axes[0, 0].set_ylabel("damping Re(s) (1/s)")
    lo = min(float(np.nanmin(data["flutter_full"]["damping"].values)), -1.0)
    axes[0, 0].set_ylim(max(lo, -40.0), 15.0)
    axes[0, 0].set_title("Fig. 4(a): real part of the eigenvalues")
    axes[0, 0].legend(fontsize=7, ncols=2)
    axes[0, 1].set_xlabel("damping Re(s) (1/s)")
    axes[0, 1].set_ylabel("frequency Im(s) / 2 pi (Hz)")
    axes[0, 1].set_xlim(max(lo, -40.0), 15.0)
    axes[0, 1].set_title("Fig. 4(b): root locus (solid full, dashed ROM)")
    axes[0, 1].legend(fontsize=8)
    return save_figure(fig, out, "fig04_eigenvalues")


def fig_nx(data, nums, refs, out):
    ds = data["flutter_nx"]
    fig, axes = new_figure(10.0, 4.0, 1, 2)
    nx = ds["nx"].values
    for var, ax, unit, ref in (("speed", axes[0, 0], "m/s", "flutter_speed_m_s"),
                               ("frequency", axes[0, 1], "Hz", "flutter_frequency_hz")):
        ax.plot(nx, ds[f"flutter_{var}_full"], "o-", label="full model")
        if np.any(np.isfinite(ds[f"flutter_{var}_rom"].values)):
            ax.plot(nx, ds[f"flutter_{var}_rom"], "s--", label="ROM Ra = 11")
        r = ref_value(refs, ref)
        ax.axhline(r, **PAPER_STYLE, label=f"paper (n_x = 3): {r} {unit}")
        ax.set_xlabel("number of structural modes n_x")
        ax.set_ylabel(f"flutter {var} ({unit})")
        ax.set_xticks(nx)
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Fig. 5(a): flutter speed against n_x")
    axes[0, 1].set_title("Fig. 5(b): flutter frequency against n_x")
    return save_figure(fig, out, "fig05_modes_convergence")


def fig_flutter_mode(data, nums, refs, out):
    ds = data["flutter_full"]
    fig, axes = new_figure(10.5, 4.0, 1, 2, gridspec_kw={"width_ratios": [2, 1]})
    x = ds["x"].values
    w = ds["mode_shape_real"].values + 1j * ds["mode_shape_imag"].values
    ax = axes[0, 0]
    for k, ph in enumerate(np.linspace(0, 2 * np.pi, 8, endpoint=False)):
        ax.plot(x, np.real(w * np.exp(1j * ph)), color="C0", alpha=0.25 + 0.09 * k, lw=1)
    ax.plot(x, np.abs(w), "k-", lw=1.5, label="envelope |w| / |w(L)|")
    ax.plot(x, -np.abs(w), "k-", lw=1.5)
    ax.set_xlabel("x / L from the clamp (nondimensional)")
    ax.set_ylabel("w / w(L) at 8 phases of a cycle (nondimensional)")
    uf = nums.get("flutter_full_speed_m_s")
    ax.set_title(f"Flutter mode, full model, U_f = {uf:.2f} m/s")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    modes = np.arange(1, ds.sizes["mode"] + 1)
    width = 0.38
    for k, aero in enumerate(("full", "rom")):
        p = data[f"flutter_{aero}"]["mode_participation"].values
        ax.bar(modes + (k - 0.5) * width, p, width, label=aero)
    ax.set_xticks(modes)
    ax.set(xlabel="cantilever mode", ylabel="participation |q_i| / ||q|| (nondimensional)",
           title="modal participation")
    ax.legend(fontsize=8)
    return save_figure(fig, out, "flutter_mode")


def fig_convergence(data, nums, refs, out):
    ds = data["convergence"]
    fig, axes = new_figure(10.0, 4.0, 1, 2)
    n = ds["vortices"].values
    labels = [f"{c}x{s}" for c, s in zip(ds["chordwise"].values, ds["spanwise"].values,
                                         strict=True)]
    for ax, var, unit, rich, ref in (
        (axes[0, 0], "flutter_speed", "m/s", "convergence_richardson_speed_m_s",
         "flutter_speed_m_s"),
        (axes[0, 1], "flutter_frequency", "Hz", "convergence_richardson_frequency_hz",
         "flutter_frequency_hz"),
    ):
        ax.semilogx(n, ds[var], "o-", label="full model, this run")
        for xi, yi, lab in zip(n, ds[var].values, labels, strict=True):
            ax.annotate(lab, (xi, yi), textcoords="offset points", xytext=(4, -12), fontsize=8)
        lim = nums.get(rich)
        if lim is not None:
            ax.axhline(lim, color="C2", ls="--", label=f"Richardson limit {lim:.2f} {unit}")
        r = ref_value(refs, ref)
        ax.axhline(r, **PAPER_STYLE, label=f"paper {r} {unit}")
        ax.set_xlabel("vortices (body + wake; chordwise x spanwise marked)")
        ax.set_ylabel(f"{var.replace('_', ' ')} ({unit})")
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Lattice convergence of U_f (joint refinement)")
    axes[0, 1].set_title("... and of the flutter frequency")
    return save_figure(fig, out, "lattice_convergence")


def fig_2d3d(data, nums, refs, out):
    fig, axes = new_figure(11.0, 4.2, 1, 2)
    ax = axes[0, 0]
    for name, lab, st in (("flutter_full", "3D lattice (full model)", "-"),
                          ("flutter_2d", "2D theory (infinite span)", "--")):
        ds = data[name]
        b = int(np.nanargmax(np.nanmax(ds["damping"].values, axis=0)))
        ax.plot(ds["speed"], ds["damping"].values[:, b], st, label=f"{lab}, branch {b + 1}")
    ax.axhline(0, color="k", lw=0.7)
    ax.set_ylim(-20, 15)
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("damping Re(s) of the critical branch (1/s)")
    ax.set_title("3D against 2D aerodynamics (paper lattice)")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    bars = [
        ("2D, paper lattice", nums.get("flutter_2d_speed_m_s"), "C1"),
        (f"2D, {nums.get('flutter_2d_finest_chordwise')} chordwise",
         nums.get("flutter_2d_finest_speed_m_s"), "C1"),
        ("3D, paper lattice", nums.get("flutter_full_speed_m_s"), "C0"),
        (f"3D, {nums.get('convergence_finest_chordwise')}x"
         f"{nums.get('convergence_finest_spanwise')}",
         nums.get("convergence_finest_speed_m_s"), "C0"),
        ("paper (3D)", ref_value(refs, "flutter_speed_m_s"), "0.3"),
        ("experiment,\nfirst LCO", min(ref_value(refs, "experiment_small_lco_speeds_m_s")), "0.6"),
    ]
    bars = [b for b in bars if b[1] is not None]
    ax.barh([b[0] for b in bars], [b[1] for b in bars], color=[b[2] for b in bars])
    for i, b in enumerate(bars):
        ax.text(b[1] + 0.3, i, f"{b[1]:.2f} m/s", va="center", fontsize=8)
    ax.set_xlabel("flutter (onset) speed (m/s)")
    ax.set_xlim(0, 1.25 * max(b[1] for b in bars))
    ax.invert_yaxis()
    ax.set_title("flutter speed: 2D theory, 3D lattice, paper, experiment")
    return save_figure(fig, out, "aero_2d_vs_3d")
