"""Convergence study of the linear flutter speed of the paper case (issue: core, item 6).

Varies one discretisation choice at a time about the paper's lattice (60 x 5, 60 wake rows,
alpha = 0.992, n_x = 3) and then refines the lattice jointly. Coarse points use branch tracking
on the dense model; fine lattices are corrected from a predictor with the wake-condensed exact
full model (:mod:`flagflutter.linear.transfer`). Writes ``docs/data/flutter_convergence.json`` and
prints Markdown tables.

Run:  python scripts/flutter_convergence.py  [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from flagflutter.case import Case, case_with
from flagflutter.linear.flutter import refine_flutter, run_flutter
from flagflutter.linear.system import build_model

BASE = Case()
REF = run_flutter(BASE, speed_range=(15.0, 45.0), points=16)
S_REF = complex(0.0, 2.0 * math.pi * REF.flutter_frequency_hz)


def flutter(**changes) -> dict:
    """U_f and f_f of the base case with ``changes`` (dotted case keys)."""
    case = case_with(BASE, **changes)
    t0 = time.perf_counter()
    model = build_model(case)
    u, s = refine_flutter(model.condensed, REF.flutter_speed_m_s, S_REF, tolerance=1e-4)
    return {
        "changes": {k: v if isinstance(v, int | float) else str(v) for k, v in changes.items()},
        "flutter_speed_m_s": round(u, 4),
        "flutter_frequency_hz": round(s.imag / (2 * math.pi), 4),
        "seconds": round(time.perf_counter() - t0, 2),
    }


def rom(modes: int) -> dict:
    r = run_flutter(BASE, aero="rom", rom_modes=modes, speed_range=(15.0, 45.0), points=16)
    return {
        "changes": {"rom_modes": r.rom_modes},
        "flutter_speed_m_s": round(r.flutter_speed_m_s, 4),
        "flutter_frequency_hz": round(r.flutter_frequency_hz, 4),
    }


def table(title: str, rows: list[dict]) -> str:
    lines = [f"\n### {title}\n", "| setting | U_f (m/s) | f_f (Hz) |", "|---|---|---|"]
    for r in rows:
        key = ", ".join(f"{k}={v}" for k, v in r["changes"].items()) or "paper lattice"
        lines.append(f"| {key} | {r['flutter_speed_m_s']:.3f} | {r['flutter_frequency_hz']:.3f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="skip the finest lattices")
    ap.add_argument("--out", default="docs/data/flutter_convergence.json")
    args = ap.parse_args()
    fine = not args.quick
    studies: dict[str, list[dict]] = {}

    def run(name: str, rows: list) -> None:
        studies[name] = rows
        print(table(name, rows), flush=True)

    run("structural modes n_x", [flutter(**{"model.modes": n}) for n in (2, 3, 4, 5, 6)])
    run("ROM size Ra (real coordinates)", [rom(r) for r in (3, 5, 7, 11, 21, 41, 81, 360)])
    chords = (30, 60, 120, 240) + ((480,) if fine else ())
    run(
        "chordwise elements (spanwise 5, wake one chord)",
        [flutter(**{"lattice.chordwise": n, "lattice.wake_rows": n}) for n in chords],
    )
    spans = (5, 10, 20) + ((40,) if fine else ())
    run(
        "spanwise strips (chordwise 120, wake one chord)",
        [flutter(**{"lattice.chordwise": 120, "lattice.wake_rows": 120,
                    "lattice.spanwise": m}) for m in spans],
    )
    run(
        "wake length (paper lattice)",
        [flutter(**{"lattice.wake_rows": w}) for w in (15, 30, 60, 120, 240, 480)],
    )
    run(
        "wake relaxation alpha (paper lattice)",
        [flutter(**{"lattice.wake_relaxation": a}) for a in (0.9, 0.95, 0.98, 0.992, 0.999, 1.0)],
    )
    samp = []
    for fs in ("split", "vortex", "collocation"):
        for n in (60, 120, 240) + ((480,) if fine else ()):
            samp.append(flutter(**{"lattice.force_sampling": fs, "lattice.chordwise": n,
                                   "lattice.wake_rows": n}))
    run("force sampling against chordwise refinement (spanwise 5)", samp)
    joint = [(30, 3), (60, 5), (120, 10)] + ([(240, 20)] if fine else [])
    run(
        "joint refinement (chordwise, spanwise; wake one chord)",
        [flutter(**{"lattice.chordwise": n, "lattice.wake_rows": n, "lattice.spanwise": m})
         for n, m in joint],
    )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(studies, indent=1))
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
