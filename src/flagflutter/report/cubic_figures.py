"""The report's figures of the paper's cubic model (the stages of :mod:`.cubic_stages`).

Forced response (paper Fig. 3), LCOs at a speed and against speed (Figs. 15-20) with the
experiment's speeds, the runaway with the inertia nonlinearity and the LCO branches by harmonic
balance. Reference values are drawn only as marks.
"""

from __future__ import annotations

import numpy as np

from flagflutter.report.figure_tools import (
    PAPER_STYLE,
    VARIANT_COLOR,
    new_figure,
    ref_value,
    save_figure,
    thin,
)
from flagflutter.report.labels import VARIANT_LABEL


def fig_forced(data, nums, refs, out):
    fig, ax = new_figure(7.5, 4.5)
    ax = ax[0, 0]
    for v in ("full", "stiffness", "none", "inertia"):
        ds = data.get(f"forced_{v}")
        if ds is None:
            continue
        ax.plot(ds["frequency"], ds["tip_amplitude"], "-", color=VARIANT_COLOR[v],
                label=VARIANT_LABEL[v], lw=1.4, marker="." if ds.sizes["frequency"] < 40 else None)
        p = ref_value(refs, f"forced_peak_{v}_hz")
        if p is not None:
            ax.axvline(p, color=VARIANT_COLOR[v], ls=":", lw=1.0)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("trailing-edge amplitude w/L (nondimensional, half peak-to-peak)")
    ax.set_title("Fig. 3(a): forced response in vacuo (dotted: the paper's peak frequencies)")
    ax.legend()
    return save_figure(fig, out, "fig03a_forced_response")


def fig_forced_history(data, nums, refs, out):
    ds = data.get("forced_full")
    fig, ax = new_figure(9.0, 3.8)
    ax = ax[0, 0]
    lo = float(ref_value(refs, "forced_history_start_hz") or ds["frequency"].values[0])
    hi = float(ref_value(refs, "forced_history_stop_hz") or ds["frequency"].values[-1])
    f = ds["history_frequency"].values
    sel = (f >= lo - 1e-9) & (f <= hi + 1e-9)
    if not np.any(sel):
        sel = np.ones_like(f, dtype=bool)
    t = ds["time"].values[sel]
    t = t - t[0]
    y = ds["history_tip"].values[sel]
    tt, yy = thin(t, y)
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
    j = ref_value(refs, "forced_jump_full_hz")
    if j is not None:
        ax.axvline((j - fs[0]) / step * measure, **PAPER_STYLE, label=f"paper's jump, {j} Hz")
        ax.legend(loc="upper right")
    ax.set_title("Fig. 3(b): last second of each frequency, stiffness + inertia", fontsize=10)
    return save_figure(fig, out, "fig03b_sweep_history")


def _history(ds):
    return ds["time"].values, ds["tip"].values


def fig_lco_history(data, nums, refs, out):
    """Fig. 15(a) counterpart: the paper's case (both nonlinearities) runs away here."""
    fig, axes = new_figure(11.0, 4.4, 1, 2)
    ax = axes[0, 0]
    tmax = 0.0
    for tag, st in (("u", "-"), ("ratio", "--")):
        for aero in ("rom", "full"):
            ds = data.get(f"lco_{aero}_full_{tag}")
            if ds is None:
                continue
            t, y = thin(*_history(ds))
            sp = nums.get(f"lco_{aero}_full_{tag}_speed_m_s")
            td = nums.get(f"lco_{aero}_full_{tag}_divergence_time_s")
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
    sp = nums.get("lco_rom_full_ratio_speed_m_s")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("envelope of |w/L| at the trailing edge (nondimensional)")
    ax.set_title(f"ROM, U = {sp:.2f} m/s = {nums.get('lco_rom_full_ratio_speed_ratio'):.3f} U_f:"
                 " the four variants", fontsize=10)
    ax.legend(fontsize=8)
    return save_figure(fig, out, "fig15a_lco_history")


def fig_lco_fft(data, nums, refs, out):
    fig, ax = new_figure(7.5, 4.3)
    ax = ax[0, 0]
    for aero, tag, st in (("rom", "u", "-"), ("rom", "ratio", "--"), ("full", "ratio", "-.")):
        ds = data.get(f"lco_{aero}_stiffness_{tag}")
        if ds is None or ds.sizes.get("frequency", 0) == 0:
            continue
        sp = nums.get(f"lco_{aero}_stiffness_{tag}_speed_m_s")
        fr = nums.get(f"lco_{aero}_stiffness_{tag}_frequency_hz")
        ax.plot(ds["frequency"], ds["spectrum"], st,
                label=f"stiffness only, {'ROM' if aero == 'rom' else 'full model'}, "
                      f"U = {sp:.2f} m/s: {fr:.2f} Hz" if fr else f"U = {sp:.2f} m/s")
    ff = nums.get("lco_rom_flutter_frequency_hz")
    if ff:
        ax.axvline(ff, color="C2", ls="-.", lw=1, label=f"our flutter frequency (ROM) {ff:.2f} Hz")
    marks = []
    for name, st, what in (("lco_frequency_full_hz", ":", "LCO, both nonlinearities"),
                           ("lco_frequency_stiffness_hz", "--", "LCO, stiffness only"),
                           ("flutter_frequency_hz", "-.", "flutter")):
        r = ref_value(refs, name)
        marks.append(r)
        ax.axvline(r, color="k", ls=st, lw=0.9, label=f"paper: {what}, {r} Hz")
    marks += [m for m in (ff,) if m]
    ax.set_xlim(min(marks) - 3.0, max(marks) + 3.0)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("FFT amplitude of trailing-edge w/L (nondimensional)")
    ax.set_title("Fig. 15(b): spectrum of the LCO (stiffness nonlinearity only)", fontsize=10)
    ax.legend(fontsize=7)
    return save_figure(fig, out, "fig15b_lco_fft")


def fig_chord_rms(data, nums, refs, out):
    fig, ax = new_figure(7.0, 4.2)
    ax = ax[0, 0]
    for aero, tag, st in (("rom", "u", "-"), ("rom", "ratio", "--"), ("full", "ratio", "-."),
                          ("full", "u", ":")):
        ds = data.get(f"lco_{aero}_stiffness_{tag}")
        if ds is None or not np.all(np.isfinite(ds["chord_rms"].values)):
            continue
        sp = nums.get(f"lco_{aero}_stiffness_{tag}_speed_m_s")
        ax.plot(ds["x"], ds["chord_rms"], st,
                label=f"stiffness only, {'ROM' if aero == 'rom' else 'full model'}, "
                      f"U = {sp:.2f} m/s")
    node = ref_value(refs, "lco_node_x_over_l")
    ax.axvline(node, **PAPER_STYLE, label=f"paper: node line near x/L = {node}")
    ax.set(xlabel="x / L from the clamp (nondimensional)", ylabel="r.m.s. of w/L (nondimensional)",
           title="Fig. 16: r.m.s. deflection along the chord")
    ax.legend(fontsize=8)
    return save_figure(fig, out, "fig16_chord_rms")


def fig_nx_lco(data, nums, refs, out):
    fig, axes = new_figure(11.0, 4.2, 1, 2)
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
    return save_figure(fig, out, "fig17_lco_nx")


def fig_stiffness_history(data, nums, refs, out):
    fig, axes = new_figure(10.0, 5.0, 2, 1, sharex=True)
    for ax, tag in zip(axes[:, 0], ("u", "ratio"), strict=True):
        ds = data["lco_rom_stiffness_" + tag]
        t, y = thin(*_history(ds))
        ax.plot(t, y, color=VARIANT_COLOR["stiffness"], lw=0.5, rasterized=True)
        p = f"lco_rom_stiffness_{tag}"
        rms = nums.get(p + "_rms_w_over_l")
        ax.set_ylabel("trailing-edge w/L")
        ax.set_title(f"U = {nums.get(p + '_speed_m_s'):.2f} m/s "
                     f"({nums.get(p + '_speed_ratio'):.3f} U_f, ROM): "
                     f"{nums.get(p + '_outcome')}, r.m.s. w/L = "
                     + (f"{rms:.4f}" if rms is not None else "-")
                     + f" (paper at 30 m/s: {ref_value(refs, 'lco_rms_stiffness')})", fontsize=9)
    axes[1, 0].set_xlabel("time t (s)")
    fig.suptitle("Fig. 18: time history with the stiffness nonlinearity only", fontsize=11)
    return save_figure(fig, out, "fig18_stiffness_history")


def _experiment_marks(ax, refs, y_text):
    small = ref_value(refs, "experiment_small_lco_speeds_m_s") or []
    jump = ref_value(refs, "experiment_jump_speed_m_s")
    low = ref_value(refs, "experiment_large_lco_lowest_speed_m_s")
    large = ref_value(refs, "experiment_large_lco_speeds_m_s") or []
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


def _against_speed(refs, height: float, y_text: float):
    """A figure against flow speed with the experiment's speeds marked (labels at ``y_text``)."""
    fig, axes = new_figure(9.5, height)
    _experiment_marks(axes[0, 0], refs, y_text)
    return fig, axes[0, 0]


def fig_amplitude_speed(data, nums, refs, out):
    fig, ax = _against_speed(refs, 6.6, 0.5)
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
    u = ref_value(refs, "lco_speed_m_s")
    rms_full, rms_stiffness = ref_value(refs, "lco_rms_full"), ref_value(refs, "lco_rms_stiffness")
    ax.plot([u], [rms_full], "*", color="C0", ms=12,
            label=f"paper, both nonlinearities: r.m.s. {rms_full} at {u} m/s")
    ax.plot([u], [rms_stiffness], "*", color="C1", ms=12,
            label=f"paper, stiffness only: r.m.s. {rms_stiffness} at {u} m/s")
    for aero, st in (("rom", "-."), ("full", "--")):
        uf = nums.get(f"flutter_{aero}_speed_m_s")
        if uf:
            ax.axvline(uf, color="C9", ls=st, lw=1.2, label=f"our U_f ({aero}) {uf:.2f} m/s")
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("trailing-edge w/L (nondimensional)")
    ax.set_title("Fig. 19: LCO amplitude against speed, theory (ROM, n_x = 3) and experiment",
                 fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return save_figure(fig, out, "fig19_amplitude_speed")


def fig_frequency_speed(data, nums, refs, out):
    fig, ax = _against_speed(refs, 6.2, 22.0)
    ds = data.get("sweep_stiffness_nx3")
    if ds is not None:
        for d, mk in (("down", "o-"), ("up", "^--")):
            sel = (ds["direction"].values == d) & (ds["outcome"].values == "lco")
            if np.any(sel):
                order = np.argsort(ds["speed"].values[sel])
                ax.plot(ds["speed"].values[sel][order], ds["frequency"].values[sel][order], mk,
                        color="C1", ms=4, label=f"ours, stiffness only ({d} sweep)")
    u = ref_value(refs, "lco_speed_m_s")
    ax.plot([u], [ref_value(refs, "lco_frequency_full_hz")], "*", color="C0", ms=12,
            label=f"paper, both nonlinearities: {ref_value(refs, 'lco_frequency_full_hz')} Hz")
    ax.plot([u], [ref_value(refs, "lco_frequency_stiffness_hz")], "*", color="C1", ms=12,
            label=f"paper, stiffness only: {ref_value(refs, 'lco_frequency_stiffness_hz')} Hz")
    ax.plot([ref_value(refs, "flutter_speed_m_s")], [ref_value(refs, "flutter_frequency_hz")], "P",
            color="k", ms=9, label="paper: flutter point")
    for aero, mk in (("rom", "s"), ("full", "o")):
        uf, ff = nums.get(f"flutter_{aero}_speed_m_s"), nums.get(f"flutter_{aero}_frequency_hz")
        if uf:
            ax.plot([uf], [ff], mk, mfc="none", mec="C9", ms=9, label=f"our flutter point ({aero})")
    ax.set_xlabel("flow speed U (m/s)")
    ax.set_ylabel("LCO frequency (Hz)")
    ax.set_title("Fig. 20: LCO frequency against speed (the experiment's frequencies are only in "
                 "the paper's figure)", fontsize=9)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return save_figure(fig, out, "fig20_frequency_speed")


def fig_runaway(data, nums, refs, out):
    fig, axes = new_figure(11.0, 4.2, 1, 2)
    ax = axes[0, 0]
    for v in ("full", "inertia"):
        rd = data.get(f"runaway_{v}")
        if rd is None:
            continue
        sel = rd["outcome"].values == "diverged"
        ax.plot(rd["speed"].values[sel], rd["divergence_time"].values[sel], "o-",
                color=VARIANT_COLOR[v], label=VARIANT_LABEL[v])
    uf = nums.get("flutter_rom_speed_m_s")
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
    return save_figure(fig, out, "runaway")


def fig_branches(data, nums, refs, out):
    from flagflutter.report.branch_figure import CREDIBLE_SLOPE_RAD, draw_branches

    fig, axes = new_figure(11.0, 5.2, 1, 2)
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
    exp = {"jump_speed_m_s": ref_value(refs, "experiment_jump_speed_m_s"),
           "lowest_large_speed_m_s": ref_value(refs, "experiment_large_lco_lowest_speed_m_s"),
           "small_lco_speeds_m_s": ref_value(refs, "experiment_small_lco_speeds_m_s") or []}
    draw_branches(axes[0], branches, marches=marches, experiment=exp)
    fig.suptitle(f"LCO branches by harmonic balance: solid stable, dashed unstable, dotted "
                 f"unknown, | plate "
                 f"slope > {CREDIBLE_SLOPE_RAD} rad (the cubic model no longer credible)",
                 fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return save_figure(fig, out, "branches")
