"""A tour of the Python API: each command of ``flagflutter`` as a function of ``flagflutter``.

Each step prints the numbers that the command shown beside it prints with ``--json`` (the
same function runs behind both: ``result.to_dict()`` is that JSON). A coarse lattice keeps the
whole tour to about a minute; drop ``COARSE`` for the paper's lattice. Run:

    python examples/api_tour.py            # all but the report
    python examples/api_tour.py --report   # and `reproduce --quick` on the coarse case
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import flagflutter as ff

COARSE = {"lattice.chordwise": 15, "lattice.spanwise": 2, "lattice.wake_rows": 15}
SET = " ".join(f"--set {k}={v}" for k, v in COARSE.items())


def show(command: str, numbers: dict) -> None:
    print(f"$ flagflutter {command} --json")
    for key, value in numbers.items():
        print(f"    {key} = {value}")


def main() -> None:
    case = ff.case_with(ff.paper_case(), name="coarse", **COARSE)

    m = ff.modes(case)
    show("modes", {"frequencies_hz": [round(f, 3) for f in m.to_dict()["frequencies_hz"]]})

    f = ff.flutter(case, speed_min=15.0, speed_max=40.0)
    d = f.to_dict()
    show(f"flutter {SET} --speed-min 15 --speed-max 40",
         {k: round(d[k], 3) for k in ("flutter_speed_m_s", "flutter_frequency_hz")}
         | {"critical_branch": d["critical_branch"]})
    ds = f.to_xarray()  # damping and frequency of every branch against speed (paper Fig. 4)
    print(f"    to_xarray(): damping {dict(ds['damping'].sizes)}, {ds['damping'].attrs['units']}")

    r = ff.lco(case, speed_ratio=1.05, duration=1.0, nonlinearity="stiffness")
    d = r.to_dict()
    show(f"lco {SET} --speed-ratio 1.05 --duration 1 --nonlinearity stiffness",
         {"speed_m_s": round(d["speed_m_s"], 3), "outcome": d["outcome"],
          "rms_tip_w_over_l": d["rms_tip_w_over_l"] and round(d["rms_tip_w_over_l"], 4)})

    sweep = ff.lco(case, speeds="26:27:1", duration=0.5, nonlinearity="stiffness")
    show(f"lco {SET} --speeds 26:27:1 --duration 0.5 --nonlinearity stiffness",
         {f"U = {row['speed_m_s']:g} m/s": row["outcome"] for row in sweep.to_list()})

    flag2d = ff.case_with(case, **{"model.aerodynamics": "2d", "model.modes": 2})
    la = ff.lco(flag2d, speed=30.0, model="large-amplitude", duration=0.05)
    d = la.to_dict()
    show(f"lco {SET} --set model.aerodynamics=2d --set model.modes=2 --speed 30 "
         "--model large-amplitude --duration 0.05",
         {k: d[k] for k in ("outcome", "lattice", "structure", "steps")})

    fr = ff.forced(0.5, case, start_hz=27.0, stop_hz=29.0, step_hz=0.5, dwell_s=1.0)
    d = fr.to_dict()
    show(f"forced --amplitude 0.5 {SET} --start 27 --stop 29 --step 0.5 --dwell 1",
         {"peak_frequency_hz": d["peak_frequency_hz"],
          "peak_tip_w_over_l": round(d["peak_tip_w_over_l"], 5)})

    b = ff.branches(case, aero="rom", harmonics=3, max_points=8, stability=False)
    d = b.to_dict()
    show(f"branches {SET} --aero rom --harmonics 3 --max-points 8 --no-stability",
         {"hopf_speed_m_s": round(d["hopf_speed_m_s"], 3), "criticality": d["criticality"],
          "points": len(d["branch"])})

    with tempfile.TemporaryDirectory() as out:
        study = {"analysis": "modes", "grid": {"plate.thickness": [3e-4, 3.9e-4, 5e-4]}}
        s = ff.sweep(study, out, workers=1)
        d = s.to_dict()
        show("sweep STUDY.toml --out DIR --workers 1",
             {k: d[k] for k in ("points", "failed", "run")}
             | {"f1 (Hz) against h": [round(float(v), 3)
                                      for v in s["frequencies_hz"].isel(frequencies_hz_index=0)
                                      .values.ravel()]})

    if "--report" in sys.argv[1:]:
        report = ff.reproduce(case, out=Path("flagflutter-report-coarse"), quick=True)
        d = report.to_dict()
        show(f"reproduce {SET} --quick --out flagflutter-report-coarse",
             {"ours.flutter_full_speed_m_s": d.get("ours.flutter_full_speed_m_s"),
              "page": report.index})


if __name__ == "__main__":
    main()
