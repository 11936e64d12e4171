"""Figures of the report (matplotlib, Agg backend), each as PNG and SVG.

Every function takes the run's datasets (``data``: name -> xarray.Dataset), its headline numbers
(``nums``), the reference values (``refs``) and the output folder, draws one figure from the
run's own data (reference values only as marks) and returns the file stem. Axes carry units;
``w/L`` and ratios are nondimensional and labelled so.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["FIGURES", "draw_all"]

VARIANT_COLOR = {"full": "C0", "stiffness": "C1", "none": "C2", "inertia": "C3"}
VARIANT_LABEL = {
    "full": "stiffness + inertia",
    "stiffness": "stiffness only",
    "inertia": "inertia only",
    "none": "linear",
}
PAPER_STYLE = dict(color="k", ls=":", lw=1.2)
MAX_POINTS = 8000


def _figure(w: float = 7.0, h: float = 4.2, rows: int = 1, cols: int = 1, **kw):
    fig = Figure(figsize=(w, h), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kw)
    return fig, axes


def _save(fig, out: Path, name: str) -> str:
    out.mkdir(parents=True, exist_ok=True)
    for ax in fig.axes:
        ax.grid(True, alpha=0.3)
    fig.draw_without_rendering()  # constrained layout once, then freeze it for both files
    fig.set_layout_engine("none")
    fig.savefig(out / f"{name}.png", dpi=110)
    fig.savefig(out / f"{name}.svg")
    return name


def _thin(t, *ys):
    step = max(1, int(math.ceil(len(t) / MAX_POINTS)))
    return (np.asarray(t)[::step],) + tuple(np.asarray(y)[::step] for y in ys)


def _ref(refs, name):
    r = refs.get(name)
    return None if r is None else r.value


def _get(nums, key):
    v = nums.get(key)
    return None if v is None else v


# ---------------------------------------------------------------------------------------------


def fig_modes(data, nums, refs, out):
    ds = data["modes"]
    fig, ax = _figure(6.5, 4.0)
    ax = ax[0, 0]
    for i, m in enumerate(ds["mode"].values):
        f = float(ds["frequency"].values[i])
        ax.plot(ds["x"], ds["shape"].values[i], label=f"mode {m}: {f:.2f} Hz", color=f"C{i}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("x / L from the clamp (nondimensional)")
    ax.set_ylabel(r"mode shape $\phi_i$ (nondimensional, $\int\phi^2 = 1$)")
    ax.set_title("In-vacuo bending modes of the panel")
    ax.legend()
    return _save(fig, out, "modes")


def fig_lattice(data, nums, refs, out):
    ds = data["lattice"]
    a = ds.attrs
    xv, xc = ds["x_vortex"].values, ds["x_collocation"].values
    ye, yc = ds["y_edge"].values, ds["y_centre"].values
    chord, l0, dx = float(a["chord_m"]), float(a["support_length_m"]), float(a["dx_m"])
    nb = int(a["chordwise"])
    two_d = bool(int(a["two_dimensional"]))
    x_end = xv[-1] + 0.75 * dx
    fig, axes = _figure(9.0, 5.2, 2, 1, gridspec_kw={"height_ratios": [1, 1.4]})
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
    return _save(fig, out, "lattice")


def fig_forced(data, nums, refs, out):
    fig, ax = _figure(7.5, 4.5)
    ax = ax[0, 0]
    for v in ("full", "stiffness", "none", "inertia"):
        ds = data.get(f"forced_{v}")
        if ds is None:
            continue
        ax.plot(ds["frequency"], ds["tip_amplitude"], "-", color=VARIANT_COLOR[v],
                label=VARIANT_LABEL[v], lw=1.4, marker="." if ds.sizes["frequency"] < 40 else None)
        p = _ref(refs, f"forced_peak_{v}_hz")
        if p is not None:
            ax.axvline(p, color=VARIANT_COLOR[v], ls=":", lw=1.0)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("trailing-edge amplitude w/L (nondimensional, half peak-to-peak)")
    ax.set_title("Fig. 3(a): forced response in vacuo (dotted: the paper's peak frequencies)")
    ax.legend()
    return _save(fig, out, "fig03a_forced_response")


def fig_forced_history(data, nums, refs, out):
    ds = data.get("forced_full")
    fig, ax = _figure(9.0, 3.8)
    ax = ax[0, 0]
    lo = float(_ref(refs, "forced_history_start_hz") or ds["frequency"].values[0])
    hi = float(_ref(refs, "forced_history_stop_hz") or ds["frequency"].values[-1])
    f = ds["history_frequency"].values
    sel = (f >= lo - 1e-9) & (f <= hi + 1e-9)
    if not np.any(sel):
        sel = np.ones_like(f, dtype=bool)
    t = ds["time"].values[sel]
    t = t - t[0]
    y = ds["history_tip"].values[sel]
    tt, yy = _thin(t, y)
    ax.plot(tt, yy, color=VARIANT_COLOR["full"], lw=0.5, rasterized=True)
    fs = f[sel]
    ax.set_xlabel("time of the measured windows laid end to end (s)")
    ax.set_ylabel("trailing-edge w/L (nondimensional)")
    measure = float(ds.attrs.get("measure_s", 1.0))
    freqs = np.unique(fs)
    step = float(np.median(np.diff(freqs))) if freqs.size > 1 else 1.0
    top = ax.secondary_xaxis("top", functions=(lambda x: fs[0] + x / measure * step,
                                               lambda g: (g - fs[0]) / step * measure))
    top.set_xlabel("excitation frequency (Hz)")
    j = _ref(refs, "forced_jump_full_hz")
    if j is not None:
        ax.axvline((j - fs[0]) / step * measure, **PAPER_STYLE, label=f"paper's jump, {j} Hz")
        ax.legend(loc="upper right")
    ax.set_title("Fig. 3(b): last second of each frequency, stiffness + inertia", fontsize=10)
    return _save(fig, out, "fig03b_sweep_history")


def fig_damping(data, nums, refs, out):
    fig, axes = _figure(11.0, 4.5, 1, 2)
    styles = {"full": dict(ls="-", lw=1.5), "rom": dict(ls="--", lw=1.2)}
    label = {"full": "full model", "rom": f"ROM Ra = {int(_ref(refs, 'rom_modes') or 11)}"}
    for aero in ("full", "rom"):
        ds = data[f"flutter_{aero}"]
        u = ds["speed"].values
        for b in range(ds.sizes["branch"]):
            c = f"C{b}"
            axes[0, 0].plot(u, ds["damping"].values[:, b], color=c, **styles[aero],
                            label=f"{label[aero]}, branch {b + 1}")
            axes[0, 1].plot(ds["damping"].values[:, b], ds["frequency"].values[:, b], color=c,
                            **styles[aero], marker="o" if aero == "full" else ".", ms=2.5)
        uf = _get(nums, f"flutter_{aero}_speed_m_s")
        ff = _get(nums, f"flutter_{aero}_frequency_hz")
        if uf is not None:
            mk = "o" if aero == "full" else "s"
            axes[0, 0].plot([uf], [0], mk, mfc="none", mec="k", ms=8,
                            label=f"U_f {label[aero]}: {uf:.2f} m/s")
            axes[0, 1].plot([0], [ff], mk, mfc="none", mec="k", ms=8)
    up, fp = _ref(refs, "flutter_speed_m_s"), _ref(refs, "flutter_frequency_hz")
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
    return _save(fig, out, "fig04_eigenvalues")


def fig_nx(data, nums, refs, out):
    ds = data["flutter_nx"]
    fig, axes = _figure(10.0, 4.0, 1, 2)
    nx = ds["nx"].values
    for var, ax, unit, ref in (("speed", axes[0, 0], "m/s", "flutter_speed_m_s"),
                               ("frequency", axes[0, 1], "Hz", "flutter_frequency_hz")):
        ax.plot(nx, ds[f"flutter_{var}_full"], "o-", label="full model")
        if np.any(np.isfinite(ds[f"flutter_{var}_rom"].values)):
            ax.plot(nx, ds[f"flutter_{var}_rom"], "s--", label="ROM Ra = 11")
        r = _ref(refs, ref)
        ax.axhline(r, **PAPER_STYLE, label=f"paper (n_x = 3): {r} {unit}")
        ax.set_xlabel("number of structural modes n_x")
        ax.set_ylabel(f"flutter {var} ({unit})")
        ax.set_xticks(nx)
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Fig. 5(a): flutter speed against n_x")
    axes[0, 1].set_title("Fig. 5(b): flutter frequency against n_x")
    return _save(fig, out, "fig05_modes_convergence")


def fig_flutter_mode(data, nums, refs, out):
    ds = data["flutter_full"]
    fig, axes = _figure(10.5, 4.0, 1, 2, gridspec_kw={"width_ratios": [2, 1]})
    x = ds["x"].values
    w = ds["mode_shape_real"].values + 1j * ds["mode_shape_imag"].values
    ax = axes[0, 0]
    for k, ph in enumerate(np.linspace(0, 2 * np.pi, 8, endpoint=False)):
        ax.plot(x, np.real(w * np.exp(1j * ph)), color="C0", alpha=0.25 + 0.09 * k, lw=1)
    ax.plot(x, np.abs(w), "k-", lw=1.5, label="envelope |w| / |w(L)|")
    ax.plot(x, -np.abs(w), "k-", lw=1.5)
    ax.set_xlabel("x / L from the clamp (nondimensional)")
    ax.set_ylabel("w / w(L) at 8 phases of a cycle (nondimensional)")
    uf = _get(nums, "flutter_full_speed_m_s")
    ax.set_title(f"Flutter mode, full model, U_f = {uf:.2f} m/s")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    modes = np.arange(1, ds.sizes["mode"] + 1)
    width = 0.38
    for k, aero in enumerate(("full", "rom")):
        p = data[f"flutter_{aero}"]["mode_participation"].values
        ax.bar(modes + (k - 0.5) * width, p, width, label=aero)
    ax.set_xticks(modes)
    ax.set_xlabel("cantilever mode")
    ax.set_ylabel("participation |q_i| / ||q|| (nondimensional)")
    ax.set_title("modal participation")
    ax.legend(fontsize=8)
    return _save(fig, out, "flutter_mode")


def fig_convergence(data, nums, refs, out):
    ds = data["convergence"]
    fig, axes = _figure(10.0, 4.0, 1, 2)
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
        lim = _get(nums, rich)
        if lim is not None:
            ax.axhline(lim, color="C2", ls="--", label=f"Richardson limit {lim:.2f} {unit}")
        r = _ref(refs, ref)
        ax.axhline(r, **PAPER_STYLE, label=f"paper {r} {unit}")
        ax.set_xlabel("vortices (body + wake; chordwise x spanwise marked)")
        ax.set_ylabel(f"{var.replace('_', ' ')} ({unit})")
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Lattice convergence of U_f (joint refinement)")
    axes[0, 1].set_title("... and of the flutter frequency")
    return _save(fig, out, "lattice_convergence")


def fig_2d3d(data, nums, refs, out):
    fig, axes = _figure(11.0, 4.2, 1, 2)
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
        ("2D, paper lattice", _get(nums, "flutter_2d_speed_m_s"), "C1"),
        (f"2D, {_get(nums, 'flutter_2d_finest_chordwise')} chordwise",
         _get(nums, "flutter_2d_finest_speed_m_s"), "C1"),
        ("3D, paper lattice", _get(nums, "flutter_full_speed_m_s"), "C0"),
        (f"3D, {_get(nums, 'convergence_finest_chordwise')}x"
         f"{_get(nums, 'convergence_finest_spanwise')}",
         _get(nums, "convergence_finest_speed_m_s"), "C0"),
        ("paper (3D)", _ref(refs, "flutter_speed_m_s"), "0.3"),
        ("experiment,\nfirst LCO", min(_ref(refs, "experiment_small_lco_speeds_m_s")), "0.6"),
    ]
    bars = [b for b in bars if b[1] is not None]
    ax.barh([b[0] for b in bars], [b[1] for b in bars], color=[b[2] for b in bars])
    for i, b in enumerate(bars):
        ax.text(b[1] + 0.3, i, f"{b[1]:.2f} m/s", va="center", fontsize=8)
    ax.set_xlabel("flutter (onset) speed (m/s)")
    ax.set_xlim(0, 1.25 * max(b[1] for b in bars))
    ax.invert_yaxis()
    ax.set_title("flutter speed: 2D theory, 3D lattice, paper, experiment")
    return _save(fig, out, "aero_2d_vs_3d")


def _history(ds):
    return ds["time"].values, ds["tip"].values


def fig_lco_history(data, nums, refs, out):
    """Fig. 15(a) counterpart: the paper's case (both nonlinearities) runs away here."""
    fig, axes = _figure(11.0, 4.4, 1, 2)
    ax = axes[0, 0]
    tmax = 0.0
    for tag, st in (("u", "-"), ("ratio", "--")):
        for aero in ("rom", "full"):
            ds = data.get(f"lco_{aero}_full_{tag}")
            if ds is None:
                continue
            t, y = _thin(*_history(ds))
            sp = _get(nums, f"lco_{aero}_full_{tag}_speed_m_s")
            td = _get(nums, f"lco_{aero}_full_{tag}_divergence_time_s")
            lab = f"{aero.upper() if aero == 'rom' else 'full model'}, U = {sp:.2f} m/s"
            lab += f": |w/L| > 1 at t = {td:.2f} s" if td is not None else ""
            ax.plot(t, y, st, lw=0.8, label=lab, rasterized=True)
            tmax = max(tmax, t[-1])
    ax.set_xlim(0, tmax * 1.05 if tmax > 0 else 1)
    ax.set_ylim(-1.15, 1.15)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("trailing-edge w/L (nondimensional)")
    ax.set_title("Fig. 15(a): stiffness + inertia nonlinearity: runaway, no LCO", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    ax = axes[0, 1]
    for v in ("none", "inertia", "full", "stiffness"):
        ds = data.get(f"lco_rom_{v}_ratio")
        if ds is None:
            continue
        t, y = _history(ds)
        # envelope: max |w| over blocks of at least 60 ms (more than one period above 17 Hz)
        m = max(1, len(t) // 600, int(round(0.06 / (t[1] - t[0]))) if len(t) > 1 else 1)
        k = len(t) // m * m
        env = np.abs(y[:k]).reshape(-1, m).max(axis=1)
        ax.semilogy(t[:k].reshape(-1, m)[:, 0], env, color=VARIANT_COLOR[v],
                    label=f"{VARIANT_LABEL[v]} ({nums.get(f'lco_rom_{v}_ratio_outcome')})")
    sp = _get(nums, "lco_rom_full_ratio_speed_m_s")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("envelope of |w/L| at the trailing edge (nondimensional)")
    ax.set_title(f"ROM, U = {sp:.2f} m/s = {_get(nums, 'lco_rom_full_ratio_speed_ratio'):.3f} U_f:"
                 " the four variants", fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out, "fig15a_lco_history")


def fig_lco_fft(data, nums, refs, out):
    fig, ax = _figure(7.5, 4.3)
    ax = ax[0, 0]
    for aero, tag, st in (("rom", "u", "-"), ("rom", "ratio", "--"), ("full", "ratio", "-.")):
        ds = data.get(f"lco_{aero}_stiffness_{tag}")
        if ds is None or ds.sizes.get("frequency", 0) == 0:
            continue
        sp = _get(nums, f"lco_{aero}_stiffness_{tag}_speed_m_s")
        fr = _get(nums, f"lco_{aero}_stiffness_{tag}_frequency_hz")
        ax.plot(ds["frequency"], ds["spectrum"], st,
                label=f"stiffness only, {'ROM' if aero == 'rom' else 'full model'}, "
                      f"U = {sp:.2f} m/s: {fr:.2f} Hz" if fr else f"U = {sp:.2f} m/s")
    ff = _get(nums, "lco_rom_flutter_frequency_hz")
    if ff:
        ax.axvline(ff, color="C2", ls="-.", lw=1, label=f"our flutter frequency (ROM) {ff:.2f} Hz")
    marks = []
    for name, st, what in (("lco_frequency_full_hz", ":", "LCO, both nonlinearities"),
                           ("lco_frequency_stiffness_hz", "--", "LCO, stiffness only"),
                           ("flutter_frequency_hz", "-.", "flutter")):
        r = _ref(refs, name)
        marks.append(r)
        ax.axvline(r, color="k", ls=st, lw=0.9, label=f"paper: {what}, {r} Hz")
    marks += [m for m in (ff,) if m]
    ax.set_xlim(min(marks) - 3.0, max(marks) + 3.0)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("FFT amplitude of trailing-edge w/L (nondimensional)")
    ax.set_title("Fig. 15(b): spectrum of the LCO (stiffness nonlinearity only)", fontsize=10)
    ax.legend(fontsize=7)
    return _save(fig, out, "fig15b_lco_fft")


def fig_chord_rms(data, nums, refs, out):
    fig, ax = _figure(7.0, 4.2)
    ax = ax[0, 0]
    for aero, tag, st in (("rom", "u", "-"), ("rom", "ratio", "--"), ("full", "ratio", "-."),
                          ("full", "u", ":")):
        ds = data.get(f"lco_{aero}_stiffness_{tag}")
        if ds is None or not np.all(np.isfinite(ds["chord_rms"].values)):
            continue
        sp = _get(nums, f"lco_{aero}_stiffness_{tag}_speed_m_s")
        ax.plot(ds["x"], ds["chord_rms"], st,
                label=f"stiffness only, {'ROM' if aero == 'rom' else 'full model'}, "
                      f"U = {sp:.2f} m/s")
    node = _ref(refs, "lco_node_x_over_l")
    ax.axvline(node, **PAPER_STYLE, label=f"paper: node line near x/L = {node}")
    ax.set_xlabel("x / L from the clamp (nondimensional)")
    ax.set_ylabel("r.m.s. of w/L (nondimensional)")
    ax.set_title("Fig. 16: r.m.s. deflection along the chord")
    ax.legend(fontsize=8)
    return _save(fig, out, "fig16_chord_rms")


def fig_nx_lco(data, nums, refs, out):
    fig, axes = _figure(11.0, 4.2, 1, 2)
    names = sorted((k for k in data if k.startswith("sweep_stiffness_nx")),
                   key=lambda k: int(k.split("nx")[-1]))
    for i, name in enumerate(names):
        ds = data[name]
        nx = int(name.split("nx")[-1])
        d = ds["direction"].values
        sel = d == "down"
        o = ds["outcome"].values[sel]
        sp = ds["speed"].values[sel]
        good = o == "lco"
        for ax, var in ((axes[0, 0], "peak"), (axes[0, 1], "frequency")):
            y = ds[var].values[sel]
            ax.plot(sp[good], y[good], "o-", color=f"C{i}", label=f"n_x = {nx}", ms=4)
            ax.plot(sp[~good], np.where(np.isfinite(y[~good]), y[~good], np.nan), "o",
                    mfc="none", color=f"C{i}", ms=4)
    axes[0, 0].set_ylabel("peak trailing-edge w/L (nondimensional)")
    axes[0, 1].set_ylabel("LCO frequency (Hz)")
    for ax in axes[0]:
        ax.set_xlabel("flow speed U (m/s)")
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Fig. 17(a): LCO peak amplitude, stiffness only, ROM (down sweeps)",
                         fontsize=9)
    axes[0, 1].set_title("Fig. 17(b): LCO frequency (open: not a steady LCO)", fontsize=9)
    return _save(fig, out, "fig17_lco_nx")


def fig_stiffness_history(data, nums, refs, out):
    fig, axes = _figure(10.0, 5.0, 2, 1, sharex=True)
    for ax, tag in zip(axes[:, 0], ("u", "ratio"), strict=True):
        ds = data["lco_rom_stiffness_" + tag]
        t, y = _thin(*_history(ds))
        ax.plot(t, y, color=VARIANT_COLOR["stiffness"], lw=0.5, rasterized=True)
        p = f"lco_rom_stiffness_{tag}"
        rms = _get(nums, p + "_rms_w_over_l")
        ax.set_ylabel("trailing-edge w/L")
        ax.set_title(f"U = {_get(nums, p + '_speed_m_s'):.2f} m/s "
                     f"({_get(nums, p + '_speed_ratio'):.3f} U_f, ROM): "
                     f"{nums.get(p + '_outcome')}, r.m.s. w/L = "
                     + (f"{rms:.4f}" if rms is not None else "-")
                     + f" (paper at 30 m/s: {_ref(refs, 'lco_rms_stiffness')})", fontsize=9)
    axes[1, 0].set_xlabel("time t (s)")
    fig.suptitle("Fig. 18: time history with the stiffness nonlinearity only", fontsize=11)
    return _save(fig, out, "fig18_stiffness_history")


def _experiment_marks(ax, refs, y_text):
    small = _ref(refs, "experiment_small_lco_speeds_m_s") or []
    jump = _ref(refs, "experiment_jump_speed_m_s")
    low = _ref(refs, "experiment_large_lco_lowest_speed_m_s")
    large = _ref(refs, "experiment_large_lco_speeds_m_s") or []
    if low is not None and jump is not None:
        ax.axvspan(low, jump, color="0.85", alpha=0.5,
                   label=f"experiment: large LCO persists down to {low} m/s")
    for k, s in enumerate(small):
        ax.axvline(s, color="g", ls="--", lw=1.0,
                   label="experiment: small LCO " + ", ".join(map(str, small)) + " m/s"
                   if k == 0 else None)
    for k, s in enumerate(large):
        ax.axvline(s, color="m", ls=":", lw=1.0,
                   label="experiment: large LCO photographed " + ", ".join(map(str, large))
                   + " m/s" if k == 0 else None)
    if jump is not None:
        ax.axvline(jump, color="r", lw=1.6, label=f"experiment: jump to large LCO at {jump} m/s")


def fig_amplitude_speed(data, nums, refs, out):
    fig, ax = _figure(9.5, 6.6)
    ax = ax[0, 0]
    _experiment_marks(ax, refs, 0.5)
    ds = data.get("sweep_stiffness_nx3")
    if ds is not None:
        for d, mk in (("down", "o-"), ("up", "^--")):
            sel = ds["direction"].values == d
            if not np.any(sel):
                continue
            sp, pk, rm = ds["speed"].values[sel], ds["peak"].values[sel], ds["rms"].values[sel]
            order = np.argsort(sp)
            sp, pk, rm = sp[order], pk[order], rm[order]
            ax.plot(sp, pk, mk, color="C1", ms=4, label=f"ours, stiffness only, peak ({d} sweep)")
            if d == "down":
                ax.plot(sp, rm, ".:", color="C1", label="ours, stiffness only, r.m.s.")
    for v, mk in (("full", "x"), ("inertia", "+")):
        rd = data.get(f"runaway_{v}")
        if rd is None:
            continue
        sel = rd["outcome"].values == "diverged"
        if np.any(sel):
            ax.plot(rd["speed"].values[sel], np.full(np.count_nonzero(sel), 0.98), mk,
                    color=VARIANT_COLOR[v], ms=9,
                    label=f"ours, {VARIANT_LABEL[v]}: runaway (|w/L| > 1)")
    u = _ref(refs, "lco_speed_m_s")
    ax.plot([u], [_ref(refs, "lco_rms_full")], "*", color="C0", ms=12,
            label=f"paper, both nonlinearities: r.m.s. {_ref(refs, 'lco_rms_full')} at {u} m/s")
    ax.plot([u], [_ref(refs, "lco_rms_stiffness")], "*", color="C1", ms=12,
            label=f"paper, stiffness only: r.m.s. {_ref(refs, 'lco_rms_stiffness')} at {u} m/s")
    for aero, st in (("rom", "-."), ("full", "--")):
        uf = _get(nums, f"flutter_{aero}_speed_m_s")
        if uf:
            ax.axvline(uf, color="C9", ls=st, lw=1.2, label=f"our U_f ({aero}) {uf:.2f} m/s")
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("trailing-edge w/L (nondimensional)")
    ax.set_title("Fig. 19: LCO amplitude against speed, theory (ROM, n_x = 3) and experiment",
                 fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return _save(fig, out, "fig19_amplitude_speed")


def fig_frequency_speed(data, nums, refs, out):
    fig, ax = _figure(9.5, 6.2)
    ax = ax[0, 0]
    _experiment_marks(ax, refs, 22.0)
    ds = data.get("sweep_stiffness_nx3")
    if ds is not None:
        for d, mk in (("down", "o-"), ("up", "^--")):
            sel = (ds["direction"].values == d) & (ds["outcome"].values == "lco")
            if np.any(sel):
                order = np.argsort(ds["speed"].values[sel])
                ax.plot(ds["speed"].values[sel][order], ds["frequency"].values[sel][order], mk,
                        color="C1", ms=4, label=f"ours, stiffness only ({d} sweep)")
    u = _ref(refs, "lco_speed_m_s")
    ax.plot([u], [_ref(refs, "lco_frequency_full_hz")], "*", color="C0", ms=12,
            label=f"paper, both nonlinearities: {_ref(refs, 'lco_frequency_full_hz')} Hz")
    ax.plot([u], [_ref(refs, "lco_frequency_stiffness_hz")], "*", color="C1", ms=12,
            label=f"paper, stiffness only: {_ref(refs, 'lco_frequency_stiffness_hz')} Hz")
    ax.plot([_ref(refs, "flutter_speed_m_s")], [_ref(refs, "flutter_frequency_hz")], "P",
            color="k", ms=9, label="paper: flutter point")
    for aero, mk in (("rom", "s"), ("full", "o")):
        uf, ff = _get(nums, f"flutter_{aero}_speed_m_s"), _get(nums, f"flutter_{aero}_frequency_hz")
        if uf:
            ax.plot([uf], [ff], mk, mfc="none", mec="C9", ms=9, label=f"our flutter point ({aero})")
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("LCO frequency (Hz)")
    ax.set_title("Fig. 20: LCO frequency against speed (the experiment's frequencies are only in "
                 "the paper's figure)", fontsize=9)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return _save(fig, out, "fig20_frequency_speed")


def fig_runaway(data, nums, refs, out):
    fig, axes = _figure(11.0, 4.2, 1, 2)
    ax = axes[0, 0]
    for v in ("full", "inertia"):
        rd = data.get(f"runaway_{v}")
        if rd is None:
            continue
        sel = rd["outcome"].values == "diverged"
        ax.plot(rd["speed"].values[sel], rd["divergence_time"].values[sel], "o-",
                color=VARIANT_COLOR[v], label=VARIANT_LABEL[v])
    uf = _get(nums, "flutter_rom_speed_m_s")
    if uf:
        ax.axvline(uf, color="C2", ls="-.", label=f"U_f (ROM) {uf:.2f} m/s")
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("time to |w/L| > 1 from w/L = 0.01 (s)")
    ax.set_title("runaway time of the variants with inertia (ROM)", fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    pr = data.get("subcritical_probe")
    if pr is not None:
        variants = list(dict.fromkeys(pr["nonlinearity"].values))
        for i, v in enumerate(variants):
            sel = pr["nonlinearity"].values == v
            a0 = pr["initial_amplitude"].values[sel]
            o = pr["outcome"].values[sel]
            for a, oo in zip(a0, o, strict=True):
                ax.plot([a], [i], "x" if oo == "diverged" else "o", color=VARIANT_COLOR[v],
                        ms=10, mfc="none")
        ax.set_yticks(range(len(variants)), [VARIANT_LABEL[v] for v in variants])
        ax.set_xscale("log")
        ax.set_xlabel("initial trailing-edge w/L (flutter-mode shape)")
        ax.set_title(f"below flutter, U = {float(pr.attrs['speed_ratio']):.2f} U_f: "
                     "o decays, x runs away (subcritical)", fontsize=10)
        ax.set_ylim(-0.5, len(variants) - 0.5)
    return _save(fig, out, "runaway")


def fig_branches(data, nums, refs, out):
    from flagflutter.report.branch_figure import CREDIBLE_SLOPE_RAD, draw_branches

    fig, axes = _figure(11.0, 5.2, 1, 2)
    aero = "rom"  # beside the ROM time-marching sweeps of the same model
    branches = []
    for v in ("full", "stiffness", "inertia"):
        ds = data.get(f"branch_{aero}_{v}")
        if ds is None:
            continue
        branches.append({
            "speed_m_s": ds["speed_m_s"].values, "rms_tip_w_over_l": ds["rms_tip_w_over_l"].values,
            "frequency_hz": ds["frequency_hz"].values, "stable": ds["stable"].values,
            "max_slope": ds["max_slope"].values, "nonlinearity": v,
            "label": f"{VARIANT_LABEL[v]} ({aero}, H = {int(ds.attrs['harmonics'])}, "
                     f"{ds.attrs['criticality']})",
            "hopf_speed_m_s": float(ds.attrs["hopf_speed_m_s"]),
            "hopf_frequency_hz": float(ds.attrs["hopf_frequency_hz"]),
            "fold_speeds_m_s": list(ds["fold_speed_m_s"].values),
        })
    marches = []
    sw = data.get("sweep_stiffness_nx3")
    if sw is not None and aero == "rom":
        sel = sw["outcome"].values == "lco"
        marches.append({"speed_m_s": sw["speed"].values[sel], "rms_tip_w_over_l":
                        sw["rms"].values[sel], "frequency_hz": sw["frequency"].values[sel],
                        "label": "time marching, stiffness only (ROM sweeps)", "color": "C1"})
    exp = {"jump_speed_m_s": _ref(refs, "experiment_jump_speed_m_s"),
           "lowest_large_speed_m_s": _ref(refs, "experiment_large_lco_lowest_speed_m_s"),
           "small_lco_speeds_m_s": _ref(refs, "experiment_small_lco_speeds_m_s") or []}
    draw_branches(axes[0], branches, marches=marches, experiment=exp)
    fig.suptitle(f"LCO branches by harmonic balance: solid stable, dashed unstable, | plate "
                 f"slope > {CREDIBLE_SLOPE_RAD} rad (the cubic model no longer credible)",
                 fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return _save(fig, out, "branches")


def fig_large_amplitude(data, nums, refs, out):
    """The precomputed large-amplitude sweeps; None (no figure) without them."""
    from flagflutter.report.large_amplitude_figure import draw_large_amplitude

    variants = {}
    for k in range(1, 1 + len(nums.get("large_amplitude_variants") or [])):
        ds = data.get(f"large_amplitude_v{k}")
        if ds is None:
            continue
        variants[str(ds.attrs["label"])] = [
            {"speed_m_s": float(u), "direction": str(d), "outcome": str(o),
             "rms_tip_w_over_l": None if np.isnan(a) else float(a),
             "frequency_hz": None if np.isnan(f) else float(f)}
            for u, d, o, a, f in zip(ds["speed"].values, ds["direction"].values,
                                     ds["outcome"].values, ds["rms"].values,
                                     ds["frequency"].values, strict=True)]
    if not variants:
        return None
    small = _ref(refs, "experiment_small_lco_speeds_m_s") or []
    exp = {"jump_speed_m_s": _ref(refs, "experiment_jump_speed_m_s"),
           "lowest_large_speed_m_s": _ref(refs, "experiment_large_lco_lowest_speed_m_s"),
           "small_lco_band_m_s": (min(small), max(small)) if small else None}
    fig, axes = _figure(11.0, 5.2, 1, 2)
    draw_large_amplitude(axes[0], variants, experiment=exp,
                         flutter_speed_m_s=nums.get("large_amplitude_flutter_speed_m_s"))
    fig.suptitle("large-amplitude model (precomputed sweeps): filled triangles up-sweep, open "
                 "down-sweep, x stopped", fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return _save(fig, out, "large_amplitude")


FIGURES: list[tuple[str, Callable[..., str]]] = [
    ("modes", fig_modes),
    ("lattice", fig_lattice),
    ("fig03a", fig_forced),
    ("fig03b", fig_forced_history),
    ("fig04", fig_damping),
    ("fig05", fig_nx),
    ("flutter_mode", fig_flutter_mode),
    ("convergence", fig_convergence),
    ("aero2d", fig_2d3d),
    ("fig15a", fig_lco_history),
    ("fig15b", fig_lco_fft),
    ("fig16", fig_chord_rms),
    ("fig17", fig_nx_lco),
    ("fig18", fig_stiffness_history),
    ("fig19", fig_amplitude_speed),
    ("fig20", fig_frequency_speed),
    ("runaway", fig_runaway),
    ("branches", fig_branches),
    ("large_amplitude", fig_large_amplitude),
]


def draw_all(data: dict[str, Any], nums: dict[str, Any], refs: dict[str, Any],
             out: Path, keys: list[str] | None = None) -> tuple[dict[str, str], dict[str, str]]:
    """Draw the figures (all, or those of ``keys``).

    Returns ({key: file stem}, {key: error message of a figure that could not be drawn}).
    """
    done, failed = {}, {}
    for key, func in FIGURES:
        if keys is not None and key not in keys:
            continue
        try:
            stem = func(data, nums, refs, Path(out))
            if stem is not None:  # None: nothing to draw (an optional section)
                done[key] = stem
        except Exception as exc:  # a missing stage must not lose the other figures
            failed[key] = f"{type(exc).__name__}: {exc}"
    return done, failed
