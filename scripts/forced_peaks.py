"""Forced response in vacuo (paper Section 4.1.1, Fig. 3): settling, peaks, and the paper's f0.

Slow study, not a test. Parts (run one or all):

* ``settle``: paper-length dwells (20 s, whole dwell recorded) on bands around the peaks; for each
  frequency, the time after the frequency change at which the half peak-to-peak amplitude of a
  sliding 1 s window stays within 1 % and 0.1 % of its final value; then the same bands with
  the default 5 s dwell, compared frequency by frequency. Justifies the default dwell.
* ``find``: the smallest force amplitude (F L^2 / D) at which the up-sweep peak of the stiffness-
  only variant reaches the paper's 29.3 Hz, of the inertia-only variant 27.6 Hz and of the full
  model 27.9 Hz (bisection on the amplitude; the peak frequency lives on the 0.1 Hz grid).
* ``bounds``: the same for one 0.1 Hz step beyond the paper's peaks (the upper ends of the
  amplitude intervals that reproduce each paper peak on the 0.1 Hz grid).
* ``variants``: the four variants over the paper's 25-35 Hz up-sweep at given amplitudes.
* ``f0``: what f0 = 0.05 is as F L^2 / D under several readings of its units, and the peaks
  that each gives.

Run:  python scripts/forced_peaks.py [settle] [find] [variants] [f0] [all] [--jobs 2]
          [--amplitudes A,B] [--start 25 --stop 35] [--dwell 5] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from flagflutter import post  # noqa: E402
from flagflutter.case import Case  # noqa: E402
from flagflutter.cubic.forced import (  # noqa: E402
    JUMP_THRESHOLD,
    linear_tip_response,
    run_forced,
)
from flagflutter.linear.system import build_model  # noqa: E402

MODEL = build_model(Case())
PAPER = {"full": 27.9, "stiffness": 29.3, "inertia": 27.6, "none": 28.62}
BANDS = {"stiffness": (28.4, 29.8), "inertia": (26.5, 28.8), "full": (26.5, 28.8),
         "none": (28.0, 29.2)}


def sweep(variant: str, amplitude: float, start: float, stop: float, *, dwell: float = 5.0,
          measure: float = 1.0, direction: str = "up", step: float = 0.1,
          phase: str = "continuous") -> dict:
    t0 = time.perf_counter()
    r = run_forced(amplitude=amplitude, start_hz=start, stop_hz=stop, step_hz=step,
                   dwell_s=dwell, measure_s=measure, nonlinearity=variant, direction=direction,
                   phase=phase, model=MODEL)
    out = r.to_dict()
    out["seconds"] = round(time.perf_counter() - t0, 1)
    out["steps"] = int(round(len(r.frequencies_hz) * r.dwell_s / r.dt_s))
    if measure >= dwell:
        out["history"] = r.history_tip_w_over_l.reshape(len(r.frequencies_hz), -1)
    print(f"  {variant:9s} A={amplitude:.4g} {start:g}-{stop:g} {direction} dwell {dwell:g}: "
          f"peak {r.peak_frequency_hz} Hz, {r.peak_tip_w_over_l:.4g}, jumps "
          f"{r.jump_frequencies_hz.tolist()}, {out['seconds']} s "
          f"({1e6 * out['seconds'] / max(out['steps'], 1):.0f} us/step)", flush=True)
    return out


def _call(kw: dict) -> dict:
    return sweep(**kw)


def run_all(jobs: int, calls: list[dict]) -> list[dict]:
    if jobs <= 1:
        return [_call(c) for c in calls]
    with ProcessPoolExecutor(jobs) as pool:
        return list(pool.map(_call, calls))


# --- settle -----------------------------------------------------------------------------------


def settling_times(history: np.ndarray, dt: float, window: float = 1.0) -> dict:
    """Per frequency: time after the change when the windowed amplitude stays within tol."""
    m = int(round(window / dt))
    n_win = history.shape[1] // m
    out = {}
    for tol in (0.01, 0.001):
        times = []
        for y in history:
            amp = np.array([0.5 * np.ptp(y[j * m:(j + 1) * m]) for j in range(n_win)])
            ok = np.abs(amp / amp[-1] - 1.0) <= tol
            bad = np.flatnonzero(~ok)
            times.append(window * (bad[-1] + 2) if bad.size else window)
        out[f"{tol:g}"] = times
    return out


def part_settle(jobs: int, amplitude: float) -> dict:
    print(f"\n## settling (amplitude {amplitude:g}, 20 s dwells recorded whole)")
    calls = [dict(variant=v, amplitude=amplitude, start=a, stop=b, dwell=20.0, measure=20.0)
             for v, (a, b) in BANDS.items()]
    calls += [dict(variant=v, amplitude=amplitude, start=a, stop=b, dwell=5.0)
              for v, (a, b) in BANDS.items()]
    res = run_all(jobs, calls)
    long, short = res[: len(BANDS)], res[len(BANDS):]
    report = {}
    print("| variant | jumps (20 s) | settle to 1 %: median / max (s) | to 0.1 %: median / max "
          "(s) | worst frequency | peak 20 s | peak 5 s | jumps 5 s | max |A5/A20 - 1| off jumps |")
    print("|---|---|---|---|---|---|---|---|---|")
    for lo, sh in zip(long, short, strict=True):
        hist = lo.pop("history")
        st = settling_times(hist, lo["dt_s"])
        f = np.array(lo["frequencies_hz"])
        # the 20 s runs record the whole dwell: measure their last second as run_forced does
        m = int(round(1.0 / lo["dt_s"]))
        a20 = 0.5 * np.ptp(hist[:, -m:], axis=1)
        lo["tip_amplitude_w_over_l"] = a20.tolist()
        lo["peak_frequency_hz"] = float(f[int(np.argmax(a20))])
        lo["jump_frequencies_hz"] = post.jumps(f, a20, JUMP_THRESHOLD).tolist()
        a5 = np.array(sh["tip_amplitude_w_over_l"])
        near = np.zeros(f.shape, bool)
        for j in lo["jump_frequencies_hz"] + sh["jump_frequencies_hz"]:
            near |= np.abs(f - j) < 0.25
        slow = np.argsort(st["0.001"])[::-1][:4]
        print(f"  {lo['nonlinearity']}: slowest to 0.1 %: "
              + ", ".join(f"{f[i]:g} Hz {st['0.001'][i]:g} s (1 %: {st['0.01'][i]:g} s)"
                          for i in slow), flush=True)
        dev = np.abs(a5 / a20 - 1.0)
        t1, t2 = np.array(st["0.01"]), np.array(st["0.001"])
        worst = float(f[int(np.argmax(t2))])
        report[lo["nonlinearity"]] = {
            "frequencies_hz": f.tolist(), "settle_1pct_s": t1.tolist(),
            "settle_0p1pct_s": t2.tolist(), "amplitude_20s": a20.tolist(),
            "amplitude_5s": a5.tolist(), "jumps_20s": lo["jump_frequencies_hz"],
            "jumps_5s": sh["jump_frequencies_hz"], "peak_20s": lo["peak_frequency_hz"],
            "peak_5s": sh["peak_frequency_hz"],
            "max_rel_dev_off_jumps": float(dev[~near].max()) if np.any(~near) else None,
            "max_rel_dev": float(dev.max()),
        }
        print(f"| {lo['nonlinearity']} | {lo['jump_frequencies_hz']} | {np.median(t1):.0f} / "
              f"{t1.max():.0f} | {np.median(t2):.0f} / {t2.max():.0f} | {worst:g} | "
              f"{lo['peak_frequency_hz']} | {sh['peak_frequency_hz']} | "
              f"{sh['jump_frequencies_hz']} | "
              f"{report[lo['nonlinearity']]['max_rel_dev_off_jumps']:.2%} |")
    return report


# --- find -------------------------------------------------------------------------------------


def _peak(variant: str, amplitude: float, dwell: float) -> float:
    a, b = BANDS[variant]
    return sweep(variant, amplitude, a, b, dwell=dwell)["peak_frequency_hz"]


def bisect_amplitude(job: tuple[str, float, float, float, float]) -> dict:
    """Smallest amplitude in [lo, hi] whose up-sweep peak reaches ``target``."""
    variant, target, lo, hi, dwell = job
    up = target > PAPER["none"]
    target = round(target, 6)

    def reached(a: float) -> tuple[bool, float]:
        p = _peak(variant, a, dwell)
        return (p >= target - 1e-9) if up else (p <= target + 1e-9), p

    evals = {}
    ok_hi, evals[hi] = reached(hi)
    if not ok_hi:
        return {"variant": variant, "target_hz": target, "amplitude": None,
                "note": f"not reached at {hi:g}", "evaluations": evals}
    ok_lo, evals[lo] = reached(lo)
    if ok_lo:
        return {"variant": variant, "target_hz": target, "amplitude": lo,
                "note": f"already at {lo:g}", "evaluations": evals}
    while hi - lo > 0.0025:
        mid = 0.5 * (lo + hi)
        ok, evals[mid] = reached(mid)
        lo, hi = (lo, mid) if ok else (mid, hi)
    return {"variant": variant, "target_hz": target, "amplitude": hi,
            "bracket": [lo, hi], "evaluations": {f"{k:.5g}": v for k, v in evals.items()}}


def part_find(jobs: int, dwell: float, beyond: bool = False) -> dict:
    """Smallest amplitude at which each up-sweep peak reaches the paper's value; with
    ``beyond``, the smallest at which it passes it by one 0.1 Hz step (the upper end of the
    amplitude interval that reproduces the paper's peak on the 0.1 Hz grid)."""
    what = "passing the paper's peaks by 0.1 Hz" if beyond else "reaching the paper's peaks"
    print(f"\n## amplitude {what} (up-sweeps, dwell {dwell:g} s)")
    if beyond:
        # brackets from part_find: reached at 0.1244 / 0.2038 / 0.1446; one step further at
        # the bracket ends (stiffness 29.4 expected below 0.2; inertia 27.5 at 0.265; full
        # 27.7 at 0.215)
        work = [("stiffness", PAPER["stiffness"] + 0.1, 0.1244, 0.20, dwell),
                ("inertia", PAPER["inertia"] - 0.1, 0.2038, 0.265, dwell),
                ("full", PAPER["full"] - 0.1, 0.1446, 0.215, dwell)]
    else:
        # brackets from the settle runs: at 0.13 the up-sweep peaks are stiffness 29.3,
        # inertia 27.9, full 28.0 Hz; at 0.10: 29.0, 28.1, 28.1 Hz
        work = [("stiffness", PAPER["stiffness"], 0.10, 0.13, dwell),
                ("inertia", PAPER["inertia"], 0.13, 0.40, dwell),
                ("full", PAPER["full"], 0.13, 0.30, dwell)]
    if jobs <= 1:
        res = [bisect_amplitude(w) for w in work]
    else:
        with ProcessPoolExecutor(jobs) as pool:
            res = list(pool.map(bisect_amplitude, work))
    print("| variant | paper peak (Hz) | smallest F L^2/D reaching it | evaluations (A: peak Hz) |")
    print("|---|---|---|---|")
    for r in res:
        print(f"| {r['variant']} | {r['target_hz']} | {r['amplitude']} | {r['evaluations']} |")
    return {r["variant"]: r for r in res}


# --- variants and f0 --------------------------------------------------------------------------


def part_variants(jobs: int, amplitudes: list[float], dwell: float, start: float = 25.0,
                  stop: float = 35.0) -> dict:
    print(f"\n## the four variants, up-sweep {start:g}-{stop:g} Hz, dwell {dwell:g} s")
    variants = ("full", "stiffness", "inertia", "none")
    calls = [dict(variant=v, amplitude=a, start=start, stop=stop, dwell=dwell)
             for a in amplitudes for v in variants]
    res = run_all(jobs, calls)
    print("| F L^2/D | F (N/m) | full | stiffness | inertia | linear | jumps (full; stiff.; "
          "inert.) | peak w/L (full; stiff.; inert.; lin.) |")
    print("|---|---|---|---|---|---|---|---|")
    out = {}
    for i, a in enumerate(amplitudes):
        rs = {r["nonlinearity"]: r for r in res[4 * i: 4 * i + 4]}
        out[f"{a:g}"] = {v: {k: rs[v][k] for k in ("peak_frequency_hz", "peak_tip_w_over_l",
                                                   "jump_frequencies_hz", "seconds",
                                                   "frequencies_hz", "tip_amplitude_w_over_l")}
                         for v in variants}
        print(f"| {a:g} | {rs['full']['force_n_per_m']:.4g} | "
              + " | ".join(f"{rs[v]['peak_frequency_hz']}" for v in variants)
              + " | " + "; ".join(str(rs[v]["jump_frequencies_hz"]) for v in variants[:3])
              + " | " + "; ".join(f"{rs[v]['peak_tip_w_over_l']:.4f}" for v in variants) + " |")
    return out


def f0_readings() -> list[dict]:
    """f0 = 0.05 expressed as our F L^2 / D under several readings of the paper's units."""
    p = MODEL.case.plate
    d, length, b, mp, tau = p.bending_stiffness, p.length, p.width, p.mass_per_area, p.time_scale
    f0 = 0.05
    rows = [
        ("F L^2 / D (our nondimensional Q_i / phi_i(1))", f0),
        ("line force F = 0.05 N/m of span", f0 * length**2 / d),
        ("total force 0.05 N over the width b", f0 / b * length**2 / d),
        ("total force 0.05 lbf (0.2224 N) over the width b", f0 * 4.4482216 / b * length**2 / d),
        ("Eq. 21 with M_ii = int m_p phi^2 (kg/m^2), dimensional t: Q / m_p in 1/s^2",
         f0 * tau**2 / mp),
        ("Eq. 21 divided by m_p, dimensional t (F_N = F_K/tau^2 + ...): f0 in 1/s^2",
         f0 * tau**2),
    ]
    return [{"reading": r, "amplitude": a} for r, a in rows]


def part_f0(jobs: int, dwell: float, done: dict | None = None, start: float = 25.0,
            stop: float = 35.0) -> dict:
    print("\n## f0 = 0.05 under several readings")
    rows = f0_readings()
    for row in rows:
        lin = abs(linear_tip_response(MODEL, MODEL.natural_frequencies_hz[1], row["amplitude"]))
        row["linear_peak_tip_w_over_l"] = float(lin)
    visible = sorted({round(r["amplitude"], 6) for r in rows if 0.02 < r["amplitude"] < 0.3})
    var = dict(done or {})
    todo = [a for a in visible if f"{a:g}" not in var]
    if todo:
        var.update(part_variants(jobs, todo, dwell, start, stop))
    print("| reading | F L^2/D | linear peak w/L | peaks full / stiff. / inert. / lin. (Hz) |")
    print("|---|---|---|---|")
    for row in rows:
        key = f"{round(row['amplitude'], 6):g}"
        if key in var:
            peaks = " / ".join(str(var[key][v]["peak_frequency_hz"])
                               for v in ("full", "stiffness", "inertia", "none"))
        else:
            peaks = ("not run (linear peak w/L > 0.25: beyond the cubic model)"
                     if row["amplitude"] >= 0.3 else
                     "all at the linear 28.6 (w/L too small for a visible shift)")
        row["peaks"] = peaks
        print(f"| {row['reading']} | {row['amplitude']:.4g} | "
              f"{row['linear_peak_tip_w_over_l']:.4g} | {peaks} |")
    return {"readings": rows, "variants": var}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", nargs="*", default=["all"],
                    choices=["settle", "find", "bounds", "variants", "f0", "all"])
    ap.add_argument("--start", type=float, default=25.0, help="variants: first frequency, Hz")
    ap.add_argument("--stop", type=float, default=35.0, help="variants: last frequency, Hz")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dwell", type=float, default=5.0)
    ap.add_argument("--amplitudes", type=str, default="",
                    help="comma list of F L^2/D for 'variants' (default: those found)")
    ap.add_argument("--settle-amplitude", type=float, default=0.13)
    ap.add_argument("--out", type=str, default="")
    args = ap.parse_args()
    t0 = time.perf_counter()
    out: dict = {}
    parts = set(args.part)
    if "all" in parts:
        parts = {"settle", "find", "variants", "f0"}
    if "settle" in parts:
        out["settle"] = part_settle(args.jobs, args.settle_amplitude)
    if "find" in parts:
        out["find"] = part_find(args.jobs, args.dwell)
    if "bounds" in parts:
        out["bounds"] = part_find(args.jobs, args.dwell, beyond=True)
    if "variants" in parts:
        amps = [float(a) for a in args.amplitudes.split(",") if a.strip()]
        if not amps and "find" in out:
            amps = sorted({r["amplitude"] for r in out["find"].values() if r["amplitude"]})
        if amps:
            out["variants"] = part_variants(args.jobs, amps, args.dwell, args.start, args.stop)
    if "f0" in parts:
        out["f0"] = part_f0(args.jobs, args.dwell, out.get("variants"), args.start, args.stop)
    out["seconds"] = round(time.perf_counter() - t0, 1)
    print(f"\ntotal {out['seconds']} s", file=sys.stderr)
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(out, fh, indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist")
                      else str(o))


if __name__ == "__main__":
    main()
