"""The report page (``index.html``): the run's results, prepared for the page's templates.

The page is one HTML file with inline CSS and no scripts or remote resources; it links the
figures (``figures/*.png``, ``*.svg``) and data files (``data/*``) of the same folder. For each
result of the paper it shows the figure, the paper's number beside ours, the deviation, and why
they differ. Every number of ours comes from the run (the stages' headline numbers); the paper's
come from ``data/paper_reference.toml`` with their source.

The markup and the text are Jinja2 templates (``templates/``, autoescaped): ``index.html.j2``
is the page, ``sections/*.html.j2`` its sections, ``macros.html.j2`` the blocks they share
(figure, comparison table, "why they differ", warning). This module gathers what each section
shows (one ``_sec_*`` function a section, in page order) and renders them; numbers are written
by the filters of :mod:`flagflutter.report.formatting`.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup

from flagflutter.report.cache import jsonable
from flagflutter.report.flag_section import add_flag_section
from flagflutter.report.formatting import deviation, fmt, fnum, pct
from flagflutter.report.labels import VARIANT_LABEL
from flagflutter.report.reference import CITATION, Reference

__all__ = ["Page", "write_page"]

VARIANTS = ("full", "stiffness", "inertia", "none")
"""The structural variants in the order of the page's tables."""


def _oneline(text: str) -> Markup:
    """``text`` (markup) with every run of white space made one space, stripped."""
    return Markup(" ".join(str(text).split()))


@functools.cache
def environment() -> Environment:
    """The Jinja2 environment of the page's templates (autoescaped, undefined names fail)."""
    env = Environment(loader=PackageLoader("flagflutter.report", "templates"), autoescape=True,
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                      keep_trailing_newline=True)
    env.filters.update(fmt=fmt, oneline=_oneline)
    env.globals.update(pct=pct, deviation_of=deviation)
    return env


@dataclass(frozen=True)
class FigureRef:
    """A figure of the page: its file stem, or the reason it could not be drawn."""

    key: str
    stem: str | None
    error: str = ""


class Page:
    """The run's results as the sections read them, and the sections rendered so far.

    Parameters
    ----------
    nums : dict
        The run's headline numbers.
    refs : dict of str to Reference
        The reference values of the paper and the experiment.
    figures : dict of str to str
        Figure key -> file stem, for the figures drawn.
    failed : dict of str to str
        Figure key -> error, for the figures that could not be drawn.

    Attributes
    ----------
    parts : list of Markup
        Per section, its heading and its body, in page order.
    toc : list of (str, str)
        Per section, its anchor and title.
    options : dict
        Stage id -> the stage's options (the sections quote some settings).
    """

    def __init__(self, nums: Mapping[str, Any], refs: Mapping[str, Reference],
                 figures: Mapping[str, str], failed: Mapping[str, str]):
        self.nums, self.refs, self.figures, self.failed = nums, refs, figures, failed
        self.parts: list[Markup] = []
        self.toc: list[tuple[str, str]] = []
        self.options: dict[str, dict[str, Any]] = {}

    def n(self, key: str) -> Any:
        """Our number ``key`` (None when the run has none)."""
        return self.nums.get(key)

    def r(self, key: str) -> Any:
        """The reference value ``key`` (None when there is none)."""
        ref = self.refs.get(key)
        return None if ref is None else ref.value

    def figure(self, key: str) -> FigureRef:
        """Figure ``key``: drawn, or why not."""
        return FigureRef(key, self.figures.get(key),
                         self.failed.get(key, "the stage it needs did not run"))

    def section(self, anchor: str, title: str, template: str, **context: Any) -> None:
        """Render ``sections/<template>.html.j2`` with ``context`` and add it with its heading.

        The template sees ``n``, ``r``, ``refs`` and ``fig`` (:meth:`n`, :meth:`r`,
        :attr:`refs`, :meth:`figure`) besides ``context``.
        """
        env = environment()
        self.toc.append((anchor, title))
        self.parts.append(env.get_template("macros.html.j2").module.heading(anchor, title))
        body = env.get_template(f"sections/{template}.html.j2").render(
            n=self.n, r=self.r, refs=self.refs, fig=self.figure, **context)
        self.parts.append(Markup(body.strip()))


# ---------------------------------------------------------------------------------------------
# sections, in page order


def _sec_modes(pg: Page) -> None:
    pg.section("modes", "Natural frequencies and mode shapes (Sect. 4)", "modes")


def _sec_lattice(pg: Page) -> None:
    pg.section("lattice", "The vortex lattice (Sect. 2.1, Fig. 1)", "lattice",
               dx_mm=1000 * (pg.n("dx_m") or math.nan))


@dataclass(frozen=True)
class _Shift:
    """The shift of a variant's forced-response peak from the linear peak, ours and the paper's."""

    variant: str
    label: str
    ours: float | None = None
    paper: float | None = None
    agreement: str = ""


def _peak_shift(pg: Page, variant: str) -> _Shift:
    lin = fnum(pg.n("forced_none_peak_frequency_hz"))
    paper_lin = fnum(pg.r("forced_peak_none_hz"))
    ours = fnum(pg.n(f"forced_{variant}_peak_frequency_hz"))
    paper = fnum(pg.r(f"forced_peak_{variant}_hz"))
    label = VARIANT_LABEL[variant]
    if ours is None or paper is None or lin is None or paper_lin is None:
        return _Shift(variant, label)
    d_o, d_p = ours - lin, paper - paper_lin
    agree = "same direction" if d_o * d_p > 0 else (
        "no shift resolved" if abs(d_o) < 1e-9 else "opposite direction")
    return _Shift(variant, label, d_o, d_p, agree)


def _sec_forced(pg: Page) -> None:
    pg.section("fig3", "Forced response without air (Sect. 4.1.1, Fig. 3)", "forced",
               jumps={v: pg.n(f"forced_{v}_jump_frequencies_hz") for v in VARIANTS},
               shifts=[_peak_shift(pg, v) for v in ("stiffness", "inertia", "full")],
               step_hz=pg.options.get("forced_full", {}).get("step_hz"))


def _sec_flutter(pg: Page) -> None:
    pg.section("fig4", "Linear flutter: damping and root locus (Sect. 4.1.2, Fig. 4)", "flutter")


def _sec_nx(pg: Page) -> None:
    rows = []
    nx = 2
    while f"nx{nx}_flutter_full_speed_m_s" in pg.nums:
        p = f"nx{nx}_flutter"
        rows.append(dict(nx=nx, full_speed=pg.n(f"{p}_full_speed_m_s"),
                         full_frequency=pg.n(f"{p}_full_frequency_hz"),
                         rom_speed=pg.n(f"{p}_rom_speed_m_s"),
                         rom_frequency=pg.n(f"{p}_rom_frequency_hz")))
        nx += 1
    pg.section("fig5", "Flutter against the number of structural modes (Sect. 4.1.2, Fig. 5)",
               "flutter_nx", rows=rows)


def _sec_convergence(pg: Page) -> None:
    pg.section("convergence", "Lattice convergence of the flutter speed", "convergence")


def _sec_2d(pg: Page) -> None:
    exp = pg.r("experiment_small_lco_speeds_m_s")
    pg.section("aero2d", "2D theory against the 3D lattice and the experiment (Sect. 5)",
               "aero2d", onset=min(exp) if exp else None)


def _lco_runs(pg: Page) -> list[dict[str, Any]]:
    """The LCO runs of the run (ROM, then full model; per variant at U and at U / U_f)."""
    rows = []
    for aero in ("rom", "full"):
        for v in VARIANTS:
            for tag in ("u", "ratio"):
                p = f"lco_{aero}_{v}_{tag}"
                if f"{p}_outcome" not in pg.nums:
                    continue
                rows.append(dict(aero=aero, variant=v, outcome=pg.n(f"{p}_outcome"),
                                 speed=pg.n(f"{p}_speed_m_s"),
                                 speed_ratio=pg.n(f"{p}_speed_ratio"),
                                 rms=pg.n(f"{p}_rms_w_over_l"), peak=pg.n(f"{p}_peak_w_over_l"),
                                 frequency=pg.n(f"{p}_frequency_hz"),
                                 divergence_time=pg.n(f"{p}_divergence_time_s")))
    return rows


def _sec_lco(pg: Page) -> None:
    ratio = (pg.r("lco_speed_m_s") or math.nan) / (pg.r("flutter_speed_m_s") or math.nan)
    rs_u = fnum(pg.n("lco_rom_stiffness_u_rms_w_over_l"))
    rs_p = fnum(pg.r("lco_rms_stiffness"))
    f_l = fnum(pg.n("lco_rom_stiffness_ratio_frequency_hz"))
    f_f = fnum(pg.n("lco_rom_flutter_frequency_hz"))
    pg.section("fig15", "LCO at 30 m/s: time history and FFT (Sect. 4.2.2, Figs. 15, 16, 18)",
               "lco", ratio=ratio, runs=_lco_runs(pg),
               rms_times=rs_u / rs_p if rs_u and rs_p else None,
               side=("above" if f_l > f_f else "below") if f_l and f_f else "(not available)",
               lco_frequency=f_l, flutter_frequency=f_f)


def _sec_sweeps(pg: Page) -> None:
    rows = []
    for k in sorted(pg.nums):
        if k.startswith("sweep_stiffness_nx") and k.endswith("_flutter_speed_m_s"):
            nx = k[len("sweep_stiffness_nx"):].split("_")[0]
            p = f"sweep_stiffness_nx{nx}"
            rows.append(dict(nx=nx, flutter_speed=pg.n(f"{p}_flutter_speed_m_s"),
                             lco_runs=pg.n(f"{p}_lco_runs"), top_speed=pg.n(f"{p}_top_speed_m_s"),
                             top_peak=pg.n(f"{p}_top_peak_w_over_l"),
                             top_frequency=pg.n(f"{p}_top_frequency_hz")))
    pg.section("fig17", "LCO against speed for several n_x (Sect. 4.2.2, Fig. 17)", "sweeps",
               rows=rows)


def _sec_exp(pg: Page) -> None:
    pg.section("fig19", "Theory and experiment: amplitude and frequency against speed "
               "(Sect. 4.2.3, Figs. 19, 20)", "experiment")


def _sec_runaway(pg: Page) -> None:
    pg.section("runaway", "Evidence: the runaway with the inertia nonlinearity", "runaway")


def _sec_branches(pg: Page, data: Mapping[str, Any] | None = None) -> None:
    from flagflutter.report.large_amplitude_branch_section import la_branch_context

    pg.section("branches", "Beyond the paper: limit-cycle branches, stability and the jump",
               "branches", **la_branch_context(pg.nums, data, pg.refs))


_SWEEP_NUMBERS = ("label", "chordwise", "spanwise", "wake_rows", "modes", "dt_s",
                  "duration_per_speed_s", "initial_amplitude", "coarse", "march_options",
                  "speed_ratios", "flutter_speed_m_s", "flutter_frequency_hz", "speeds_m_s",
                  "runs", "onset_up_m_s", "lowest_down_m_s", "lowest_speed_m_s",
                  "largest_rise_up_m_s", "largest_rise_up_from_m_s", "largest_rise_up_ratio",
                  "largest_rms", "oscillating_runs", "stopped_runs", "up_down_compared_m_s",
                  "up_down_largest_difference", "up_down_largest_difference_m_s",
                  "up_down_hysteresis_m_s", "up_down_undecided_m_s", "unsettled_speeds_m_s",
                  "unsettled_directions", "unsettled_outcomes", "tol", "conclusion",
                  "conclusion_kind", "steps", "sweep_seconds", "cost_per_step_seconds")
"""The numbers of a large-amplitude sweep variant the section shows."""

_VERDICTS = (("up_down_agree_m_s", "agree"), ("up_down_differ_m_s", "differ"),
             ("up_down_decay_m_s", "both decay"), ("up_down_hysteresis_m_s", "hysteresis"),
             ("up_down_undecided_m_s", "undecided"))


def _la_table(ds: Any, nums: Mapping[str, Any], prefix: str) -> list[dict[str, Any]]:
    """Per speed (ascending): the up and the down run (outcome, r.m.s., frequency) and the
    verdict of their comparison (:func:`~flagflutter.large_amplitude.sweep_rules.
    compare_up_down`)."""
    verdict = {float(u): name for key, name in _VERDICTS for u in nums.get(prefix + key) or []}
    runs: dict[float, dict[str, Any]] = {}
    for k in range(ds.sizes["run"]):
        u = float(ds["speed"].values[k])
        row = runs.setdefault(u, dict(speed=u, up=None, down=None, verdict=verdict.get(u, "")))
        rms, f = float(ds["rms"].values[k]), float(ds["frequency"].values[k])
        row[str(ds["direction"].values[k])] = dict(
            outcome=str(ds["outcome"].values[k]), rms=None if math.isnan(rms) else rms,
            frequency=None if math.isnan(f) else f,
            growth=fnum(float(ds["growth_rate"].values[k])))
    return [runs[u] for u in sorted(runs)]


def _sec_large_amplitude(pg: Page, data: Mapping[str, Any] | None = None) -> None:
    from flagflutter.report.large_amplitude_stage import VARIANTS as LA

    data = data or {}
    small = pg.r("experiment_small_lco_speeds_m_s") or []
    variants = []
    for v in LA:
        p = f"large_amplitude_{v}_"
        if pg.n(p + "label") is None:
            continue
        row = {key: pg.n(p + key) for key in _SWEEP_NUMBERS}
        row["id"] = v
        ds = data.get(f"large_amplitude_{v}")
        row["table"] = _la_table(ds, pg.nums, p) if ds is not None else []
        row["unsettled"] = list(zip(row["unsettled_speeds_m_s"] or [],
                                    row["unsettled_directions"] or [],
                                    row["unsettled_outcomes"] or [], strict=False))
        variants.append(row)
    pg.section("large_amplitude",
               "Beyond the paper: large-amplitude model, speed sweeps up and down",
               "large_amplitude", variants=variants,
               experiment_onset=min(small) if small else None)


def _sec_units(pg: Page) -> None:
    pg.section("units", "Units and nondimensional quantities", "units")


def _stage_rows(stage_info: Iterable[tuple[Any, dict[str, Any]]],
                timings: Iterable[Any]) -> list[dict[str, Any]]:
    """Per stage: id, title, how this run got it, the seconds it took to compute, options."""
    by = {t.stage: t for t in timings}
    rows = []
    for spec, meta in stage_info:
        t = by.get(spec.id)
        took = "cached" if t is not None and t.cached else (
            f"{t.seconds:.1f} s" if t is not None else "-")
        if t is not None and getattr(t, "error", ""):
            took = f"failed after {t.seconds:.1f} s"
        opts = json.dumps(jsonable(spec.options))
        if len(opts) > 300:
            opts = opts[:297] + "..."
        rows.append(dict(id=spec.id, title=spec.title, took=took,
                         computed_s=meta.get("seconds"), options=opts))
    return rows


def _sec_settings(pg: Page, quick: bool, stage_info, timings, total: float,
                  files: Mapping[str, dict[str, Any]], case_toml: str) -> None:
    timings = list(timings)
    pg.section("settings", "Settings, timings and data", "settings", quick=bool(quick),
               stages=_stage_rows(stage_info, timings),
               steps=[t for t in timings if t.stage in ("figures", "page")],
               total_seconds=total, files=list(files.values()), case_toml=case_toml)


def _sec_refs(pg: Page) -> None:
    pg.section("references", "Reference values used (data/paper_reference.toml)", "references")


def write_page(path: Path, *, data, nums, refs, summary, figures, failed, files, case_toml,
               quick, stage_info, timings, total_seconds,
               stages_failed: Mapping[str, str] | None = None) -> None:
    """Write ``index.html``.

    Parameters
    ----------
    path : Path
        The page's file.
    data : dict
        The run's datasets (the large-amplitude section tabulates its sweeps' runs; the
        branches section reads the lattice and the branches' attributes).
    nums, refs : dict
        The run's headline numbers and the reference values.
    summary : dict
        ``summary.json`` (the page quotes the run's case name and hash).
    figures, failed : dict
        Figure key -> file stem; figure key -> why it could not be drawn.
    files : dict
        Data files: per dataset, ``netcdf`` (file name) and ``csv`` (file names).
    case_toml : str
        The case, as ``case.toml``.
    quick : bool
        Whether this was a quick run.
    stage_info : list of (StageSpec, dict)
        The stages of the run with their stored metadata (``seconds``).
    timings : list of StageTiming
        This run's timings, the stages' and the figures' and page's.
    total_seconds : float
        Wall time of the run.
    stages_failed : dict, optional
        Stage id -> error, for the stages that raised (a warning at the top of the page).
    """
    from flagflutter.version import __version__

    pg = Page(nums, refs, figures, failed)
    pg.options = {spec.id: dict(spec.options) for spec, _meta in stage_info}
    _sec_modes(pg)
    _sec_lattice(pg)
    _sec_forced(pg)
    _sec_flutter(pg)
    _sec_nx(pg)
    _sec_convergence(pg)
    _sec_2d(pg)
    _sec_lco(pg)
    _sec_sweeps(pg)
    _sec_exp(pg)
    _sec_runaway(pg)
    _sec_branches(pg, data)
    _sec_large_amplitude(pg, data)
    add_flag_section(pg)
    _sec_units(pg)
    _sec_settings(pg, quick, stage_info, timings, total_seconds, files, case_toml)
    _sec_refs(pg)
    page = environment().get_template("index.html.j2").render(
        case_name=nums.get("case_name", ""), version=__version__, citation=CITATION,
        summary=summary, quick=quick, toc=pg.toc, failed=list(failed), parts=pg.parts,
        stages_failed=dict(stages_failed or {}))
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text(page, "utf-8")
    tmp.replace(path)
