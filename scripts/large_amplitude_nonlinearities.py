"""Which nonlinearity bounds the limit cycle? Each one switched off in turn (issue 8).

From the same state (the full model's limit cycle at the first speed, or a given amplitude), the
3D large-amplitude model is marched at each speed with:

* the full model: exact plate + lattice on the deformed plate, with the deformed-surface
  interface (boundary condition with the surface's own normal and velocity, pressure loads
  along the deformed normal);
* the lattice kept planar (its geometric nonlinearity off), interface unchanged;
* the linear plate (structural nonlinearity off) in the lattice on the deformed plate;
* linear plate + planar lattice: the interface is then the only nonlinearity left;
* the paper's linear model: linear plate, planar lattice and Eqs. 5 and 23 (loads vertical,
  downwash U dw/dx + dw/dt): Eq. 24, no nonlinearity at all;
* the exact plate with the planar lattice and Eqs. 5 and 23: the structural nonlinearity
  alone -- and each half of that coupling alone ("paper-loads": vertical loads, exact
  downwash; "paper-downwash": Eq. 23 downwash, follower loads);
* for reference the paper's cubic model (Eqs. 6-21) in the same lattice, full model (Eq. 24).

Prints a table and writes docs/data/large_amplitude_nonlinearities.json: for each variant and
speed the r.m.s., mean and peak trailing-edge w/L over the last second, the frequency and
whether the march stopped.

Run:  python scripts/large_amplitude_nonlinearities.py [--speeds 29,31,33] [--duration 4]
      [--set lattice.chordwise=20 ...]
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.case import Case, apply_overrides  # noqa: E402
from flagflutter.cubic.lco import run_lco  # noqa: E402
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "full: exact plate, lattice on the deformed plate": dict(structure="exact",
                                                             aerodynamics="nonlinear"),
    "planar lattice (exact plate, deformed-surface interface)": dict(structure="exact",
                                                                      aerodynamics="linear"),
    "linear plate (lattice on the deformed plate)": dict(structure="linear",
                                                         aerodynamics="nonlinear"),
    "linear plate + planar lattice: only the interface nonlinear": dict(
        structure="linear", aerodynamics="linear"),
    "paper's linear model (linear plate, planar lattice, Eqs. 5, 23)": dict(
        structure="linear", aerodynamics="linear", interface="paper"),
    "exact plate, planar lattice, Eqs. 5, 23: the structure alone": dict(
        structure="exact", aerodynamics="linear", interface="paper"),
    "... with Eq. 5's vertical loads only": dict(structure="exact", aerodynamics="linear",
                                                 interface="paper-loads"),
    "... with Eq. 23's downwash only": dict(structure="exact", aerodynamics="linear",
                                            interface="paper-downwash"),
}


def _summary(t: np.ndarray, w: np.ndarray, stopped: str | None) -> dict:
    last = t >= t[-1] - 1.0
    x = w[last]
    spec = np.abs(np.fft.rfft(x - x.mean(), 8 * x.size))
    freq = np.fft.rfftfreq(8 * x.size, t[1] - t[0])
    return {"rms": float(np.std(x)), "mean": float(np.mean(x)), "peak": float(np.max(np.abs(x))),
            "frequency_hz": float(freq[np.argmax(spec)]), "end_time_s": float(t[-1]),
            "stopped": stopped}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", default="29,31,33")
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--set", action="append", default=[
        "lattice.chordwise=20", "lattice.spanwise=3", "lattice.wake_rows=20"])
    ap.add_argument("--out", type=Path,
                    default=ROOT / "docs" / "data" / "large_amplitude_nonlinearities.json")
    args = ap.parse_args()
    case = apply_overrides(Case(), args.set)
    speeds = [float(v) for v in args.speeds.split(",")]
    # common start: the full model's cycle at the first speed (from a 0.05 deflection)
    warm = march_large_amplitude_3d(case, speeds[0], 2.0, initial_amplitude=0.05)
    a0, v0 = warm.a[-1], warm.adot[-1]
    out: dict = {"case_overrides": args.set, "duration_s": args.duration, "speeds": speeds,
                 "start": "the full model's state after 2 s at the first speed from 0.05",
                 "variants": {}}
    for name, opts in VARIANTS.items():
        rows = []
        for u in speeds:
            r = march_large_amplitude_3d(case, u, args.duration, a0=a0, adot0=v0, **opts)
            row = {"speed_m_s": u, **_summary(r.t, r.tip_w_over_l, r.stopped),
                   "cost_per_step_s": r.info["cost_per_step_s"]}
            rows.append(row)
            print(f"{name:48s} {u:5.1f} m/s: rms {row['rms']:.4f} mean {row['mean']:+.4f} "
                  f"peak {row['peak']:.3f} f {row['frequency_hz']:.2f} Hz "
                  f"{'' if r.stopped is None else r.stopped}", flush=True)
        out["variants"][name] = rows
    rows = []
    for u in speeds:
        r = run_lco(case, speed=u, aero="full", nonlinearity="full", duration=args.duration,
                    initial_amplitude=0.1)
        rows.append({"speed_m_s": u, "outcome": r.outcome, "rms": r.rms_tip_w_over_l,
                     "peak": r.peak_tip_w_over_l, "frequency_hz": r.frequency_hz,
                     "stopped": None if r.divergence is None else r.divergence["cause"]})
        print(f"{'cubic model (paper), full lattice':48s} {u:5.1f} m/s: {r.outcome} "
              f"rms {r.rms_tip_w_over_l} {rows[-1]['stopped'] or ''}", flush=True)
    out["variants"]["paper's cubic model (Eqs. 6-21), same lattice"] = rows
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
