"""Near the onset: does the full large-amplitude model have one small cycle or two states?

At 28.0 m/s (0.125 m/s above the linear flutter speed of the 20 x 3 lattice) the 3D model is
marched for 24 s from a small deflection (0.01 L) and from the limit cycle of 29 m/s; the
r.m.s. trailing-edge w/L of every 2 s window is written to docs/data/large_amplitude_onset.json.
A supercritical onset has one small cycle, reached from both sides.

Run:  python scripts/large_amplitude_onset.py   (about 5 minutes)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    case = case_with(Case(), **{"lattice.chordwise": 20, "lattice.spanwise": 3,
                                "lattice.wake_rows": 20})
    above = march_large_amplitude_3d(case, 29.0, 3.0, initial_amplitude=0.1)
    starts = {"from 0.01 L": dict(initial_amplitude=0.01),
              "from the 29 m/s cycle": dict(a0=above.a[-1], adot0=above.adot[-1])}
    out: dict = {"speed_m_s": 28.0, "window_s": 2.0, "runs": {}}
    for label, kw in starts.items():
        r = march_large_amplitude_3d(case, 28.0, 24.0, record_every=4, **kw)
        t, w = r.t, r.tip_w_over_l
        rows = [[float(t0), float(np.std(w[(t >= t0) & (t < t0 + 2.0)]))]
                for t0 in np.arange(0.0, 24.0, 2.0)]
        out["runs"][label] = rows
        print(label, " ".join(f"{v:.4f}" for _, v in rows), flush=True)
    path = ROOT / "docs" / "data" / "large_amplitude_onset.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
