"""LCO of the paper case with the literal-misprint inertia tensors swapped in (diagnostic only).

Run with ``/work/venv/bin/python scripts/diagnostics/lco_inertia_variants.py [speed_ratio ...]``
(default 1.017 = 30 / 29.5, the paper's U / U_f). ROM (Ra = 11), paper lattice, 3 modes, start
from the flutter mode at trailing-edge w/L = 0.01, 30 s. The package is used unchanged; only the
``inertia`` array of the StructuralTensors handed to the time march is replaced by the tensors of
``inertia_misprints.variant_tensors`` (each keeps Eq. 21's structure: dM = sum M_inrs q_n q_r,
F_M = sum M_inrs q_n qd_r qd_s). Paper: LCO with both nonlinearities, rms w/L 0.052 at 22.25 Hz;
stiffness only 0.065 at 22.67 Hz.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from inertia_misprints import independent_tensors, variant_tensors  # noqa: E402

from flagflutter import post  # noqa: E402
from flagflutter.case import Case  # noqa: E402
from flagflutter.cubic.march import march  # noqa: E402
from flagflutter.linear.flutter import run_flutter  # noqa: E402
from flagflutter.linear.system import build_model  # noqa: E402
from flagflutter.structure.cubic_terms import NonlinearTerms  # noqa: E402


def main() -> None:
    ratios = [float(v) for v in sys.argv[1:]] or [1.017]
    case = Case()
    t0 = time.time()
    model = build_model(case)
    flutter = run_flutter(
        case, aero="rom", rom_modes=11, model=model, speed_range=(5.0, 80.0), points=40
    )
    u_f = flutter.flutter_speed_m_s
    print(
        f"ROM flutter {u_f:.3f} m/s at {flutter.flutter_frequency_hz:.3f} Hz"
        f" ({time.time() - t0:.0f} s)",
        flush=True,
    )
    n = model.n_modes
    T = independent_tensors(n)
    V = variant_tensors(T, n)
    base = model.tensors
    variants = {
        "ours": ("full", base.inertia),
        "stiffness only": ("stiffness", base.inertia),
        "(a') 1/2 M": ("full", 0.5 * base.inertia),
        "(b) sum phi_r'+phi_s'": ("full", V["b_sum"]),
        "(c1) outer int_0^1": ("full", V["c1_s0"]),
        "(c2) (1-x) G": ("full", V["c2_same"]),
        "(c3) outer int_0^x": ("full", V["c3_0x"]),
    }
    theta0 = 0.01 * flutter.mode_vector.real
    # Net work per cycle of the inertia forces on the flutter mode, q = Re(A v e^{i w t}):
    # <qd . (dM(q) qdd + F_M)> is zero for a Lagrangian inertia (it is dT/dt), > 0 dissipates.
    v = flutter.mode_vector[n:] / (base.tip @ flutter.mode_vector[n:])  # unit complex tip
    w = 2 * np.pi * flutter.flutter_frequency_hz * model.time_scale
    print(
        f"flutter mode q (tip-normalised): |v| = {np.round(abs(v), 4)},"
        f" phase = {np.round(np.angle(v, deg=True), 1)} deg"
    )
    ph = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    z = 0.01 * v[None, :] * np.exp(1j * ph)[:, None]
    q, qd, qdd = z.real, (1j * w * z).real, (-(w**2) * z).real
    for name, (variant, inertia) in variants.items():
        if variant != "full":
            continue
        f = np.einsum("inrs,tn,tr,ts->ti", inertia, q, q, qdd) + np.einsum(
            "inrs,tn,tr,ts->ti", inertia, q, qd, qd
        )
        work = np.mean(np.sum(qd * f, axis=1))
        inphase = np.mean(np.sum(q * f, axis=1))
        print(f"  {name:24s} <qd.F_inertia> = {work:+.3e}   <q.F_inertia> = {inphase:+.3e}")
    fk = np.einsum("inrs,tn,tr,ts->ti", base.stiffness, q, q, q)
    print(f"  {'stiffness (reference)':24s} <q.F_K> = {np.mean(np.sum(q * fk, axis=1)):+.3e}")
    for ratio in ratios:
        u = ratio * u_f
        system = model.rom(u, 11)
        print(f"\nU = {u:.3f} m/s (U/U_f = {ratio:.4f}), dt = {system.dt:.3e} s")
        for name, (variant, inertia) in variants.items():
            tens = replace(base, inertia=np.array(inertia))
            t1 = time.time()
            hist = march(
                system,
                NonlinearTerms(tens, variant),
                theta0,
                30.0,
                time_scale=model.time_scale,
                tip_values=tens.tip,
            )
            verdict = post.classify(hist.t, hist.tip, diverged=hist.diverged)
            msg = f"  {name:24s} {str(verdict):14s}"
            if not hist.diverged:
                st = post.steady_state(hist.t, hist.tip)
                msg += f" rms w/L {st.rms:.4f}  f {st.frequency_hz:.2f} Hz"
            else:
                msg += f" diverged at t = {hist.divergence.time_s:.2f} s"
            print(msg + f"  ({time.time() - t1:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
