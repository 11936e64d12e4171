"""The report page (``index.html``) and ``summary.json``.

The page is one HTML file with inline CSS and no scripts or remote resources; it links the
figures (``figures/*.png``, ``*.svg``) and data files (``data/*``) of the same folder. For each
result of the paper it shows the figure, the paper's number beside ours, the deviation, and why
they differ. Every number of ours comes from the run (the stages' headline numbers); the paper's
come from ``data/paper_reference.toml`` with their source.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any

from flagflutter.report.cache import jsonable
from flagflutter.report.reference import CITATION, Reference

__all__ = ["COMPARISONS", "build_summary", "write_page", "write_summary"]

VARIANT_NAMES = {"full": "stiffness + inertia", "stiffness": "stiffness only",
                 "inertia": "inertia only", "none": "linear"}

# (id, label, our key, reference key): the pairs compared in summary.json and the page tables
COMPARISONS: list[tuple[str, str, str, str]] = [
    ("natural_frequency_1", "natural frequency 1", "natural_frequency_1_hz",
     "natural_frequency_1_hz"),
    ("natural_frequency_2", "natural frequency 2", "natural_frequency_2_hz",
     "natural_frequency_2_hz"),
    ("natural_frequency_3", "natural frequency 3", "natural_frequency_3_hz",
     "natural_frequency_3_hz"),
    ("measured_natural_frequency_1", "natural frequency 1 (measured)", "natural_frequency_1_hz",
     "measured_natural_frequency_1_hz"),
    ("measured_natural_frequency_2", "natural frequency 2 (measured)", "natural_frequency_2_hz",
     "measured_natural_frequency_2_hz"),
    ("measured_natural_frequency_3", "natural frequency 3 (measured)", "natural_frequency_3_hz",
     "measured_natural_frequency_3_hz"),
    ("forced_peak_full", "forced-response peak, stiffness + inertia",
     "forced_full_peak_frequency_hz", "forced_peak_full_hz"),
    ("forced_peak_stiffness", "forced-response peak, stiffness only",
     "forced_stiffness_peak_frequency_hz", "forced_peak_stiffness_hz"),
    ("forced_peak_inertia", "forced-response peak, inertia only",
     "forced_inertia_peak_frequency_hz", "forced_peak_inertia_hz"),
    ("forced_peak_none", "forced-response peak, linear", "forced_none_peak_frequency_hz",
     "forced_peak_none_hz"),
    ("flutter_speed_full", "flutter speed, full model (paper lattice)", "flutter_full_speed_m_s",
     "flutter_speed_m_s"),
    ("flutter_frequency_full", "flutter frequency, full model", "flutter_full_frequency_hz",
     "flutter_frequency_hz"),
    ("flutter_speed_rom", "flutter speed, ROM Ra = 11", "flutter_rom_speed_m_s",
     "rom_flutter_speed_m_s"),
    ("flutter_frequency_rom", "flutter frequency, ROM Ra = 11", "flutter_rom_frequency_hz",
     "rom_flutter_frequency_hz"),
    ("flutter_mode_dominant", "dominant mode of the flutter mode", "flutter_full_dominant_mode",
     "flutter_mode_dominant"),
    ("flutter_speed_converged", "flutter speed, converged lattice (Richardson)",
     "convergence_richardson_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_finest", "flutter speed, finest lattice of this run",
     "convergence_finest_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_2d", "flutter speed, 2D theory (paper lattice) vs paper 3D",
     "flutter_2d_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_2d_vs_experiment", "flutter speed, 2D theory vs first LCO of the experiment",
     "flutter_2d_speed_m_s", "experiment_small_lco_speeds_m_s"),
    ("flutter_speed_3d_vs_experiment", "flutter speed, 3D (paper lattice) vs first LCO of the "
     "experiment", "flutter_full_speed_m_s", "experiment_small_lco_speeds_m_s"),
    ("lco_rms_full_u", "LCO r.m.s. w/L, both nonlinearities, U = 30 m/s",
     "lco_rom_full_u_rms_w_over_l", "lco_rms_full"),
    ("lco_rms_full_ratio", "LCO r.m.s. w/L, both nonlinearities, U = 1.017 U_f",
     "lco_rom_full_ratio_rms_w_over_l", "lco_rms_full"),
    ("lco_frequency_full_u", "LCO frequency, both nonlinearities, U = 30 m/s",
     "lco_rom_full_u_frequency_hz", "lco_frequency_full_hz"),
    ("lco_frequency_full_ratio", "LCO frequency, both nonlinearities, U = 1.017 U_f",
     "lco_rom_full_ratio_frequency_hz", "lco_frequency_full_hz"),
    ("lco_rms_stiffness_u", "LCO r.m.s. w/L, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_rms_w_over_l", "lco_rms_stiffness"),
    ("lco_rms_stiffness_ratio", "LCO r.m.s. w/L, stiffness only, U = 1.017 U_f",
     "lco_rom_stiffness_ratio_rms_w_over_l", "lco_rms_stiffness"),
    ("lco_frequency_stiffness_u", "LCO frequency, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_frequency_hz", "lco_frequency_stiffness_hz"),
    ("lco_frequency_stiffness_ratio", "LCO frequency, stiffness only, U = 1.017 U_f",
     "lco_rom_stiffness_ratio_frequency_hz", "lco_frequency_stiffness_hz"),
    ("lco_node_stiffness_u", "LCO node line x/L, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_node_x_over_l", "lco_node_x_over_l"),
    ("flutter_node", "flutter-mode node (min |w|) x/L", "flutter_full_mode_node_x_over_l",
     "lco_node_x_over_l"),
]


def _fnum(v: Any) -> float | None:
    if isinstance(v, list):
        v = min(v) if v else None
    if v is None or isinstance(v, str | bool):
        return None
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _ref_key(name: str) -> str:
    if name.startswith("experiment_"):
        return "experiment." + name[len("experiment_"):]
    return "paper." + name


def build_summary(nums: dict[str, Any], refs: dict[str, Reference],
                  run: dict[str, Any]) -> dict[str, Any]:
    """The flat summary: ``run.*``, ``ours.*`` (every number of the run, timings left out),
    ``paper.*`` / ``experiment.*`` (the reference values) and ``deviation.*`` (relative,
    (ours - reference) / reference, for the pairs of :data:`COMPARISONS`)."""
    out: dict[str, Any] = {f"run.{k}": v for k, v in run.items()}
    for k in sorted(nums):
        if k.endswith("_seconds"):
            continue
        out[f"ours.{k}"] = jsonable(nums[k])
    for name, r in refs.items():
        out[_ref_key(name)] = r.value
    for cid, _label, ours, ref in COMPARISONS:
        a = _fnum(nums.get(ours))
        b = _fnum(refs[ref].value) if ref in refs else None
        out[f"deviation.{cid}"] = None if a is None or b in (None, 0.0) else (a - b) / b
    return out


def write_summary(path: Path, nums, refs, run) -> dict[str, Any]:
    summary = build_summary(nums, refs, run)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, allow_nan=False), "utf-8")
    tmp.replace(path)
    return summary


# ---------------------------------------------------------------------------------------------
# HTML helpers

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:0 auto;
padding:1em 1.5em;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f2f2f2}td.n{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.9em;color:#444}
.why{background:#f7f9fc;border-left:4px solid #6a8cc7;padding:.5em .9em;margin:.6em 0}
.warn{background:#fff6e5;border-left:4px solid #e0a030;padding:.5em .9em;margin:.6em 0}
.bad{color:#a02020;font-weight:600}.ok{color:#206020}
code{background:#f3f3f3;padding:0 .2em}pre{background:#f6f6f6;padding:.6em;overflow-x:auto;
font-size:.85em}nav a{margin-right:.8em}small{color:#666}
"""


def _e(x: Any) -> str:
    return html.escape(str(x))


def _fmt(v: Any, digits: int = 4) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, str):
        return _e(v)
    if isinstance(v, list):
        return ", ".join(_fmt(x, digits) for x in v) if v else "none"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if not math.isfinite(v):
        return "&ndash;"
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
        return f"{v:.3e}"
    return f"{v:.{digits}g}"


def _dev(ours: Any, ref: Any) -> str:
    a, b = _fnum(ours), _fnum(ref)
    if a is None or b is None or b == 0:
        return "&ndash;"
    d = 100.0 * (a - b) / b
    cls = "ok" if abs(d) <= 2 else ("bad" if abs(d) > 10 else "")
    return f'<span class="{cls}">{d:+.1f} %</span>'


class Page:
    """Accumulates the HTML body."""

    def __init__(self, nums, refs, figures, failed):
        self.nums, self.refs, self.figures, self.failed = nums, refs, figures, failed
        self.parts: list[str] = []
        self.toc: list[tuple[str, str]] = []
        self.options: dict[str, dict[str, Any]] = {}

    def n(self, key: str) -> Any:
        return self.nums.get(key)

    def r(self, key: str) -> Any:
        ref = self.refs.get(key)
        return None if ref is None else ref.value

    def f(self, key: str, digits: int = 4) -> str:
        return _fmt(self.n(key), digits)

    def h2(self, anchor: str, title: str) -> None:
        self.toc.append((anchor, title))
        self.parts.append(f'<h2 id="{anchor}">{_e(title)}</h2>')

    def p(self, text: str, cls: str = "") -> None:
        c = f' class="{cls}"' if cls else ""
        self.parts.append(f"<p{c}>{text}</p>")

    def why(self, text: str) -> None:
        self.parts.append(f'<div class="why"><b>Why they differ.</b> {text}</div>')

    def warn(self, text: str) -> None:
        self.parts.append(f'<div class="warn">{text}</div>')

    def figure(self, key: str, caption: str) -> None:
        stem = self.figures.get(key)
        if stem is None:
            err = self.failed.get(key, "the stage it needs did not run")
            self.warn(f"Figure <code>{_e(key)}</code> could not be drawn: {_e(err)}")
            return
        self.parts.append(
            f'<figure><a href="figures/{stem}.svg"><img src="figures/{stem}.png" '
            f'alt="{_e(caption)}"></a><figcaption>{caption} '
            f'<small>(<a href="figures/{stem}.png">PNG</a>, '
            f'<a href="figures/{stem}.svg">SVG</a>)</small></figcaption></figure>'
        )

    def table(self, rows: list[tuple[str, str, str, str]]) -> None:
        """rows of (label, ours key, reference key, unit)."""
        out = ['<table><tr><th>quantity</th><th>paper</th><th>ours</th><th>deviation</th>'
               '<th>unit</th><th>source of the paper\'s value</th></tr>']
        for label, ours, ref, unit in rows:
            rv = self.r(ref) if ref else None
            src = self.refs[ref].source if ref in self.refs else ""
            out.append(
                f"<tr><td>{_e(label)}</td><td class='n'>{_fmt(rv)}</td>"
                f"<td class='n'>{self.f(ours)}</td><td class='n'>{_dev(self.n(ours), rv)}</td>"
                f"<td>{_e(unit)}</td><td><small>{_e(src)}</small></td></tr>"
            )
        out.append("</table>")
        self.parts.append("".join(out))

    def raw(self, text: str) -> None:
        self.parts.append(text)


def _pct(a: Any, b: Any) -> str:
    a, b = _fnum(a), _fnum(b)
    if a is None or b is None or b == 0:
        return "&ndash;"
    return f"{100.0 * (a - b) / b:+.1f} %"


# ---------------------------------------------------------------------------------------------
# sections


def _sec_modes(pg: Page) -> None:
    pg.h2("modes", "Natural frequencies and mode shapes (Sect. 4)")
    pg.table([(f"natural frequency {i}", f"natural_frequency_{i}_hz", f"natural_frequency_{i}_hz",
               "Hz") for i in (1, 2, 3)]
             + [(f"natural frequency {i} (experiment)", f"natural_frequency_{i}_hz",
                 f"measured_natural_frequency_{i}_hz", "Hz") for i in (1, 2, 3)])
    pg.why("The frequencies follow from the plate data alone, f_i = lambda_i^2 / (2 pi tau). With "
           "E = 72 GPa (the paper prints 7.2e9 kg/m^2, a unit slip) they are within 0.2 % of the "
           "paper's computed values; the small remainder is the rounding of the printed inputs "
           "(h = 0.39 mm, L = 0.27 m). The measured frequencies differ by up to 2 %: the clamp "
           "is not ideal and the exposed length was 0.2667 m.")
    pg.figure("modes", "In-vacuo cantilever modes phi_i(x/L) used in the Galerkin expansion "
              "(Eq. 20).")
    pg.p("Single-mode backbone coefficients c of omega/omega_0 = 1 + c (w_tip/L)^2 (stiffness "
         "part hardening, inertia part softening): mode 2: stiffness "
         f"{pg.f('backbone_2_stiffness')}, inertia {pg.f('backbone_2_inertia')}, total "
         f"{pg.f('backbone_2_total')}. The second mode softens: the inertia nonlinearity "
         "dominates, which is why the forced-response peak with both nonlinearities lies below "
         "the linear one (Fig. 3).")


def _sec_lattice(pg: Page) -> None:
    pg.h2("lattice", "The vortex lattice (Sect. 2.1, Fig. 1)")
    pg.p(f"{pg.f('vortices')} vortices ({pg.f('body_vortices')} on support + panel), "
         f"dx = {_fmt(1000 * (pg.n('dx_m') or math.nan))} mm; the clamp x = L0 lies inside "
         f"element {pg.f('clamp_element')} (the downwash mode is zero on the support and C1 at "
         f"the clamp, so this is allowed). Aspect ratio of support + panel b/c = "
         f"{pg.f('aspect_ratio', 3)}. The paper: {_fmt(pg.r('lattice_chordwise'))} x "
         f"{_fmt(pg.r('lattice_spanwise'))} elements and {_fmt(pg.r('lattice_vortices'))} "
         "vortices in all.")
    pg.figure("lattice", "Plan view of the lattice: rigid support (grey), elastic panel (blue), "
              "wake (orange); bound vortices at the quarter chord of each element, collocation "
              "points at the three-quarter chord and mid-strip; the clamp is the black line.")


def _sec_forced(pg: Page) -> None:
    pg.h2("fig3", "Forced response without air (Sect. 4.1.1, Fig. 3)")
    pg.table([("peak frequency, stiffness + inertia (1)", "forced_full_peak_frequency_hz",
               "forced_peak_full_hz", "Hz"),
              ("peak frequency, stiffness only (2)", "forced_stiffness_peak_frequency_hz",
               "forced_peak_stiffness_hz", "Hz"),
              ("peak frequency, linear (3)", "forced_none_peak_frequency_hz",
               "forced_peak_none_hz", "Hz"),
              ("peak frequency, inertia only (4)", "forced_inertia_peak_frequency_hz",
               "forced_peak_inertia_hz", "Hz")])
    jumps = {v: pg.n(f"forced_{v}_jump_frequencies_hz") for v in
             ("full", "stiffness", "inertia", "none")}
    pg.p("Jumps found in our sweeps (Hz): " + "; ".join(
        f"{v}: {_fmt(j) if j else 'none'}" for v, j in jumps.items())
        + f". Paper: a jump near {_fmt(pg.r('forced_jump_full_hz'))} Hz with both "
        "nonlinearities. Force amplitude f0 = "
        f"{_fmt(pg.r('forced_amplitude_f0'))} read as F L^2 / D (a trailing-edge line force of "
        f"{pg.f('forced_full_force_n_per_m', 3)} N/m).")
    lin = _fnum(pg.n("forced_none_peak_frequency_hz"))
    paper_lin = _fnum(pg.r("forced_peak_none_hz"))

    def shift(v: str) -> str:
        ours = _fnum(pg.n(f"forced_{v}_peak_frequency_hz"))
        paper = _fnum(pg.r(f"forced_peak_{v}_hz"))
        if None in (ours, paper, lin, paper_lin):
            return f"{v}: not available"
        d_o, d_p = ours - lin, paper - paper_lin
        agree = "same direction" if d_o * d_p > 0 else (
            "no shift resolved" if abs(d_o) < 1e-9 else "opposite direction")
        return (f"{VARIANT_NAMES[v]}: ours {d_o:+.2f} Hz, paper {d_p:+.2f} Hz ({agree})")

    pg.why("The paper does not state the units of f0, and the nonlinear frequency shift grows "
           "with the response amplitude squared, so the peak frequencies depend on that reading "
           "of f0. Shifts of the peak from the linear peak: " + "; ".join(
               shift(v) for v in ("stiffness", "inertia", "full"))
           + ". The linear peak is the second natural frequency, as in the paper, to the sweep "
           f"resolution ({_fmt(pg.options.get('forced_full', {}).get('step_hz'))} Hz in this "
           "run; the peak frequency is "
           "read off the sweep grid, so a shift smaller than the step is not resolved; see "
           "<a href='#settings'>settings</a>). Jumps on a coarse grid are only steps between "
           "grid points.")
    pg.figure("fig03a", "Fig. 3(a): trailing-edge amplitude against excitation frequency, four "
              "structural variants (dotted lines: the paper's peak frequencies from the text).")
    pg.figure("fig03b", "Fig. 3(b): the 'time history' of the sweep with both nonlinearities: the "
              "last second of each excitation frequency laid end to end, 26 to 32 Hz (the paper's "
              "range).")


def _sec_flutter(pg: Page) -> None:
    pg.h2("fig4", "Linear flutter: damping and root locus (Sect. 4.1.2, Fig. 4)")
    pg.table([("flutter speed, full model (600 vortices)", "flutter_full_speed_m_s",
               "flutter_speed_m_s", "m/s"),
              ("flutter frequency, full model", "flutter_full_frequency_hz",
               "flutter_frequency_hz", "Hz"),
              ("flutter speed, ROM Ra = 11", "flutter_rom_speed_m_s", "rom_flutter_speed_m_s",
               "m/s"),
              ("flutter frequency, ROM Ra = 11", "flutter_rom_frequency_hz",
               "rom_flutter_frequency_hz", "Hz"),
              ("dominant mode of the flutter mode", "flutter_full_dominant_mode",
               "flutter_mode_dominant", "-")])
    pg.p("Reduced flutter velocity U* = U_f L sqrt(m_p/D) = "
         f"{pg.f('flutter_full_reduced_velocity')}"
         f" (full), mass ratio rho L / (rho_m h) = {pg.f('mass_ratio', 3)}. Dense check of the "
         f"whole pencil at U_f: max Re(s) = {pg.f('flutter_full_dense_growth_rate_per_s', 2)} 1/s. "
         f"Flutter-mode participation (modes 1/2/3): {pg.f('flutter_full_participation_1', 2)} / "
         f"{pg.f('flutter_full_participation_2', 2)} / {pg.f('flutter_full_participation_3', 2)}"
         f"; the critical branch is that of mode {pg.f('flutter_full_critical_branch')}.")
    dev = _pct(pg.n('flutter_full_speed_m_s'), pg.r('flutter_speed_m_s'))
    lim = pg.n("convergence_richardson_speed_m_s")
    if lim is not None:
        conv = (f"The Richardson limit of this run's lattice refinement, {_fmt(lim)} m/s, is "
                f"{_pct(lim, pg.r('flutter_speed_m_s'))} from the paper's value (see "
                "<a href='#convergence'>lattice convergence</a>).")
    else:
        conv = ("This run's lattice levels do not reach the asymptotic range (see "
                "<a href='#convergence'>lattice convergence</a> and the precomputed study there, "
                "which does).")
    pg.why(f"At the paper's lattice our U_f is {dev} "
           "from the paper's. The lattice is far from converged: five strips across a panel of "
           "aspect ratio 0.34 overestimate the lift (U_f rises by several per cent from 5 to 40 "
           "strips) while refining chordwise lowers U_f; where the mode shape weights each "
           "element's load, which the paper does not state, moves U_f at this lattice by about "
           "+-4 %. " + conv + " The ROM with 11 modes ordered by |ln z| is "
           f"{_pct(pg.n('flutter_rom_speed_m_s'), pg.n('flutter_full_speed_m_s'))} from our "
           "full model; the paper's 'virtually identical' Ra = 11 result is not reproduced with "
           "this ordering ('the first 11 eigenmodes of the first branch' is ambiguous).")
    pg.figure("fig04", "Fig. 4: (a) damping Re(s) of the structural branches against speed, "
              "(b) root locus, full model (solid) and ROM Ra = 11 (dashed); open markers: our "
              "flutter points, star: the paper's.")
    pg.figure("flutter_mode", "The flutter mode (full model) at 8 phases of a cycle with its "
              "envelope, and the modal participation: dominated by the second bending mode, as in "
              "the paper.")


def _sec_nx(pg: Page) -> None:
    pg.h2("fig5", "Flutter against the number of structural modes (Sect. 4.1.2, Fig. 5)")
    rows = []
    n = 2
    while f"nx{n}_flutter_full_speed_m_s" in pg.nums:
        rows.append(f"<tr><td>{n}</td><td class='n'>{pg.f(f'nx{n}_flutter_full_speed_m_s')}</td>"
                    f"<td class='n'>{pg.f(f'nx{n}_flutter_full_frequency_hz')}</td>"
                    f"<td class='n'>{pg.f(f'nx{n}_flutter_rom_speed_m_s')}</td>"
                    f"<td class='n'>{pg.f(f'nx{n}_flutter_rom_frequency_hz')}</td></tr>")
        n += 1
    pg.raw("<table><tr><th>n_x</th><th>U_f full (m/s)</th><th>f_f full (Hz)</th>"
           "<th>U_f ROM (m/s)</th><th>f_f ROM (Hz)</th></tr>" + "".join(rows) + "</table>")
    pg.why("The paper gives no numbers for Fig. 5, only the trend: U_f rises slightly with n_x "
           f"and is converged for n_x >= {_fmt(pg.r('flutter_nx_converged'))}. Ours shows the same "
           "trend (the level differs by the lattice error of the previous section).")
    pg.figure("fig05", "Fig. 5: flutter speed (a) and frequency (b) against n_x; dotted: the "
              "paper's n_x = 3 values.")


def _sec_convergence(pg: Page, precomputed) -> None:
    pg.h2("convergence", "Lattice convergence of the flutter speed")
    pg.table([("U_f, paper lattice", "flutter_full_speed_m_s", "flutter_speed_m_s", "m/s"),
              ("U_f, finest lattice of this run", "convergence_finest_speed_m_s",
               "flutter_speed_m_s", "m/s"),
              ("U_f, Richardson limit of this run", "convergence_richardson_speed_m_s",
               "flutter_speed_m_s", "m/s"),
              ("f_f, Richardson limit of this run", "convergence_richardson_frequency_hz",
               "flutter_frequency_hz", "Hz")])
    order = pg.n("convergence_observed_order")
    if pg.n("convergence_richardson_speed_m_s") is None:
        pg.warn("The levels of this run are not in the asymptotic range (the differences do not "
                "shrink), so no Richardson limit is given for U_f; the full run adds a finer "
                "level. The precomputed study below reaches it.")
    else:
        pg.p(f"Observed order of convergence of U_f: {_fmt(order, 3)} (from the last three "
             "levels, refinement ratio 2).")
    pg.figure("convergence", "Joint chordwise x spanwise refinement (full model, wake length kept "
              "in chords), computed by this run.")
    if precomputed:
        pg.p(f"<b>Precomputed</b> (not produced by this run): the full convergence study of the "
             f"repository, <code>{_e(precomputed['source'])}</code>, written by "
             f"<code>python {_e(precomputed['script'])}</code>; copy: "
             f"<a href='data/{_e(precomputed['file'])}'>data/{_e(precomputed['file'])}</a>.")
        out = []
        for title, rows in precomputed["studies"].items():
            out.append(f"<tr><th colspan='3'>{_e(title)}</th></tr>")
            for r in rows:
                ch = ", ".join(f"{k}={v}" for k, v in r.get("changes", {}).items()) or "-"
                out.append(f"<tr><td><code>{_e(ch)}</code></td>"
                           f"<td class='n'>{_fmt(r.get('flutter_speed_m_s'))}</td>"
                           f"<td class='n'>{_fmt(r.get('flutter_frequency_hz'))}</td></tr>")
        pg.raw("<details><summary>precomputed convergence tables (U_f m/s, f_f Hz)</summary>"
               "<table><tr><th>setting</th><th>U_f (m/s)</th><th>f_f (Hz)</th></tr>"
               + "".join(out) + "</table></details>")


def _sec_2d(pg: Page) -> None:
    pg.h2("aero2d", "2D theory against the 3D lattice and the experiment (Sect. 5)")
    exp = pg.r("experiment_small_lco_speeds_m_s")
    onset = min(exp) if exp else None
    pg.table([("U_f, 2D theory, paper lattice (vs paper 3D)", "flutter_2d_speed_m_s",
               "flutter_speed_m_s", "m/s"),
              ("U_f, 2D theory, finest lattice (vs paper 3D)", "flutter_2d_finest_speed_m_s",
               "flutter_speed_m_s", "m/s"),
              ("U_f, 2D theory (vs first LCO in the experiment)", "flutter_2d_speed_m_s",
               "experiment_small_lco_speeds_m_s", "m/s"),
              ("U_f, 3D lattice (vs first LCO in the experiment)", "flutter_full_speed_m_s",
               "experiment_small_lco_speeds_m_s", "m/s"),
              ("f_f, 2D theory", "flutter_2d_frequency_hz", "flutter_frequency_hz", "Hz")])
    pg.why("The paper only says that the 2D theory is 'not in good quantitative agreement with "
           f"the experiment'. Here it predicts flutter at {pg.f('flutter_2d_speed_m_s')} m/s, "
           f"{_pct(pg.n('flutter_2d_speed_m_s'), onset)} from the experiment's first LCO at "
           f"{_fmt(onset)} m/s, against {_pct(pg.n('flutter_full_speed_m_s'), onset)} for the 3D "
           "lattice: infinite span ignores the tip loss of a panel of aspect ratio 0.34, "
           "roughly doubling the aerodynamic load per unit deflection.")
    pg.figure("aero2d", "Damping of the critical branch, 2D (infinite span) against 3D, and the "
              "flutter speeds side by side.")


def _lco_row(pg: Page, variant: str, tag: str, aero: str = "rom") -> str:
    p = f"lco_{aero}_{variant}_{tag}"
    if f"{p}_outcome" not in pg.nums:
        return ""
    out = pg.n(f"{p}_outcome")
    cls = "bad" if out == "diverged" else ""
    return (f"<tr><td>{_e(aero)}</td><td>{_e(variant)}</td><td class='n'>{pg.f(p + '_speed_m_s')}"
            f"</td><td class='n'>{pg.f(p + '_speed_ratio', 4)}</td><td class='{cls}'>{_e(out)}</td>"
            f"<td class='n'>{pg.f(p + '_rms_w_over_l')}</td>"
            f"<td class='n'>{pg.f(p + '_peak_w_over_l')}"
            f"</td><td class='n'>{pg.f(p + '_frequency_hz')}</td>"
            f"<td class='n'>{pg.f(p + '_divergence_time_s')}</td></tr>")


def _sec_lco(pg: Page) -> None:
    pg.h2("fig15", "LCO at 30 m/s: time history and FFT (Sect. 4.2.2, Figs. 15, 16, 18)")
    ratio = (pg.r("lco_speed_m_s") or math.nan) / (pg.r("flutter_speed_m_s") or math.nan)
    pg.p(f"The paper runs the ROM (Ra = {_fmt(pg.r('lco_rom_modes'))}) at U = "
         f"{_fmt(pg.r('lco_speed_m_s'))} m/s, i.e. U / U_f = {ratio:.4f} of its own flutter speed. "
         "Since our flutter speed differs, every run is made both at the same U and at the same "
         "U / U_f of our model.")
    rows = "".join(_lco_row(pg, v, t, a) for a in ("rom", "full")
                   for v in ("full", "stiffness", "inertia", "none") for t in ("u", "ratio"))
    pg.raw("<table><tr><th>aero</th><th>nonlinearity</th><th>U (m/s)</th><th>U/U_f</th>"
           "<th>outcome</th><th>r.m.s. w/L</th><th>peak w/L</th><th>frequency (Hz)</th>"
           "<th>|w/L| > 1 at t (s)</th></tr>" + rows + "</table>")
    pg.table([("r.m.s. w/L, both nonlinearities, U = 30 m/s", "lco_rom_full_u_rms_w_over_l",
               "lco_rms_full", "-"),
              ("r.m.s. w/L, both nonlinearities, U = 1.017 U_f", "lco_rom_full_ratio_rms_w_over_l",
               "lco_rms_full", "-"),
              ("frequency, both nonlinearities, U = 1.017 U_f", "lco_rom_full_ratio_frequency_hz",
               "lco_frequency_full_hz", "Hz"),
              ("r.m.s. w/L, stiffness only, U = 30 m/s", "lco_rom_stiffness_u_rms_w_over_l",
               "lco_rms_stiffness", "-"),
              ("r.m.s. w/L, stiffness only, U = 1.017 U_f",
               "lco_rom_stiffness_ratio_rms_w_over_l", "lco_rms_stiffness", "-"),
              ("frequency, stiffness only, U = 30 m/s", "lco_rom_stiffness_u_frequency_hz",
               "lco_frequency_stiffness_hz", "Hz"),
              ("frequency, stiffness only, U = 1.017 U_f", "lco_rom_stiffness_ratio_frequency_hz",
               "lco_frequency_stiffness_hz", "Hz")])
    td_u = pg.n("lco_rom_full_u_divergence_time_s")
    td_r = pg.n("lco_rom_full_ratio_divergence_time_s")
    pg.warn(
        "<b>Documented disagreement.</b> With both nonlinearities (the paper's Fig. 15 case) and "
        "with the inertia nonlinearity alone, our model has <i>no</i> bounded LCO: the response "
        "grows from the flutter mode until the trailing-edge deflection exceeds w/L = 1, where a "
        "cubic (small-slope) structural model means nothing, and the run is stopped as "
        f"'diverged' (ROM: at t = {_fmt(td_u)} s at U = 30 m/s, at t = {_fmt(td_r)} s at "
        "U = 1.017 U_f). The paper reports a steady LCO of r.m.s. "
        f"{_fmt(pg.r('lco_rms_full'))} at {_fmt(pg.r('lco_frequency_full_hz'))} Hz. The "
        "bifurcation is subcritical in our model: the second mode's backbone softens strongly "
        "(inertia coefficient "
        f"{pg.f('backbone_2_inertia', 3)} against stiffness {pg.f('backbone_2_stiffness', 3)}), "
        "and below U_f a large enough initial deflection also runs away (see "
        "<a href='#runaway'>runaway</a>). With the stiffness nonlinearity alone a stable LCO "
        "exists; at the same U / U_f its r.m.s. is "
        f"{_pct(pg.n('lco_rom_stiffness_ratio_rms_w_over_l'), pg.r('lco_rms_stiffness'))} from "
        "the paper's stiffness-only value. We have not found what in the paper's model "
        "bounds the LCO with the inertia "
        "terms; the inertia tensors are checked against Lagrange's equations to round-off "
        "(docs/validation.md), so a misprint of the paper's terms cannot be excluded.")
    rs_u = _fnum(pg.n("lco_rom_stiffness_u_rms_w_over_l"))
    rs_p = _fnum(pg.r("lco_rms_stiffness"))
    f_l = _fnum(pg.n("lco_rom_stiffness_ratio_frequency_hz"))
    f_f = _fnum(pg.n("lco_rom_flutter_frequency_hz"))
    times = f"{rs_u / rs_p:.1f} times" if rs_u and rs_p else "(not available)"
    side = ("above" if f_l > f_f else "below") if f_l and f_f else "(not available)"
    pg.why(f"At U = {_fmt(pg.r('lco_speed_m_s'))} m/s our ROM is at "
           f"{pg.f('lco_rom_stiffness_u_speed_ratio', 4)} U_f, further beyond its own flutter "
           f"speed than the paper's {ratio:.4f} U_f, so the stiffness-only r.m.s. there is "
           f"{times} the paper's; the comparison at the same U / U_f is the fair one. At "
           f"{ratio:.4f} U_f our stiffness-only LCO frequency ({_fmt(f_l)} Hz) lies {side} our "
           f"flutter frequency ({_fmt(f_f)} Hz); the paper's lies above its flutter frequency "
           f"({_fmt(pg.r('lco_frequency_stiffness_hz'))} against "
           f"{_fmt(pg.r('flutter_frequency_hz'))} Hz).")
    pg.figure("fig15a", "Fig. 15(a) counterpart: with both nonlinearities the response runs "
              "away (left: ROM and, in a full run, the full model, at 30 m/s (solid) and at 1.017 "
              "U_f (dashed)); right: envelopes of the four variants at 1.017 U_f (log scale).")
    pg.figure("fig15b", "Fig. 15(b): spectrum of the stiffness-only LCO (ours), with our flutter "
              "frequency and the paper's LCO and flutter frequencies.")
    pg.figure("fig16", "Fig. 16: r.m.s. of w/L along the chord of the stiffness-only LCO; the "
              "paper's node line near x/L = 0.8.")
    pg.table([("node line (min r.m.s.) x/L, stiffness only, 30 m/s",
               "lco_rom_stiffness_u_node_x_over_l", "lco_node_x_over_l", "-"),
              ("node (min |w|) of the flutter mode x/L", "flutter_full_mode_node_x_over_l",
               "lco_node_x_over_l", "-")])
    pg.figure("fig18", "Fig. 18: time history with the stiffness nonlinearity only, at 30 m/s and "
              "at 1.017 U_f (ROM).")


def _sec_sweeps(pg: Page) -> None:
    pg.h2("fig17", "LCO against speed for several n_x (Sect. 4.2.2, Fig. 17)")
    pg.p("Stiffness nonlinearity only (the variants with inertia have no bounded LCO here); "
         "ROM Ra = 11; each speed starts from the final state of the previous one (down sweep "
         "from the highest speed).")
    rows = []
    for k in sorted(pg.nums):
        if k.startswith("sweep_stiffness_nx") and k.endswith("_flutter_speed_m_s"):
            nx = k[len("sweep_stiffness_nx"):].split("_")[0]
            p = f"sweep_stiffness_nx{nx}"
            rows.append(f"<tr><td>{nx}</td><td class='n'>{pg.f(p + '_flutter_speed_m_s')}</td>"
                        f"<td class='n'>{pg.f(p + '_lco_runs')}</td>"
                        f"<td class='n'>{pg.f(p + '_top_speed_m_s')}</td>"
                        f"<td class='n'>{pg.f(p + '_top_peak_w_over_l')}</td>"
                        f"<td class='n'>{pg.f(p + '_top_frequency_hz')}</td></tr>")
    pg.raw("<table><tr><th>n_x</th><th>U_f ROM (m/s)</th><th>steady LCOs</th><th>top U (m/s)"
           "</th><th>peak w/L there</th><th>frequency there (Hz)</th></tr>" + "".join(rows)
           + "</table>")
    pg.why("The paper gives Fig. 17 without numbers: the amplitude decreases slightly as n_x "
           "grows (because U_f rises) and is converged from n_x = 3. The same trend shows here "
           "for the stiffness-only LCO.")
    pg.figure("fig17", "Fig. 17: LCO peak amplitude (a) and frequency (b) against speed for "
              "several n_x (open markers: not a steady LCO within the run's duration).")


def _sec_exp(pg: Page) -> None:
    pg.h2("fig19", "Theory and experiment: amplitude and frequency against speed (Sect. 4.2.3, "
          "Figs. 19, 20)")
    small = pg.r("experiment_small_lco_speeds_m_s") or []
    pg.p("The experiment's amplitudes and frequencies are given only in the paper's figures; the "
         "speeds stated in the text are marked: small-amplitude LCO at "
         f"{_fmt(small)} m/s, the jump to a large LCO at "
         f"{_fmt(pg.r('experiment_jump_speed_m_s'))} m/s (after which U fell to "
         f"{_fmt(pg.r('experiment_speed_after_jump_m_s'))} m/s), large LCO photographed at "
         f"{_fmt(pg.r('experiment_large_lco_speeds_m_s'))} m/s and persisting on the way down "
         f"until {_fmt(pg.r('experiment_large_lco_lowest_speed_m_s'))} m/s (hysteresis).")
    pg.why("Like the paper's theory, ours shows no jump and no hysteresis with the stiffness "
           "nonlinearity (the up and down sweeps coincide where both reached a steady LCO), and "
           "its onset lies near the experiment's first LCO. Unlike the paper's theory, the "
           "variants with the inertia nonlinearity run away above U_f instead of settling on a "
           "small LCO (crosses at the top of Fig. 19); that runaway is the opposite of the "
           "paper's bounded inertia-dominated LCO and is not an experimental large LCO either "
           "(its amplitude is only bounded by the end of the cubic model's validity). The paper "
           "attributes the experiment's jump and hysteresis to aerodynamic nonlinearity and to "
           "the tunnel's flow change, neither of which is modelled.")
    pg.figure("fig19", "Fig. 19: LCO amplitude against speed (ROM, n_x = 3) with the "
              "experiment's speeds from the text; stars: the paper's theoretical r.m.s. values at "
              "30 m/s.")
    pg.figure("fig20", "Fig. 20: LCO frequency against speed; the paper's text values and flutter "
              "points marked.")


def _sec_runaway(pg: Page) -> None:
    pg.h2("runaway", "Evidence: the runaway with the inertia nonlinearity")
    pg.p(f"Independent ROM runs from the flutter mode at w/L = 0.01: with both nonlinearities "
         f"{pg.f('runaway_full_diverged_runs')} of {pg.f('runaway_full_runs')} speeds ran away "
         f"(lowest {pg.f('runaway_full_lowest_diverged_speed_m_s')} m/s; steady LCOs: "
         f"{pg.f('runaway_full_lco_runs')}); inertia only: {pg.f('runaway_inertia_diverged_runs')} "
         f"of {pg.f('runaway_inertia_runs')}. Below flutter, at "
         f"{pg.f('subcritical_speed_ratio', 3)} U_f, the smallest initial w/L that ran away: "
         f"{pg.f('subcritical_full_smallest_diverging_amplitude')} (both), "
         f"{pg.f('subcritical_inertia_smallest_diverging_amplitude')} (inertia only), "
         f"{pg.f('subcritical_stiffness_smallest_diverging_amplitude')} (stiffness only: none "
         "ran away): a subcritical bifurcation with the inertia terms, a supercritical one "
         "without.")
    pg.figure("runaway", "Left: time to |w/L| > 1 against speed; right: below flutter, which "
              "initial amplitudes decay (o) and which run away (x).")


def _sec_branches(pg: Page) -> None:
    pg.h2("branches", "Beyond the paper: limit-cycle branches, stability and the jump")
    rows = []
    for aero in ("full", "rom"):
        for v in ("full", "stiffness", "inertia"):
            pre = f"branch_{aero}_{v}"
            if pg.n(f"{pre}_criticality") is None:
                continue
            folds = pg.n(f"{pre}_fold_speeds_m_s") or []
            rows.append((f"{v}, {aero} aerodynamics",
                         f"{pg.f(pre + '_hopf_speed_m_s')} m/s",
                         f"{pg.n(pre + '_criticality')}, l1 = {pg.f(pre + '_lyapunov_per_s')} 1/s",
                         "folds at " + _fmt(folds) + " m/s" if folds else "no fold"))
    pg.p("Harmonic balance of the discrete-time model (the aerodynamics exact at "
         "z = exp(i j omega dt), H harmonics) continued in U from the Hopf point, with Floquet "
         "multipliers by Hill's method and the first Lyapunov coefficient l1 of the amplitude "
         "equation dA/dt = Re(ds/dU)(U - U_f) A + l1 A^3 (A the trailing-edge amplitude w/L): "
         "l1 < 0 is supercritical (a small stable LCO grows out of flutter), l1 > 0 subcritical "
         "(an unstable LCO below U_f, a jump at U_f).")
    if rows:
        pg.raw("<table><tr><th>variant</th><th>Hopf speed</th><th>criticality</th>"
               "<th>folds</th></tr>" + "".join(
                   f"<tr><td>{_e(a)}</td><td>{_e(b)}</td><td>{_e(c)}</td><td>{_e(d)}</td></tr>"
                   for a, b, c, d in rows) + "</table>")
    pg.why("Why the paper's theory showed no jump and no hysteresis: with the curvature "
           "nonlinearity alone the bifurcation is supercritical and stable LCOs grow smoothly "
           "from U_f (no jump, no hysteresis: what the paper found); with the inertia "
           "nonlinearity (alone or with curvature) the correct cubic model is subcritical: the "
           "branch from U_f bends back to lower speeds, unstable, with no fold up to "
           "amplitudes where the plate's slope passes 0.5 rad and the cubic expansion loses "
           "credibility. So the cubic model does predict a jump at U_f and a band below it "
           "where the equilibrium is only locally stable (the unstable cycle bounds its basin), "
           "but the large cycle it jumps to, and the lower end of the hysteresis, lie beyond "
           "the cubic model: they need the large-amplitude model (issue 8, next section: with "
           "the loads following the deformed surface the onset turns out supercritical, and the "
           "cubic model's subcriticality comes from its linearised interface). The paper's bounded "
           "LCO with both nonlinearities could not have come from the correct cubic terms "
           "(see the inertia diagnosis in docs/theory.md).")
    pg.figure("branches", "LCO branches of the ROM (solid stable, dashed unstable) with the ROM "
              "time-marching sweeps (squares) and the experiment's speeds.")


def _sec_large_amplitude(pg: Page) -> None:
    pg.h2("large_amplitude", "Beyond the paper: large-amplitude model, speed sweeps up and down")
    names = pg.n("large_amplitude_variants")
    if not names:
        pg.p("Not in this report: the package has no precomputed sweep file "
             "(<code>flagflutter/data/large_amplitude_sweep.json</code>, written by "
             "<code>python scripts/large_amplitude_sweep.py</code>).")
        return
    pg.p("<b>Precomputed</b> (not produced by this run; the 3D sweeps take hours): "
         "<code>flagflutter/data/large_amplitude_sweep.json</code>, written by "
         f"<code>{_e(pg.n('large_amplitude_command') or 'scripts/large_amplitude_sweep.py')}"
         f"</code> (flagflutter {_e(pg.n('large_amplitude_version'))}, "
         f"{_e(pg.n('large_amplitude_date'))}). The geometrically exact plate in the vortex "
         "lattice that follows it (docs/large_amplitude.md), marched at each speed from the "
         "previous speed's final state with a fresh wake, re-seeded at w/L = initial amplitude "
         "after a decay (docs/large_amplitude_cli.md).")
    if not pg.n("large_amplitude_case_matches"):
        pg.warn("The precomputed sweeps were computed for another case than this report's; "
                "they are shown for the case they were computed for.")
    jump = pg.r("experiment_jump_speed_m_s")
    low = pg.r("experiment_large_lco_lowest_speed_m_s")
    small = pg.r("experiment_small_lco_speeds_m_s") or []
    rows = []
    for k in range(1, len(names) + 1):
        pre = f"large_amplitude_v{k}"
        ratio = pg.n(f"{pre}_largest_jump_up_ratio")
        rows.append(
            f"<tr><td>{_e(pg.n(pre + '_label'))}</td><td class='n'>{pg.f(pre + '_onset_up_m_s')}"
            f"</td><td class='n'>{pg.f(pre + '_largest_jump_up_m_s')} "
            f"(x {_fmt(ratio, 3)})</td><td class='n'>{pg.f(pre + '_lowest_down_m_s')}</td>"
            f"<td class='n'>{pg.f(pre + '_largest_rms')}</td>"
            f"<td class='n'>{pg.f(pre + '_stopped_runs')} of {pg.f(pre + '_runs')}</td></tr>")
    pg.p("Oscillating: a run whose r.m.s. trailing-edge w/L at its end is at least the sweep's "
         "seed amplitude; decays and the slow transients near the onset that have not grown to "
         "the seed's size do not count (faded points in the figure are runs not steady at "
         "their end: a longer duration would settle them). The jump is the largest ratio of "
         "the r.m.s. between consecutive up-sweep speeds into an oscillating run (from the "
         "seed's size when the run before had decayed).")
    pg.raw("<table><tr><th>variant</th><th>first oscillation, up (m/s)</th>"
           "<th>largest rise of r.m.s. between speeds, up (m/s)</th>"
           "<th>lowest oscillation kept, down (m/s)</th><th>largest r.m.s. w/L</th>"
           "<th>stopped runs</th></tr>" + "".join(rows)
           + f"<tr><td>experiment</td><td class='n'>{_fmt(min(small) if small else None)} "
           f"(small LCO)</td><td class='n'>{_fmt(jump)}</td><td class='n'>{_fmt(low)}</td>"
           "<td></td><td></td></tr></table>")
    same = []
    for k in range(1, len(names) + 1):
        pre = f"large_amplitude_v{k}"
        d = pg.n(f"{pre}_up_down_largest_difference")
        if d is not None:
            same.append(f"{_e(pg.n(pre + '_label'))}: {_fmt(100 * d, 2)} % at "
                        f"{pg.f(pre + '_up_down_compared')} speeds")
    if same:
        pg.p("Up against down where both runs ended on a steady cycle (largest relative "
             "difference of the r.m.s.; a hysteresis band would show as a speed with a cycle "
             "on the way down and none, or a smaller one, on the way up): " + "; ".join(same)
             + ".")
    pg.why("What the large-amplitude model says (docs/large_amplitude.md): with the exact plate "
           "and the loads following the deformed surface the onset is supercritical -- one "
           "cycle at each speed, the same up and down, growing smoothly from U_f: no jump and "
           "no hysteresis, unlike the experiment. With the paper's linearised interface "
           "(Eqs. 5 and 23: vertical loads) on the same exact plate the motion jumps at the "
           "onset to an irregular flapping and keeps it far below U_f: the cubic model's "
           "subcritical onset comes from the interface it linearises. The experiment's "
           "hysteresis is attributed in the flag literature to the plates' flatness defects "
           "(Eloy, Kofman & Schouveiler 2012), which this spanwise-uniform model does not "
           "have.")
    pg.figure("large_amplitude", "Large-amplitude sweeps: r.m.s. trailing-edge w/L and "
              "frequency against U (filled triangles up-sweep, open down-sweep, crosses runs "
              "that stopped) with the experiment's jump, lower end and small-LCO speeds.")


def _sec_units(pg: Page) -> None:
    pg.h2("units", "Units and nondimensional quantities")
    pg.raw(
        "<ul><li>Deflections are w/L (panel length L = 0.27 m for the paper case), positions "
        "x/L from the clamp; r.m.s. and peak values are of w/L at the trailing edge x = L unless "
        "stated.</li><li>Time scale tau = sqrt(m_p L^4 / D) = "
        f"{pg.f('time_scale_s')} s, D = E h^3 / (12 (1 - nu^2)) = {pg.f('bending_stiffness_n_m')} "
        f"N m, m_p = rho_m h = {pg.f('mass_per_area_kg_m2')} kg/m^2.</li>"
        "<li>Eigenvalues s = ln(z) / dt of the discrete-time system (1/s): damping Re(s) "
        "(negative is damped), frequency Im(s) / 2 pi (Hz).</li>"
        "<li>Reduced velocity U* = U L sqrt(m_p / D); mass ratio rho L / (rho_m h).</li>"
        "<li>Forced response: Q_i = (F L^2 / D) phi_i(1) cos(omega t), F a trailing-edge line "
        "force per unit span; the paper's f0 is read as F L^2 / D.</li>"
        "<li>Frequencies in Hz (the paper writes omega for frequencies in Hz).</li>"
        "<li>Speeds are also compared as U / U_f of the same model, since U_f depends on the "
        "discretisation.</li></ul>")


SETTINGS_NOTES = {
    True: ("<b>Quick run.</b> Coarser than the full run: forced sweeps in steps of 0.25 Hz "
           "with 2 s per frequency (full: 0.1 Hz, 5 s; paper: 0.1 Hz, about 20 s), LCO sweeps "
           "every 1 m/s for 10 s each and only n_x = 2, 3 (full: every 0.25 m/s, 20 s, n_x = 2-5), "
           "lattice convergence up to 120 x 10 (full: 240 x 20), Fig. 5 for n_x = 2-5 with the "
           "full model only (full: 2-6, full model and ROM), 20 s LCO runs (full: 30 s), no "
           "full-model LCO runs, a shorter subcritical probe."),
    False: ("<b>Full run.</b> Forced sweeps in steps of 0.1 Hz (the paper's) with 5 s per "
            "frequency, the last second measured (paper: about 20 s; after a step the response "
            "settles to 0.1 % within about 3 s except near a jump, see "
            "flagflutter.cubic.forced), LCO runs of 30 s at 30 m/s and 1.017 U_f with the ROM "
            "and the full model, LCO sweeps every 0.25 m/s for 20 s each for n_x = 2-5, lattice "
            "convergence up to 240 x 20."),
}


def _sec_settings(pg: Page, quick, stage_info, timings, total, files, case_toml) -> None:
    pg.h2("settings", "Settings, timings and data")
    pg.p(SETTINGS_NOTES[bool(quick)])
    rows = []
    by = {t.stage: t for t in timings}
    for spec, meta in stage_info:
        t = by.get(spec.id)
        took = "cached" if t is not None and t.cached else (
            f"{t.seconds:.1f} s" if t is not None else "-")
        comp = meta.get("seconds")
        opts = json.dumps(jsonable(spec.options))
        if len(opts) > 300:
            opts = opts[:297] + "..."
        rows.append(f"<tr><td>{_e(spec.id)}</td><td>{_e(spec.title)}</td><td class='n'>{took}</td>"
                    f"<td class='n'>{_fmt(comp, 3)}</td><td><small><code>{_e(opts)}</code>"
                    f"</small></td></tr>")
    for t in timings:
        if t.stage in ("figures", "page"):
            rows.append(f"<tr><td>{t.stage}</td><td>{_e(t.title)}</td><td class='n'>"
                        f"{t.seconds:.1f} s</td><td></td><td></td></tr>")
    pg.raw("<table><tr><th>stage</th><th>what</th><th>this run</th><th>computed in (s)</th>"
           "<th>options</th></tr>" + "".join(rows) + "</table>")
    pg.p(f"Total wall time of this run: {total:.1f} s. Stages are cached in <code>cache/</code> "
         "by the hash of the case, the stage options and the package version: running the same "
         "command again reuses them.")
    items = []
    for f in files.values():
        csv = ", ".join(f"<a href='data/{_e(c)}'>{_e(c)}</a>" for c in f["csv"])
        items.append(f"<li><a href='data/{_e(f['netcdf'])}'>{_e(f['netcdf'])}</a> ({csv})</li>")
    pg.raw("<details><summary>data files (NetCDF with units and descriptions; CSV)</summary><ul>"
           + "".join(items) + "</ul></details>")
    pg.raw("<details><summary>the case (<a href='case.toml'>case.toml</a>)</summary><pre>"
           + _e(case_toml) + "</pre></details>")
    pg.p("<a href='summary.json'>summary.json</a>: every headline number, ours "
         "(<code>ours.*</code>)"
         ", the paper's (<code>paper.*</code>), the experiment's (<code>experiment.*</code>) and "
         "the relative deviations (<code>deviation.*</code>); <a href='timings.json'>"
         "timings.json</a>.")


def _sec_refs(pg: Page) -> None:
    pg.h2("references", "Reference values used (data/paper_reference.toml)")
    rows = "".join(
        f"<tr><td><code>{_e(r.name)}</code></td><td class='n'>{_fmt(r.value)}</td>"
        f"<td>{_e(r.unit)}</td><td>{_e(r.source)}</td><td><small>{_e(r.quote)}</small></td></tr>"
        for r in pg.refs.values())
    pg.raw("<details><summary>all reference values with their source</summary><table><tr>"
           "<th>name</th><th>value</th><th>unit</th><th>source</th><th>quote</th></tr>" + rows
           + "</table></details>")


def write_page(path: Path, *, data, nums, refs, summary, figures, failed, files, case_toml,
               quick, stage_info, timings, total_seconds, precomputed) -> None:
    """Write ``index.html``."""
    from flagflutter import __version__

    pg = Page(nums, refs, figures, failed)
    pg.options = {spec.id: dict(spec.options) for spec, _meta in stage_info}
    _sec_modes(pg)
    _sec_lattice(pg)
    _sec_forced(pg)
    _sec_flutter(pg)
    _sec_nx(pg)
    _sec_convergence(pg, precomputed)
    _sec_2d(pg)
    _sec_lco(pg)
    _sec_sweeps(pg)
    _sec_exp(pg)
    _sec_runaway(pg)
    _sec_branches(pg)
    _sec_large_amplitude(pg)
    _sec_units(pg)
    _sec_settings(pg, quick, stage_info, timings, total_seconds, files, case_toml)
    _sec_refs(pg)
    nav = "".join(f"<a href='#{a}'>{_e(t.split(' (')[0])}</a>" for a, t in pg.toc)
    head = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>flagflutter reproduce: {_e(nums.get('case_name', ''))}</title>"
        f"<style>{CSS}</style></head><body>"
        f"<h1>Tang, Yamamoto &amp; Dowell (2003), reproduced by flagflutter {_e(__version__)}</h1>"
        f"<p><small>{_e(CITATION)}. Case '{_e(summary.get('run.case_name'))}' "
        f"(hash {_e(summary.get('run.case_hash'))}), {'quick' if quick else 'full'} run. "
        "Every number marked 'ours' was computed by this run; the paper's numbers are the text's "
        "(not digitised from figures), with their source. Deviations: green within 2 %, red "
        "beyond 10 %.</small></p>"
    )
    if failed:
        pg.parts.insert(0, '<div class="warn">Some figures could not be drawn: '
                        + _e(", ".join(failed)) + "</div>")
    body = head + f"<nav>{nav}</nav>" + "\n".join(pg.parts) + "</body></html>\n"
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text(body, "utf-8")
    tmp.replace(path)
