"""Issue 8, item 1: the measured numbers of the exact elastica's checks (a)-(e).

Writes docs/data/elastica_checks.json (quoted in docs/large_amplitude.md). Runtime ~3-5 min
on one core (the multi-mode backbones by shooting dominate).

Run:  python scripts/elastica_checks.py [--out docs/data/elastica_checks.json] [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from flagflutter.structure import (
    backbone_coefficients,
    backbone_frequency_ratio,
    cantilever_roots,
    composite_gauss_legendre,
    structural_tensors,
)
from flagflutter.structure.elastica.backbone import (
    cubic_single_mode_backbone,
    elastica_single_mode_backbone,
    shooting_backbone,
)
from flagflutter.structure.elastica.march import march_elastica
from flagflutter.structure.elastica.plate import Elastica, static_tip_load
from flagflutter.structure.elastica.tip_load import tip_load_bvp, tip_load_elliptic


def check_linear() -> dict:
    out = {}
    for basis, sizes in (("modes", (3, 6, 12)), ("legendre", (4, 6, 8, 12))):
        for n in sizes:
            f = Elastica(n, basis).linear_frequencies()[:3]
            out[f"{basis}_{n}"] = (f / cantilever_roots(3) ** 2 - 1.0).tolist()
    return {"relative_error_first_three": out, "exact": (cantilever_roots(3) ** 2).tolist()}


def _fit_c(points) -> float:
    amp = np.array([p.tip_first_harmonic for p in points])
    shift = np.array([p.frequency_ratio - 1.0 for p in points])
    return float(np.polyfit(amp**2, shift / amp**2, 1)[1])


def _at_tip(fn, target: float, upper: float) -> float:
    """Coordinate amplitude (below ``upper``) whose first-harmonic tip amplitude is ``target``.

    The single-mode elastica's tip amplitude is not monotonic in the coordinate (the tip
    curls back beyond ~0.8 L); ``upper`` keeps the root on the rising branch.
    """
    return brentq(lambda q: fn(q).tip_first_harmonic - target, 0.05 * target, upper)


def _crossing(amps: np.ndarray, err: np.ndarray, level: float) -> float | None:
    idx = np.nonzero(err >= level)[0]
    if idx.size == 0:
        return None
    j = int(idx[0])
    if j == 0:
        return float(amps[0])
    return float(np.interp(level, err[j - 1 : j + 1], amps[j - 1 : j + 1]))


def check_backbones(quick: bool) -> dict:
    tensors = structural_tensors(4)
    coeffs = backbone_coefficients(tensors)
    model1 = Elastica(4)
    out: dict = {}
    for mode, tip_max, coord_upper in ((1, 0.9, 0.8), (2, 0.22, 0.15)):
        cc = coeffs[mode - 1]
        small = elastica_single_mode_backbone(model1, mode, [0.0025, 0.005, 0.0075, 0.01])
        c_single = _fit_c(small)
        # multi-mode (n = 4) nonlinear normal mode by shooting at small amplitude
        multi = [shooting_backbone(model1, mode, q)[0] for q in (0.0025, 0.005, 0.0075)]
        c_multi = _fit_c(multi)
        # backbones on a grid of first-harmonic tip amplitudes
        tips = np.linspace(0.01, tip_max, 30 if not quick else 8)
        exact1, cubic1 = [], []
        for w in tips:
            qe = _at_tip(lambda q, m=mode: elastica_single_mode_backbone(model1, m, [q])[0],
                         w, coord_upper)  # fmt: skip
            exact1.append(elastica_single_mode_backbone(model1, mode, [qe])[0].frequency_ratio)
            qc = _at_tip(lambda q, m=mode: cubic_single_mode_backbone(tensors, m, [q])[0],
                         w, 3.0 * w)  # fmt: skip
            cubic1.append(cubic_single_mode_backbone(tensors, mode, [qc])[0].frequency_ratio)
        exact1, cubic1 = np.array(exact1), np.array(cubic1)
        hb = backbone_frequency_ratio(tensors, mode, tips)
        expanded = 1.0 + cc.total * tips**2
        # multi-mode backbones of both models by continuation in the coordinate amplitude
        multi_curves = {}
        for name, mdl in (("elastica_n4", model1), ("cubic_n4", tensors)):
            guess, pts = None, []
            # mode 2 stops below the 3:1 internal resonance with mode 3 (omega/omega_0 = 0.933,
            # w_tip ~ 0.1), where the exact model's shooting does not converge
            if mode == 1:
                coords = np.concatenate([[0.01, 0.02, 0.03, 0.04], np.linspace(0.055, 0.5, 10)])
            else:
                coords = np.linspace(0.01, 0.05, 5)
            for q in coords if not quick else coords[::3]:
                try:
                    p, guess = shooting_backbone(mdl, mode, float(q), guess=guess)
                except RuntimeError:
                    break
                pts.append(p.to_dict())
            multi_curves[name] = pts
        # n = 4 models compared at the elastica's tip amplitudes (cubic curve interpolated)
        te = np.array([p["tip_first_harmonic"] for p in multi_curves["elastica_n4"]])
        fe = np.array([p["frequency_ratio"] for p in multi_curves["elastica_n4"]])
        tc = np.array([p["tip_first_harmonic"] for p in multi_curves["cubic_n4"]])
        fc = np.interp(te, tc, np.array([p["frequency_ratio"] for p in multi_curves["cubic_n4"]]))
        inside = te <= tc.max()
        rel_multi = np.abs(fe - fc)[inside] / np.abs(fe - 1.0)[inside]
        shift_e, shift_c = exact1 - 1.0, cubic1 - 1.0
        rel_shift = np.abs(shift_e - shift_c) / np.abs(shift_e)
        rel_freq = np.abs(exact1 - cubic1) / exact1
        out[f"mode{mode}"] = {
            "c_cubic": cc.total,
            "c_cubic_stiffness": cc.stiffness,
            "c_cubic_inertia": cc.inertia,
            "c_exact_single_mode": c_single,
            "c_exact_multimode_n4": c_multi,
            "tip_first_harmonic": tips.tolist(),
            "ratio_exact_single": exact1.tolist(),
            "ratio_cubic_single": cubic1.tolist(),
            "ratio_cubic_harmonic_balance": np.asarray(hb).tolist(),
            "ratio_expanded": expanded.tolist(),
            "shift_difference_1pct_at_tip": _crossing(tips, rel_shift, 0.01),
            "shift_difference_10pct_at_tip": _crossing(tips, rel_shift, 0.10),
            "frequency_difference_1pct_at_tip": _crossing(tips, rel_freq, 0.01),
            "frequency_difference_10pct_at_tip": _crossing(tips, rel_freq, 0.10),
            "multimode": multi_curves,
            "multimode_shift_relative_difference": rel_multi.tolist(),
            "multimode_shift_difference_1pct_at_tip": _crossing(te[inside], rel_multi, 0.01),
            "multimode_shift_difference_10pct_at_tip": _crossing(te[inside], rel_multi, 0.10),
        }
    return out


def check_static() -> dict:
    rows = []
    for alpha in (0.5, 1.0, 2.0, 5.0, 10.0):
        ref = tip_load_elliptic(alpha)
        bvp = tip_load_bvp(alpha)
        row = {"alpha": alpha, "elliptic": ref.to_dict(),
               "bvp_minus_elliptic_w": bvp.tip_w - ref.tip_w,
               "bvp_minus_elliptic_x": bvp.tip_x - ref.tip_x}  # fmt: skip
        for basis, sizes in (("modes", (3, 4, 6, 8, 12, 16)), ("legendre", (3, 4, 6, 8, 12))):
            for n in sizes:
                s = static_tip_load(Elastica(n, basis), alpha)
                row[f"{basis}_{n}"] = {"err_w": s.tip_w - ref.tip_w, "err_x": s.tip_x - ref.tip_x,
                                       "err_angle": s.tip_angle - ref.tip_angle}  # fmt: skip
        rows.append(row)
    return {"rows": rows}


def check_energy() -> dict:
    model = Elastica(3)
    amp = brentq(lambda q: model.tip(np.array([q, 0.01, 0.0]))[1] - 0.5, 0.1, 1.0)
    a0 = np.array([amp, 0.01, 0.0])
    out = {"a0": a0.tolist(), "duration": 3.6, "runs": []}
    for dt in (0.02, 0.01, 0.005, 0.0025):
        t0 = time.perf_counter()
        run = march_elastica(model, a0, np.zeros(3), dt, round(3.6 / dt))
        wall = time.perf_counter() - t0
        e = run.energy
        out["runs"].append({"dt": dt, "fluctuation": float((e.max() - e.min()) / e[0]),
                            "final_error": float(abs(e[-1] - e[0]) / e[0]),
                            "newton_per_step": run.iterations / (e.size - 1),
                            "ms_per_step": 1e3 * wall / (e.size - 1)})  # fmt: skip
    return out


def check_inextensibility() -> dict:
    model = Elastica(4)
    a = np.array([0.35, -0.04, 0.01, 0.003])
    curv2 = float(a @ model.stiffness @ a)
    out = {"tip_angle": float(a @ model.psi_tip), "rows": []}
    for n_st in (50, 100, 200, 400, 800):
        s = np.linspace(0.0, 1.0, n_st + 1)
        r = model.positions_at(a, s)
        length = float(np.sum(np.hypot(*np.diff(r, axis=1))))
        pred = curv2 / (24.0 * n_st**2)
        out["rows"].append({"stations": n_st, "deficit": 1.0 - length, "h2_prediction": pred})
    # quadrature convergence of M(a) at this large state: default vs doubled panels
    fine = Elastica(4, quadrature=composite_gauss_legendre(2 * model.quadrature.n_panels, 16))
    out["mass_matrix_quadrature_change"] = float(
        np.max(np.abs(fine.mass_matrix(a) - model.mass_matrix(a)))
    )
    out["tip_quadrature_change"] = float(np.max(np.abs(np.subtract(fine.tip(a), model.tip(a)))))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="docs/data/elastica_checks.json")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    result = {
        "linear": check_linear(),
        "static_tip_load": check_static(),
        "energy": check_energy(),
        "inextensibility": check_inextensibility(),
        "backbones": check_backbones(args.quick),
    }
    result["wall_seconds"] = time.perf_counter() - t0
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1, default=float))
    print(json.dumps({k: v for k, v in result.items() if k != "backbones"}, indent=1,
                     default=float)[:4000])  # fmt: skip
    for mode in ("mode1", "mode2"):
        b = result["backbones"][mode]
        print(mode, {k: v for k, v in b.items() if not isinstance(v, list | dict)})


if __name__ == "__main__":
    main()
