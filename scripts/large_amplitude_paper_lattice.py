"""The up/down sweep of the paper's plate on the paper's own 60 x 5 lattice (issue 14).

The full large-amplitude model (exact plate + nonlinear lattice, prescribed wake, 60 wake rows:
the paper's lattice; dt = 4 dx / U by default, ``--time-step-ratio``: the limit cycle at 30 m/s
within 0.11 % in amplitude and 0.17 % in frequency of dt = dx / U,
docs/large_amplitude_speed.md), up from 26 to 36 m/s and back down, each speed
continued from the previous one's final state (:func:`flagflutter.large_amplitude.sweep.
large_amplitude_sweep`, one leg per block of equal duration, chained by the final state).
Near the onset (linear flutter at 27.72 m/s on this lattice) the growth and decay rates are a
few tenths per second, so those speeds run 16-20 s; the others 3-8 s. A leg after a run that
decayed below a tenth of the seed starts from the seed (0.01 L), as the sweep itself does.
Every finished speed is checkpointed (``--checkpoint``); the same command resumes. Writes
docs/data/large_amplitude_paper_lattice.json: per run the speed, direction, duration, outcome,
r.m.s. and peak trailing-edge w/L of the steady part, frequency, growth rate of the last half.

Run:  python scripts/large_amplitude_paper_lattice.py      (about an hour on one free core)
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from flagflutter.case import paper_case  # noqa: E402
from flagflutter.large_amplitude.sweep import large_amplitude_sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
UP = [(26.0, 3.0), (27.5, 6.0), (28.0, 20.0), (28.5, 16.0), (29.0, 6.0), (30.0, 4.0),
      (32.0, 3.0), (34.0, 3.0), (36.0, 3.0)]
DOWN = [(34.0, 3.0), (32.0, 3.0), (30.0, 4.0), (29.0, 6.0), (28.5, 16.0), (28.0, 20.0),
        (27.5, 8.0)]


def legs(schedule):
    """Consecutive speeds of equal duration as one leg: [(speeds, duration)]."""
    out = []
    for speed, duration in schedule:
        if out and out[-1][1] == duration:
            out[-1][0].append(speed)
        else:
            out.append(([speed], duration))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "large_amplitude_paper_checkpoint"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "data"
                                         / "large_amplitude_paper_lattice.json"))
    ap.add_argument("--time-step-ratio", type=int, default=4)
    args = ap.parse_args()
    case = paper_case()
    rows, state, clock = [], None, time.perf_counter()
    for direction, schedule in (("up", UP), ("down", DOWN)):
        for n, (speeds, duration) in enumerate(legs(schedule)):
            folder = Path(args.checkpoint) / f"{direction}{n}"
            results = large_amplitude_sweep(
                case, speeds, direction=direction, duration=duration,
                time_step_ratio=args.time_step_ratio,
                checkpoint=folder, initial_state=state,
                **({} if state is not None else {"initial_amplitude": 0.01}))
            last = results[-1]
            # the sweep's own re-seeding rule across legs: a run that decayed below a tenth of
            # the seed (or stopped) hands the next leg a fresh seed, not its round-off
            decayed = last.outcome == "decay" or (
                last.final_rms_tip_w_over_l < 0.001 and last.outcome != "lco"
                and not (last.growth_rate_per_s or 0.0) > 0.0)
            state = None if decayed or last.outcome == "diverged" else last.final_state
            for r in results:
                row = {k: v for k, v in r.summary().items()
                       if k in ("speed_m_s", "outcome", "rms_tip_w_over_l", "peak_tip_w_over_l",
                                "frequency_hz", "growth_rate_per_s", "final_rms_tip_w_over_l",
                                "duration_s", "steps", "cost_per_step_s", "start")}
                row["direction"] = direction
                rows.append(row)
                print(json.dumps(row), flush=True)
    doc = {"case": "paper (60 x 5 lattice, 60 wake rows, prescribed wake)",
           "time_step_ratio": args.time_step_ratio,
           "model": "exact plate + nonlinear lattice", "runs": rows,
           "wall_s": time.perf_counter() - clock}
    Path(args.out).write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
