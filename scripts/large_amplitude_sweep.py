"""Large-amplitude speed sweeps of the paper's plate, up and down (issue 8), for the docs.

Runs :func:`flagflutter.large_amplitude.sweep.large_amplitude_sweep` on the paper case
(3D lattice by default: ``case.model.aerodynamics = '3d'``) for each model variant, each speed
continuing from the previous one, and writes ``docs/data/large_amplitude_sweep.json``
-- {"meta": {...}, "variants": {label: [result dicts in run order]}} -- the data of
docs/large_amplitude.md ("Results for the paper's plate"). The ``reproduce`` report does not
read it: it runs its own sweeps for the case given (``flagflutter.report.large_amplitude_stage``).
The results are summaries and final states;
the histories are left out to keep the package small (they stay in the checkpoint folder).

Variants (``--variants``, comma list):

* ``exact-nonlinear``: geometrically exact plate + nonlinear lattice (the full model);
* ``exact-linear``: exact plate + planar linear lattice (aerodynamic nonlinearity off; 3D only);
* ``linear-nonlinear``: linear modal plate + nonlinear lattice (structural nonlinearity off);
* ``exact-linear-paper``: exact plate + planar lattice with the paper's coupling (Eq. 23
  downwash from the true slope and vertical velocity, Eq. 5 vertical loads), a diagnostic:
  the follower direction of the pressure switched off (3D only).

Every finished speed is checkpointed (``--checkpoint``, default ``large_amplitude_checkpoint``):
the same command again resumes where it stopped. Cost: speeds x 2 (both) x duration x steps per
second x cost per step -- hours for the 3D model; run it in the background and keep the
checkpoint folder.

Run:  python scripts/large_amplitude_sweep.py [--speeds 25:36:1] [--duration 3]
      [--variants exact-nonlinear,exact-linear,linear-nonlinear] [--direction both]
      [--set lattice.chordwise=40 ...] [--checkpoint DIR] [--out FILE]
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import shlex
import subprocess
import sys
import time
from pathlib import Path

from flagflutter.atomic import atomic_write
from flagflutter.case import Case, apply_overrides, case_to_toml
from flagflutter.cli.lco import speed_list
from flagflutter.large_amplitude.sweep import large_amplitude_sweep
from flagflutter.version import __version__

VARIANTS = {
    "exact-nonlinear": ("exact plate + nonlinear lattice", dict(structure="exact",
                                                                aerodynamics="nonlinear")),
    "exact-linear": ("exact plate + linear lattice", dict(structure="exact",
                                                          aerodynamics="linear")),
    "linear-nonlinear": ("linear plate + nonlinear lattice", dict(structure="linear",
                                                                  aerodynamics="nonlinear")),
    "exact-linear-paper": ("exact plate + linear lattice, paper's coupling (Eqs. 5, 23)",
                           dict(structure="exact", aerodynamics="linear", interface="paper")),
}
ROOT = Path(__file__).resolve().parents[1]


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def _clean(value):
    """Non-finite floats to None (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speeds", default="25:36:1", help="START:STOP:STEP or a comma list, m/s")
    ap.add_argument("--direction", choices=("up", "down", "both"), default="both")
    ap.add_argument("--duration", type=float, default=3.0, help="s per speed")
    ap.add_argument("--initial-amplitude", type=float, default=0.01)
    ap.add_argument("--variants", default="exact-nonlinear,exact-linear,linear-nonlinear")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                    help="case override (repeatable)")
    ap.add_argument("--checkpoint", type=Path, default=Path("large_amplitude_checkpoint"))
    ap.add_argument("--out", type=Path,
                    default=ROOT / "docs" / "data" / "large_amplitude_sweep.json")
    ap.add_argument("--no-flutter", action="store_true",
                    help="skip the linear flutter speed of the same case (for the figure)")
    args = ap.parse_args()
    case = apply_overrides(Case(), args.set) if args.set else Case()
    speeds = speed_list(args.speeds)
    names = [v.strip() for v in args.variants.split(",") if v.strip()]
    unknown = [v for v in names if v not in VARIANTS]
    if unknown:
        ap.error(f"--variants: unknown {unknown}; choose from {', '.join(VARIANTS)}")
    flutter = None
    if not args.no_flutter:
        from flagflutter.linear.flutter import run_flutter

        fl = run_flutter(case, aero="full", speed_range=(5.0, 60.0), points=23)
        flutter = fl.flutter_speed_m_s
        print(f"linear flutter speed of the case: {flutter} m/s", flush=True)
    variants: dict[str, list[dict]] = {}
    options: dict[str, dict] = {}
    t_start = time.perf_counter()
    for name in names:
        label, opts = VARIANTS[name]
        opts = dict(opts, duration=args.duration, initial_amplitude=args.initial_amplitude)
        options[label] = opts
        print(f"{label}: {len(speeds)} speeds, {args.direction}", flush=True)

        def show(r):
            print(f"  U = {r.speed_m_s:.3f} m/s ({r.direction}, {r.start}): {r.outcome}, "
                  f"rms w/L = {r.rms_tip_w_over_l}, f = {r.frequency_hz} Hz, "
                  f"{r.cost_per_step_s:.3g} s/step", flush=True)

        results = large_amplitude_sweep(case, speeds, direction=args.direction, on_result=show,
                                        checkpoint=args.checkpoint, **opts)
        variants[label] = [_clean(r.to_dict(history=False)) for r in results]
        meta = {
            "what": "large-amplitude speed sweeps (flagflutter.large_amplitude.sweep)",
            "command": "python scripts/large_amplitude_sweep.py " + shlex.join(sys.argv[1:]),
            "version": __version__,
            "git_commit": _git_commit(),
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "case_name": case.name,
            "case_sha256": hashlib.sha256(case_to_toml(case).encode("utf-8")).hexdigest()[:16],
            "case_toml": case_to_toml(case),
            "lattice": str(case.model.aerodynamics),
            "speeds_m_s": speeds,
            "direction": args.direction,
            "options": options,
            "continuation": "each speed from the previous final (a, adot) with a fresh wake; "
                            "re-seeded at initial_amplitude after a decay (last-window r.m.s. "
                            "< initial_amplitude / 10) or a stopped run",
            "flutter_speed_m_s": flutter,
            "wall_time_s": time.perf_counter() - t_start,
        }
        # written after every variant, so a finished variant is never lost
        atomic_write(args.out, json.dumps({"meta": meta, "variants": variants}, indent=1,
                                          allow_nan=False) + "\n")
        print(f"wrote {args.out}", flush=True)


if __name__ == "__main__":
    main()
