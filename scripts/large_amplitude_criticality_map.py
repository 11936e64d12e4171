"""The large-amplitude 3D model's criticality map over mass ratio and aspect ratio (issue 15).

For two geometries, the paper's plate with its rigid support (``paper``: ``Case()``,
``support.length`` 0.1 m) and the bare flag (``bare``: the same plate, ``support.length = 0``),
on a grid of

* mass ratio   M* = rho_f L / (rho_m h)  (set by the **fluid density**, rho_f = M* rho_m h / L),
* aspect ratio H* = b / L                (set by the **plate width**, b = H* L),

the definitions of :func:`flagflutter.case.numbers.nondimensional` (the flag study and report
set M* the same way, :func:`flagflutter.report.flag_stages.flag_case`; that builder is not
used here because it also removes the support, the wake relaxation and changes the modes and
the wake length: here everything else stays the paper's: L = 0.27 m, h = 0.39 mm, aluminium,
damping ratio 0.005, 3 Ritz coordinates, wake relaxation 0.992). The paper's own point is
M* = 0.2986, H* = 0.4704 (rho_f = 1.225 kg/m^3, b = 0.127 m).

At each grid point, on a coarse lattice (``--lattice``, default 12 x 2, wake rows =
``--wake-rows``, default the chordwise panels), k = 1:

1. the linear discrete-time flutter speed U_f of the same lattice (``run_flutter``, speeds from
   where the step dx / U resolves the highest mode, omega dt = 1, to ``--max-flutter``; a point
   with no flutter there is skipped with a note);
2. the march's Hopf point at its own step dt = dx / U (``hopf_3d``, bracket U_f +- 3 %; no
   crossing there: recorded and skipped), N = round(1 / (f_h dt_h)), the Hopf point at fixed N
   (bracket from 0.5 % below the first: further below, the leading eigenvalue can be the
   wake relaxation's real 0.992, whose arg mu = 0 the fixed-N iteration divides by);
3. the branch ``branch_3d(model, hopf, --amplitudes, subspace=16)``: U - U_h = c2 A^2 + c4 A^4
   with A the trailing-edge r.m.s. w / L; c2 (``speed_coefficient_m_s``), c2 / U_h, the
   criticality, each orbit's speed, amplitude, stability and largest non-phase multiplier,
   and the wall time of each stage.

The output (``--out``, default docs/data/large_amplitude_criticality_map.json) is written after
every grid point (atomically) and read back at the start: points already there (done or
skipped) are not recomputed (``--retry`` recomputes the skipped and failed ones).
``--cubic`` adds, beside it (``<stem>_cubic.json``), the cubic (paper) model's Hopf normal
form at every saved point, same case and lattice (:func:`cubic_point`); ``--table`` prints
both as the Markdown table of docs/large_amplitude_criticality_map.md.

    nice -n 19 python scripts/large_amplitude_criticality_map.py --lattice 8x2 --wake-rows 8 \\
        --mass-ratios 0.2986 --aspect-ratios 0.4704 --out /tmp/map_8x2.json
    nice -n 19 python scripts/large_amplitude_criticality_map.py
    nice -n 19 python scripts/large_amplitude_criticality_map.py --cubic
    python scripts/large_amplitude_criticality_map.py --table
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import traceback
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.case.numbers import nondimensional  # noqa: E402
from flagflutter.errors import InputError  # noqa: E402

GEOMETRIES = ("paper", "bare")
"""``paper``: Case() with its support; ``bare``: the same plate, support.length = 0."""
PAPER_MASS_RATIO = 1.225 * 0.27 / (2840.0 * 0.39e-3)
PAPER_ASPECT_RATIO = 0.127 / 0.27
MASS_RATIOS = [0.2, PAPER_MASS_RATIO, 0.5, 1.0, 2.0]
ASPECT_RATIOS = [PAPER_ASPECT_RATIO, 1.0, 2.0]
AMPLITUDES = [0.005, 0.01, 0.02]
BRACKET = 0.03
"""The Hopf search's bracket at dt = dx / U: U_f (1 -+ this)."""
BRACKET_N = 0.005
"""The fixed-N search's lower end: U_h(dx / U) (1 - this); its upper end U_f (1 + BRACKET)."""


def map_case(geometry: str, mass_ratio: float, aspect_ratio: float, lattice: tuple[int, int],
             wake_rows: int) -> Case:
    """The paper's plate at (M*, H*) on ``lattice`` (chordwise, spanwise) with ``wake_rows``.

    Parameters
    ----------
    geometry : {"paper", "bare"}
        With the paper's support, or without (``support.length = 0``).
    mass_ratio, aspect_ratio : float
        M* (> 0, through the fluid density) and H* (> 0, through the plate width).
    lattice : (int, int)
        Chordwise and spanwise panels.
    wake_rows : int
        Wake rows (the wake relaxation stays 0.992).

    Returns
    -------
    Case
    """
    if geometry not in GEOMETRIES:
        raise InputError(f"geometry: must be one of {', '.join(GEOMETRIES)} (got {geometry!r})")
    if not (math.isfinite(mass_ratio) and mass_ratio > 0):
        raise InputError(f"mass_ratio: must be a number > 0 (got {mass_ratio!r})")
    if not (math.isfinite(aspect_ratio) and aspect_ratio > 0):
        raise InputError(f"aspect_ratio: must be a number > 0 (got {aspect_ratio!r})")
    base = Case()
    p = base.plate
    changes: dict[str, Any] = {
        "flow.density": mass_ratio * p.mass_per_area / p.length,
        "plate.width": aspect_ratio * p.length,
        "lattice.chordwise": int(lattice[0]), "lattice.spanwise": int(lattice[1]),
        "lattice.wake_rows": int(wake_rows),
    }
    if geometry == "bare":
        changes["support.length"] = 0.0
    return case_with(base, **changes)


def point_key(geometry: str, mass_ratio: float, aspect_ratio: float,
              lattice: tuple[int, int], wake_rows: int) -> str:
    """The grid point's key in the output (M*, H* to 6 significant digits)."""
    return (f"{geometry}|M*={mass_ratio:.6g}|H*={aspect_ratio:.6g}|"
            f"{lattice[0]}x{lattice[1]}w{wake_rows}")


def load(path: Path) -> dict:
    """The saved map, or an empty one."""
    if path.exists():
        return json.loads(path.read_text())
    return {"meta": {}, "points": {}}


def save(out: dict, path: Path) -> None:
    """Write ``out`` atomically (a temporary file renamed over ``path``)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(out, indent=1, default=float) + "\n")
    os.replace(tmp, path)


def pending(out: dict, key: str, *, retry: bool = False) -> bool:
    """Whether the point ``key`` is still to compute (absent; or not done and ``retry``)."""
    rec = out.get("points", {}).get(key)
    if rec is None:
        return True
    return retry and rec.get("status") != "done"


def flutter_range(case: Case, max_speed: float) -> tuple[float, float]:
    """From where the step dx / U resolves the highest mode (omega dt = 1) to ``max_speed``."""
    from flagflutter.linear.system import build_model

    model = build_model(case)
    w_max = float(model.tensors.omega.max() / model.time_scale)
    return max(2.0, 1.05 * w_max * model.lattice.dx), float(max_speed)


def run_point(case: Case, *, amplitudes: list[float], subspace: int, max_flutter: float,
              log=print) -> dict:
    """Flutter, both Hopf points and the branch's start at one grid point (module docstring).

    Returns
    -------
    dict
        ``status`` "done" or "skipped" (with ``reason``), and what was reached.
    """
    from flagflutter.large_amplitude.branch3d import Model3D, branch_3d, hopf_3d
    from flagflutter.linear.flutter import run_flutter

    rec: dict[str, Any] = {"nondimensional": nondimensional(case), "wall_s": {}}
    t0 = time.perf_counter()
    lo, hi = flutter_range(case, max_flutter)
    rec["flutter_range_m_s"] = [lo, hi]
    fl = run_flutter(case, speed_range=(lo, hi), points=max(12, int((hi - lo) / 2.0)),
                     tolerance=1e-7)
    rec["wall_s"]["flutter"] = time.perf_counter() - t0
    rec["flutter_notes"] = list(getattr(fl, "notes", []))
    if fl.flutter_speed_m_s is None:
        rec.update(status="skipped", reason=f"no linear flutter in {lo:.3g}-{hi:.3g} m/s")
        return rec
    u_f = float(fl.flutter_speed_m_s)
    rec["flutter_speed_m_s"], rec["flutter_frequency_hz"] = u_f, float(fl.flutter_frequency_hz)
    rec["reduced_velocity"] = u_f * rec["nondimensional"]["speed_scale_s_per_m"]
    log(f"  U_f {u_f:.6g} m/s, f_f {fl.flutter_frequency_hz:.6g} Hz "
        f"({rec['wall_s']['flutter']:.1f} s)")
    model = Model3D(case)
    bracket = (u_f * (1 - BRACKET), u_f * (1 + BRACKET))
    t1 = time.perf_counter()
    try:
        lat = hopf_3d(model, bracket, xtol=1e-7)
    except InputError as exc:
        rec["wall_s"]["hopf_lattice"] = time.perf_counter() - t1
        rec.update(status="skipped", reason=f"hopf at dt = dx/U: {exc}")
        return rec
    rec["wall_s"]["hopf_lattice"] = time.perf_counter() - t1
    rec["hopf_lattice_dt"] = lat.to_dict()
    rec["hopf_lattice_minus_flutter_m_s"] = lat.speed_m_s - u_f
    steps = int(round(1.0 / (lat.frequency_hz * lat.dt_s)))
    rec["steps_per_period"] = steps
    log(f"  U_h(dx/U) {lat.speed_m_s:.8g} m/s, f_h {lat.frequency_hz:.6g} Hz, N {steps} "
        f"({rec['wall_s']['hopf_lattice']:.1f} s)")
    t2 = time.perf_counter()
    # below U_h the leading eigenvalue may be the wake relaxation's real 0.992 (M* = 2: the
    # flutter pair's modulus is 0.977 at 0.97 U_h): the fixed-N search starts just below
    # U_h(dx / U) (it moves by < 0.3 % with N here), where the flutter pair leads
    bracket_n = (lat.speed_m_s * (1 - BRACKET_N), bracket[1])
    rec["hopf_fixed_steps_bracket_m_s"] = list(bracket_n)
    try:
        hopf = hopf_3d(model, bracket_n, steps=steps, dt_guess=lat.dt_s, xtol=1e-7)
    except (InputError, ZeroDivisionError) as exc:
        rec["wall_s"]["hopf_fixed_steps"] = time.perf_counter() - t2
        why = ("the leading eigenvalue is real (arg mu = 0)" if isinstance(exc, ZeroDivisionError)
               else str(exc))
        rec.update(status="skipped", reason=f"hopf at N = {steps}: {why}")
        return rec
    rec["wall_s"]["hopf_fixed_steps"] = time.perf_counter() - t2
    rec["hopf_fixed_steps"] = hopf.to_dict()
    log(f"  U_h(N) {hopf.speed_m_s:.8g} m/s, f_h {hopf.frequency_hz:.6g} Hz "
        f"({rec['wall_s']['hopf_fixed_steps']:.1f} s)")
    t3 = time.perf_counter()
    try:
        br = branch_3d(model, hopf, amplitudes, subspace=subspace)
    except InputError as exc:
        rec["wall_s"]["branch"] = time.perf_counter() - t3
        rec.update(status="skipped", reason=f"branch: {exc}")
        return rec
    rec["wall_s"]["branch"] = time.perf_counter() - t3
    d = br.to_dict()
    d.pop("hopf", None)
    rec["branch"] = d
    c2 = float(br.speed_coefficient_m_s)
    rec.update(status="done", hopf_speed_m_s=hopf.speed_m_s, hopf_frequency_hz=hopf.frequency_hz,
               speed_coefficient_m_s=c2, speed_coefficient_over_hopf_speed=c2 / hopf.speed_m_s,
               criticality=br.criticality, points=len(br.points),
               first_stable=[p.stable for p in br.points],
               first_max_multiplier=[p.max_multiplier for p in br.points],
               first_rms_tip_w_over_l=[p.measures["rms_tip_w_over_l"] for p in br.points])
    rec["wall_s"]["total"] = time.perf_counter() - t0
    log(f"  c2 {c2:.4g} m/s, c2/U_h {c2 / hopf.speed_m_s:.4g}, {br.criticality}, "
        f"rms {rec['first_rms_tip_w_over_l']}, stable {rec['first_stable']} "
        f"({rec['wall_s']['branch']:.1f} s)")
    return rec


def cubic_point(case: Case, max_flutter: float) -> dict:
    """The cubic (paper) model's Hopf normal form at the same case and lattice (both
    nonlinearities, full lattice aerodynamics, first harmonic): mu2 in U - U_h = mu2 A^2 with
    A the trailing-edge *amplitude* (peak) w/L, 2 mu2 the same per r.m.s. squared (a harmonic
    motion), l1 = -mu2 Re(ds/dU) and the criticality (docs/branches.md)."""
    from flagflutter.cubic.branches import run_branches
    from flagflutter.linear.flutter import run_flutter
    from flagflutter.linear.system import build_model

    t0 = time.perf_counter()
    model = build_model(case)
    lo, hi = flutter_range(case, max_flutter)
    fl = run_flutter(case, speed_range=(lo, hi), points=max(12, int((hi - lo) / 2.0)),
                     tolerance=1e-7, model=model)
    if fl.flutter_speed_m_s is None:
        return {"status": "skipped", "reason": f"no linear flutter in {lo:.3g}-{hi:.3g} m/s"}
    br = run_branches(case, harmonics=1, max_points=3, stability=False, model=model,
                      flutter=fl)
    nf = {k: float(v) if not isinstance(v, str) else v for k, v in br.hopf.to_dict().items()}
    mu2 = nf["speed_coefficient_m_s"]
    return {"status": "done", **nf, "speed_coefficient_rms_m_s": 2.0 * mu2,
            "speed_coefficient_rms_over_hopf_speed": 2.0 * mu2 / nf["speed_m_s"],
            "wall_s": time.perf_counter() - t0}


def cubic_path(path: Path) -> Path:
    """Where ``--cubic`` writes: beside the map, ``<stem>_cubic.json``."""
    return path.with_name(path.stem + "_cubic.json")


def phase_error(rec: dict) -> float | None:
    """The largest |mu - 1| over a point's orbits of the multiplier nearest 1 (the phase
    multiplier, exactly 1 for a converged orbit): the multipliers' accuracy near 1."""
    errs = []
    for p in rec.get("branch", {}).get("branch", []):
        if p.get("multipliers"):
            errs.append(min(abs(complex(re, im) - 1.0) for re, im in p["multipliers"]))
    return max(errs) if errs else None


def table(out: dict, cubic: dict | None = None) -> str:
    """The map as a Markdown table, one row per point (by lattice, geometry, M*, H*)."""
    rows = ["| geometry | M* | H* | U_f (m/s) | U_h (m/s) | f_h (Hz) | N | c2 (m/s) | c2 / U_h "
            "| criticality | r.m.s. w/L of the orbits | stable | max multiplier | lattice "
            "| cost (s) | cubic 2 mu2 (m/s) | cubic 2 mu2 / U_h | cubic |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
            "| --- | --- | --- | --- |"]
    cubic = cubic or {}
    def order(item: tuple[str, dict]) -> tuple:
        r = item[1]
        return (r.get("lattice", []), r.get("geometry", ""), r.get("mass_ratio", 0.0),
                r.get("aspect_ratio", 0.0))

    for key, rec in sorted(out.get("points", {}).items(), key=order):
        cub = cubic.get(key, {})
        tail = (f" {cub['speed_coefficient_rms_m_s']:+.1f} | "
                f"{cub['speed_coefficient_rms_over_hopf_speed']:+.3f} | {cub['criticality']} |"
                if cub.get("status") == "done" else "  |  |  |")
        lat = f"{rec['lattice'][0]}x{rec['lattice'][1]}, {rec['wake_rows']} rows"
        head = f"| {rec['geometry']} | {rec['mass_ratio']:.4g} | {rec['aspect_ratio']:.4g} "
        if rec.get("status") != "done":
            uf = rec.get("flutter_speed_m_s")
            rows.append(head + f"| {'-' if uf is None else f'{uf:.3f}'} | | | | | | "
                        f"{rec.get('status')}: {rec.get('reason', '')[:120]} | | | | {lat} "
                        f"| {sum(rec.get('wall_s', {}).values()):.0f} |" + tail)
            continue
        rms = ", ".join(f"{a:.4f}" for a in rec["first_rms_tip_w_over_l"])
        stable = "all" if all(rec["first_stable"]) else "/".join(
            "y" if s else "n" for s in rec["first_stable"])
        mult = ", ".join(f"{m:.4f}" for m in rec["first_max_multiplier"])
        phase = phase_error(rec)
        if phase is not None:
            mult += f" (phase {phase:.0e})"
        rows.append(head + f"| {rec['flutter_speed_m_s']:.3f} | {rec['hopf_speed_m_s']:.3f} "
                    f"| {rec['hopf_frequency_hz']:.2f} | {rec['steps_per_period']} "
                    f"| {rec['speed_coefficient_m_s']:+.1f} "
                    f"| {rec['speed_coefficient_over_hopf_speed']:+.3f} | {rec['criticality']} "
                    f"| {rms} | {stable} | {mult} | {lat} | {rec['wall_s']['total']:.0f} |"
                    + tail)
    return "\n".join(rows)


def _lattice(text: str) -> tuple[int, int]:
    try:
        n, m = (int(v) for v in text.lower().split("x"))
    except ValueError:
        n = m = 0
    if n < 2 or m < 1:
        raise argparse.ArgumentTypeError(f"must be CHORDWISExSPANWISE, e.g. 12x2 (got {text!r})")
    return n, m


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit status 2
        self.exit(2, f"error: {message}\n")


def main(argv: list[str] | None = None) -> int:
    ap = _Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--geometries", nargs="+", default=list(GEOMETRIES), choices=GEOMETRIES)
    ap.add_argument("--mass-ratios", type=float, nargs="+", default=MASS_RATIOS)
    ap.add_argument("--aspect-ratios", type=float, nargs="+", default=ASPECT_RATIOS)
    ap.add_argument("--lattice", type=_lattice, default=(12, 2))
    ap.add_argument("--wake-rows", type=int, default=None, help="default: chordwise panels")
    ap.add_argument("--amplitudes", type=float, nargs="+", default=AMPLITUDES)
    ap.add_argument("--subspace", type=int, default=16)
    ap.add_argument("--max-flutter", type=float, default=100.0,
                    help="skip a point whose linear flutter speed is above this, m/s")
    ap.add_argument("--retry", action="store_true", help="recompute skipped / failed points")
    ap.add_argument("--out", type=Path,
                    default=Path("docs/data/large_amplitude_criticality_map.json"))
    ap.add_argument("--table", action="store_true",
                    help="print the saved map as a Markdown table and stop")
    ap.add_argument("--cubic", action="store_true",
                    help="add the cubic model's normal form at every saved point (to "
                         "<out stem>_cubic.json) and stop")
    args = ap.parse_args(argv)
    if args.table:
        cpath = cubic_path(args.out)
        print(table(load(args.out), json.loads(cpath.read_text()) if cpath.exists() else None))
        return 0
    if args.cubic:
        cpath = cubic_path(args.out)
        cub = json.loads(cpath.read_text()) if cpath.exists() else {}
        for key, rec in load(args.out).get("points", {}).items():
            if key in cub or "geometry" not in rec:
                continue
            case = map_case(rec["geometry"], rec["mass_ratio"], rec["aspect_ratio"],
                            tuple(rec["lattice"]), rec["wake_rows"])
            try:
                cub[key] = cubic_point(case, args.max_flutter)
            except InputError as exc:
                cub[key] = {"status": "failed", "reason": str(exc)}
            print(f"{key}: cubic {cub[key]}", flush=True)
            tmp = cpath.with_suffix(".tmp")
            tmp.write_text(json.dumps(cub, indent=1) + "\n")
            os.replace(tmp, cpath)
        return 0
    wake = args.wake_rows if args.wake_rows is not None else args.lattice[0]
    for name, vals in (("--mass-ratios", args.mass_ratios),
                       ("--aspect-ratios", args.aspect_ratios), ("--amplitudes", args.amplitudes)):
        if not all(math.isfinite(v) and v > 0 for v in vals):
            ap.error(f"{name}: must be numbers > 0 (got {vals})")
    if wake < 1:
        ap.error(f"--wake-rows: must be an integer >= 1 (got {wake})")
    out = load(args.out)
    out["meta"] = {
        "what": "large-amplitude 3D model (exact plate, vortex-ring lattice that follows it, "
                "prescribed wake, k = 1): Hopf point and the branch's first orbits per (M*, H*)",
        "geometries": {"paper": "Case() (support.length 0.1 m)",
                       "bare": "Case() with support.length = 0"},
        "mass_ratio": "M* = rho_f L / (rho_m h), set by flow.density",
        "aspect_ratio": "H* = b / L, set by plate.width",
        "paper_point": {"mass_ratio": PAPER_MASS_RATIO, "aspect_ratio": PAPER_ASPECT_RATIO},
        "criticality_measure": "A = r.m.s. trailing-edge w/L; U - U_h = c2 A^2 + c4 A^4",
        "amplitudes": "a_1 at the section p_1 = 0", "subspace": args.subspace,
        "hopf_bracket": f"U_f (1 -+ {BRACKET})",
    }
    out.setdefault("points", {})
    log = lambda s: print(s, flush=True)  # noqa: E731
    grid = [(g, m, h) for m in args.mass_ratios for h in args.aspect_ratios
            for g in args.geometries]  # both geometries at each (M*, H*) in turn
    for geometry, mstar, hstar in grid:
        key = point_key(geometry, mstar, hstar, args.lattice, wake)
        if not pending(out, key, retry=args.retry):
            log(f"{key}: already {out['points'][key]['status']}, skipped")
            continue
        log(f"{key}: load {os.getloadavg()[0]:.2f}")
        case = map_case(geometry, mstar, hstar, args.lattice, wake)
        try:
            rec = run_point(case, amplitudes=args.amplitudes, subspace=args.subspace,
                            max_flutter=args.max_flutter, log=log)
        except Exception as exc:  # keep the map going; the point is recorded
            rec = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}",
                   "traceback": traceback.format_exc()[-2000:]}
            log(f"  failed: {rec['reason']}")
        rec.update(geometry=geometry, mass_ratio=mstar, aspect_ratio=hstar,
                   lattice=list(args.lattice), wake_rows=wake,
                   amplitudes=list(args.amplitudes),
                   load_average=os.getloadavg()[0])
        if rec.get("status") == "skipped":
            log(f"  skipped: {rec['reason']}")
        out["points"][key] = rec
        save(out, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
