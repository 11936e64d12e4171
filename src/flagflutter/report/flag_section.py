"""The report's "flag literature" section and its summary keys, from the flag stages' numbers.

Everything here is a function of the run's numbers (:mod:`.flag_stages`) and of
:mod:`.flag_literature` (the references searched; no published value could be read): the tables,
the two qualitative checks of Eloy, Souilliez & Schouveiler (2007) evaluated on the run's own
U*_c, the verdict of the 2D limit-cycle sweep, and ``summary.json``'s ``flag_literature.*`` keys.

The checks (docs/flag_literature.md, "Finite against infinite span"), on the M* run both in 2D
and at the case's H*, with the ratio R = U*_c(H*) / U*_c(2D) on the finest lattices:

* **finite span more stable for M* >= 0.05**: holds if R > 1 at every such M*;
* **its failure below M* ~ 0.03**: at the M* < 0.03 run, R < 1 is "fails beyond the lattice
  error" when 1 - R exceeds the 3D lattice's relative change between its last two lattices,
  "fails within the lattice error" otherwise; R > 1 means the failure is not seen at this H*.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from flagflutter.report.flag_literature import PUBLISHED, QUALITATIVE, REFERENCES, SEARCHED

__all__ = ["MSTAR_FAIL", "MSTAR_HOLD", "add_flag_section", "flag_checks", "flag_summary",
           "span_ratios"]

MSTAR_HOLD = 0.05
"""From this M* up, docs/flag_literature.md found the finite-span flag more stable."""
MSTAR_FAIL = 0.03
"""Below this M*, docs/flag_literature.md found it less stable (at H* = 2)."""


def _get(nums: Mapping[str, Any], key: str) -> list:
    return list(nums.get(key) or [])


def span_ratios(nums: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Per M* run in 2D and at the case's H* (within 0.1 %): both U*_c, their ratio, and the 3D
    lattice's relative change between its last two lattices."""
    m2, u2 = _get(nums, "flag_2d_mass_ratios"), _get(nums, "flag_2d_ustar_c")
    m3, u3 = _get(nums, "flag_3d_mass_ratios"), _get(nums, "flag_3d_ustar_c")
    c3 = _get(nums, "flag_3d_relative_change_last_two")
    out = []
    for k, m in enumerate(m3):
        j = next((i for i, x in enumerate(m2) if abs(math.log(x / m)) < 1e-3), None)
        if j is None or u2[j] is None or u3[k] is None:
            continue
        out.append(dict(mass_ratio=m, two_d=u2[j], three_d=u3[k], ratio=u3[k] / u2[j],
                        lattice_change=abs(c3[k]) if k < len(c3) and c3[k] is not None
                        else None))
    return out


def _fmt_list(values: list[float]) -> str:
    return ", ".join(f"{v:.3g}" for v in values)


def flag_checks(nums: Mapping[str, Any]) -> dict[str, Any]:
    """The two qualitative checks on the run's numbers: verdicts, the M* and ratios behind
    them, and one sentence each (module docstring)."""
    h = nums.get("flag_3d_aspect_ratio")
    rows = span_ratios(nums)
    out: dict[str, Any] = {"aspect_ratio": h}
    if h is None or not rows:
        why = ("the case is 2D (infinite span): no finite span to compare"
               if h is None else "no M* with a threshold both in 2D and at the case's span")
        out.update(hold_verdict="not evaluated", fail_verdict="not evaluated",
                   hold_sentence=f"Not evaluated: {why}.", fail_sentence=f"Not evaluated: {why}.")
        return out
    hold = [r for r in rows if r["mass_ratio"] >= MSTAR_HOLD]
    bad = [r for r in hold if r["ratio"] <= 1.0]
    out["hold_mass_ratios"] = [r["mass_ratio"] for r in hold]
    out["hold_ratios"] = [r["ratio"] for r in hold]
    if not hold:
        out["hold_verdict"] = "not evaluated"
        out["hold_sentence"] = f"Not evaluated: no M* >= {MSTAR_HOLD:g} in the run."
    elif not bad:
        out["hold_verdict"] = "holds"
        out["hold_sentence"] = (
            f"Holds at H* = {h:g}: at every M* >= {MSTAR_HOLD:g} run "
            f"({_fmt_list(out['hold_mass_ratios'])}) U*_c(H*) / U*_c(2D) = "
            f"{_fmt_list(out['hold_ratios'])}, all above 1.")
    else:
        out["hold_verdict"] = "fails"
        out["hold_sentence"] = (
            f"Fails at H* = {h:g} at M* = {_fmt_list([r['mass_ratio'] for r in bad])} "
            f"(ratio {_fmt_list([r['ratio'] for r in bad])}); above 1 at the other M* >= "
            f"{MSTAR_HOLD:g}.")
    low = [r for r in rows if r["mass_ratio"] < MSTAR_FAIL]
    out["fail_mass_ratios"] = [r["mass_ratio"] for r in low]
    out["fail_ratios"] = [r["ratio"] for r in low]
    if not low:
        out["fail_verdict"] = "not evaluated"
        out["fail_sentence"] = f"Not evaluated: no M* < {MSTAR_FAIL:g} in the run."
        return out
    parts, verdicts = [], []
    for r in low:
        err = r["lattice_change"]
        if r["ratio"] >= 1.0:
            v, text = "not seen", "finite span more stable"
        elif err is not None and 1.0 - r["ratio"] > err:
            v, text = "fails beyond the lattice error", "finite span less stable"
        else:
            v, text = "fails within the lattice error", "finite span less stable"
        verdicts.append(v)
        change = "-" if err is None else f"{100 * err:.2g} %"
        parts.append(f"M* = {r['mass_ratio']:.3g}: ratio {r['ratio']:.3f} ({text}; 3D lattice "
                     f"change {change}): {v}")
    out["fail_verdicts"] = verdicts
    worst = ("fails beyond the lattice error" if "fails beyond the lattice error" in verdicts
             else "fails within the lattice error" if "fails within the lattice error" in verdicts
             else "not seen")
    out["fail_verdict"] = worst
    out["fail_sentence"] = f"At H* = {h:g}, below M* = {MSTAR_FAIL:g}: " + "; ".join(parts) + "."
    return out


def lco_conclusion(nums: Mapping[str, Any]) -> str:
    """One sentence on the 2D limit-cycle sweep, from its numbers."""
    p = "flag_lco_"
    uc = nums.get(p + "ustar_c")
    if uc is None:
        return str(nums.get(p + "conclusion") or "The 2D limit-cycle stage did not run.")
    verdicts = dict(zip(_get(nums, p + "compared_ustar"), _get(nums, p + "verdicts"),
                        strict=False))
    by = {v: [u for u, x in verdicts.items() if x == v]
          for v in ("hysteresis", "differ", "agree", "decay", "undecided")}
    seed = nums.get(p + "seed") or 0.0
    up = list(zip(_get(nums, p + "up_ustar"), _get(nums, p + "up_rms"),
                  _get(nums, p + "up_outcome"), _get(nums, p + "up_growth_per_tau"),
                  strict=False))
    osc = [u for u, a, o, _g in up if a is not None and a >= seed and o != "diverged"]
    s = (f"Linear onset of this lattice U*_c = {uc:.3f}. Up-sweep oscillating at U* = "
         f"{_fmt_list(osc) if osc else 'none'}")
    if up:
        u, a, o, g = up[-1]
        state = ("settled on its cycle" if o == "lco" else
                 f"still growing ({g:+.3g} / tau)" if g is not None and g > 0 else
                 f"not settled ({o})")
        s += f"; the top speed's run (U* = {u:.4g}) ended {state}"
    s += ". "
    if by["hysteresis"] or by["differ"]:
        both = _fmt_list(by["hysteresis"] + by["differ"])
        s += f"Up and down differ (hysteresis) at U* = {both}. "
    if by["agree"]:
        s += (f"Up and down agree at U* = {_fmt_list(by['agree'])}: no hysteresis where both "
              "settled. ")
    if by["decay"]:
        s += (f"Both legs decay at U* = {_fmt_list(by['decay'])}: the oscillation brought down "
              "from above does not persist there (no hysteresis at that speed). ")
    if not any(by[v] for v in ("hysteresis", "differ", "agree", "decay")):
        s += "No speed where both legs settled or both decay: hysteresis not decided. "
    if by["undecided"]:
        s += f"Undecided (a run not settled) at U* = {_fmt_list(by['undecided'])}."
    return s.strip()


def flag_summary(nums: Mapping[str, Any]) -> dict[str, Any]:
    """``summary.json``'s ``flag_literature.*`` keys: every number of the flag stages (the
    ``flag_`` prefix dropped, timings left out), the checks, the LCO verdict and the literature
    searched. Empty when the run had no flag stage."""
    from flagflutter.report.cache import jsonable

    keys = [k for k in nums if k.startswith("flag_") and not k.endswith("_seconds")]
    if not keys:
        return {}
    out = {f"flag_literature.{k[len('flag_'):]}": jsonable(nums[k]) for k in sorted(keys)}
    for k, v in flag_checks(nums).items():
        out[f"flag_literature.check_{k}"] = jsonable(v)
    out["flag_literature.lco_conclusion"] = lco_conclusion(nums)
    out["flag_literature.published_values"] = [
        dict(mass_ratio=v.mass_ratio, aspect_ratio=v.aspect_ratio, quantity=v.quantity,
             value=v.value, where=v.where) for v in PUBLISHED]
    out["flag_literature.references_searched"] = [r.citation for r in REFERENCES]
    return out


def _threshold_rows(nums: Mapping[str, Any]) -> list[dict[str, Any]]:
    ratios = {r["mass_ratio"]: r["ratio"] for r in span_ratios(nums)}
    rows: dict[float, dict[str, Any]] = {}
    for dim in ("2d", "3d"):
        p = f"flag_{dim}_"
        for k, m in enumerate(_get(nums, p + "mass_ratios")):
            key = next((x for x in rows if abs(math.log(x / m)) < 1e-3), m)
            row = rows.setdefault(key, dict(mass_ratio=m, ratio=ratios.get(m)))
            cols = ("ustar_c", "omega_star_c", "change_last_two", "relative_change_last_two",
                    "branch", "largest_share_mode", "notes") + (
                ("richardson",) if dim == "2d" else ())
            row[dim] = {c: (_get(nums, p + c)[k] if k < len(_get(nums, p + c)) else None)
                        for c in cols}
            rel = row[dim]["relative_change_last_two"]
            row[dim]["change_pct"] = None if rel is None else 100.0 * rel
    return [rows[m] for m in sorted(rows)]


def _lco_rows(nums: Mapping[str, Any]) -> list[dict[str, Any]]:
    p = "flag_lco_"
    runs: dict[float, dict[str, Any]] = {}
    for leg in ("up", "down"):
        for k, u in enumerate(_get(nums, p + f"{leg}_ustar")):
            row = runs.setdefault(u, dict(ustar=u, up=None, down=None, verdict=""))
            row[leg] = {c: _get(nums, p + f"{leg}_{c}")[k]
                        for c in ("outcome", "rms", "omega_star", "growth_per_tau", "start")}
    for u, v in zip(_get(nums, p + "compared_ustar"), _get(nums, p + "verdicts"), strict=False):
        if u in runs:
            runs[u]["verdict"] = v
    return [runs[u] for u in sorted(runs)]


def add_flag_section(pg: Any) -> None:
    """Add the "flag literature" section to the page ``pg`` (:class:`~.page.Page`) when the run
    had the flag stages."""
    if pg.n("flag_2d_mass_ratios") is None and pg.n("flag_lco_mass_ratio") is None:
        return
    pg.section("flag", "The bare flag against the flag literature (issue 17)", "flag",
               thresholds=_threshold_rows(pg.nums), checks=flag_checks(pg.nums),
               lco=_lco_rows(pg.nums), lco_conclusion=lco_conclusion(pg.nums),
               references=REFERENCES, published=PUBLISHED, searched=SEARCHED,
               qualitative=QUALITATIVE, mstar_hold=MSTAR_HOLD, mstar_fail=MSTAR_FAIL)
